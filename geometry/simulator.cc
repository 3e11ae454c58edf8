#include "geometry/simulator.h"

#include <algorithm>
#include <limits>

#include "geometry/sensors.h"

namespace mdle::geometry {

Scan Simulator::Read(const Pose& pose, bool reversing) {
  return Sense(world_, robot_.sensors, pose, reversing);
}

automata::SensorValues Simulator::Values(std::span<const double> state, bool reversing) {
  automata::SensorValues v;
  const Pose pose{state[0], state[1], state.size() > 2 ? state[2] : 0.0};
  const Scan scan = Sense(world_, robot_.sensors, pose, reversing);
  auto lowest = [](const std::vector<double>& r) {
    return r.empty() ? automata::SensorValues::kNone : *std::min_element(r.begin(), r.end());
  };
  v.eye = lowest(scan.eye);
  v.body = lowest(scan.body);
  v.tail = reversing ? lowest(scan.tail) : automata::SensorValues::kNone;
  v.ofd = scan.ofd;
  return v;
}

ClearanceReport Simulator::CheckClearance(
    const std::vector<std::array<double, 4>>& trajectory) const {
  return geometry::CheckClearance(world_, robot_.radius, trajectory);
}

DiskTruth Simulator::CheckDisks(const std::vector<Disk>& disks) const {
  DiskTruth t;
  for (std::size_t i = 0; i < disks.size(); ++i) {
    const Disk& d = disks[i];
    if (!(d.radius > 0) || ExactDiskIsFree(world_, d.center, d.radius)) continue;
    ++t.unsafe;
    t.unsafe_index.push_back(static_cast<int>(i));
    t.max_intrusion = std::max(t.max_intrusion, d.radius - Clearance(world_, d.center));
  }
  return t;
}

ClearanceReport CheckClearance(const World& w, double robot_radius,
                               const std::vector<std::array<double, 4>>& trajectory) {
  ClearanceReport r;
  r.min_clearance = std::numeric_limits<double>::infinity();
  double prev = 0;
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    const Point p(trajectory[i][1], trajectory[i][2]);
    double c = Clearance(w, p) - robot_radius;
    if (c < 1e-6 && ExactCompareClearance(w, p, robot_radius) < 0) {
      ++r.collisions;
      c = std::min(c, 0.0);
    }
    r.min_clearance = std::min(r.min_clearance, c);
    if (i > 0) {
      // Between samples the centre stays within half the path length of an
      // end (the path is a short arc: at most 1.01 times its chord here).
      const Point q(trajectory[i - 1][1], trajectory[i - 1][2]);
      const double bound = std::min(c, prev) - 0.5 * 1.01 * (p - q).norm();
      if (bound < 0 && std::min(c, prev) >= 0) {
        // Refine on the chord: exact comparison at its midpoint.
        const Point m = 0.5 * (p + q);
        if (ExactCompareClearance(w, m, robot_radius) < 0) ++r.collisions;
      }
    }
    prev = c;
  }
  if (trajectory.empty()) r.min_clearance = 0;
  return r;
}

}  // namespace mdle::geometry
