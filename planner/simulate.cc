#include "planner/simulate.h"

namespace mdle::planner {

void AddGroundTruth(const geometry::Simulator& sim, RunResult& r) {
  const geometry::ClearanceReport cl = sim.CheckClearance(r.dense.empty() ? r.trajectory : r.dense);
  r.figures.min_clearance = cl.min_clearance;
  r.figures.collisions = cl.collisions;
  const geometry::DiskTruth truth = sim.CheckDisks(r.free_disks);
  r.figures.unsafe_disks = truth.unsafe;
  r.figures.max_intrusion = truth.max_intrusion;
  r.unsafe_disks = truth.unsafe_index;
}

RunResult SimulateRun(const ReactivePlanner& planner, const geometry::Case& c, WorldModel& model,
                      int run_index) {
  geometry::Simulator sim(c.world, c.robot);
  RunResult r = planner.Run(model, run_index, sim);
  AddGroundTruth(sim, r);
  return r;
}

std::vector<RunResult> Simulate(const ReactivePlanner& planner, const geometry::Case& c, int runs,
                                WorldModel* model_out) {
  geometry::Simulator sim(c.world, c.robot);
  std::vector<RunResult> out = planner.RunRepeated(runs, sim, model_out);
  for (RunResult& r : out) AddGroundTruth(sim, r);
  return out;
}

}  // namespace mdle::planner
