#pragma once
/// @file The world's side of the planner (library mdle::simulate, not
/// mdle::planner): a simulator over a case's world answers the planner's
/// sensor questions, and after each run judges it against the world with the
/// exact predicates. This is the only planner/ file that may read obstacles;
/// tests/planner/wall_test.cc checks that the planner library cannot.

#include <vector>

#include "geometry/simulator.h"
#include "geometry/world.h"
#include "planner/planner.h"

namespace mdle::planner {

/// Fills r.figures' ground truth: min_clearance and collisions of the
/// trajectory, unsafe_disks and max_intrusion of the free disks it used.
void AddGroundTruth(const geometry::Simulator& sim, RunResult& r);

/// Run `run_index` of `planner` against a simulator over `c`'s world, with
/// its ground truth; `model` holds the earlier runs' disks and gets this one's.
[[nodiscard]] RunResult SimulateRun(const ReactivePlanner& planner, const geometry::Case& c,
                                    WorldModel& model, int run_index);

/// `runs` runs of `planner` against a simulator over `c`'s world, each with
/// its ground truth; `model_out` receives the world model.
[[nodiscard]] std::vector<RunResult> Simulate(const ReactivePlanner& planner,
                                              const geometry::Case& c, int runs,
                                              WorldModel* model_out = nullptr);

}  // namespace mdle::planner
