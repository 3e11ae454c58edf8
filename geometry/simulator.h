#pragma once
/// @file The world's side of the wall: the simulator owns the world, answers
/// the robot's sensor questions (SensorSource) and judges, after a run, what
/// the planner could not know: how close the robot really came to the
/// obstacles and whether the disks it took as free really were.

#include <array>
#include <vector>

#include "geometry/sensor_source.h"
#include "geometry/world.h"

namespace mdle::geometry {

/// Exact clearance of a trajectory: min over samples (and a bound between
/// them) of the distance to the obstacles minus the robot radius; a
/// collision is a sample (exact) or a stretch whose bound goes below zero.
struct ClearanceReport {
  double min_clearance = 0;
  int collisions = 0;
};

/// Ground truth about the disks a run used as obstacle-free.
struct DiskTruth {
  int unsafe = 0;              ///< disks not free of the world's obstacles (exact)
  double max_intrusion = 0.0;  ///< largest radius - clearance(centre) over them, m (0 if none)
  std::vector<int> unsafe_index;  ///< which ones
};

/// Sensors over a world, for one robot, and the ground-truth checks.
class Simulator final : public SensorSource {
 public:
  Simulator(World world, Robot robot) : world_(std::move(world)), robot_(std::move(robot)) {}

  Scan Read(const Pose& pose, bool reversing) override;
  automata::SensorValues Values(std::span<const double> state, bool reversing) override;

  /// Rows [t, x, y, theta] of the robot's centre.
  [[nodiscard]] ClearanceReport CheckClearance(
      const std::vector<std::array<double, 4>>& trajectory) const;
  /// Each open disk against the world with the exact predicates.
  [[nodiscard]] DiskTruth CheckDisks(const std::vector<Disk>& disks) const;

  [[nodiscard]] const World& world() const { return world_; }
  [[nodiscard]] const Robot& robot() const { return robot_; }

 private:
  World world_;
  Robot robot_;
};

/// CheckClearance for any world and robot radius.
[[nodiscard]] ClearanceReport CheckClearance(const World& w, double robot_radius,
                                             const std::vector<std::array<double, 4>>& trajectory);

}  // namespace mdle::geometry
