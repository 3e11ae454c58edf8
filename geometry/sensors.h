#pragma once
/// @file Range sensors of paper section 3.1: ray fans eye (front), body (both
/// sides) and tail (rear, on only while reversing), range r_max.
///
/// Each reading is the distance from the robot's centre C to the first
/// obstacle or wall along the ray, capped at r_max, plus optional Gaussian
/// noise (clamped to [0, r_max]). The noise is a deterministic function of
/// the seed, the pose and the ray, so the executor's root finding sees the
/// same reading at the same state whatever the call order.

#include <string_view>
#include <vector>

#include "automata/sensing.h"
#include "geometry/world.h"

namespace mdle::geometry {

enum class SensorGroup { kEye, kBody, kTail };
[[nodiscard]] std::string_view to_string(SensorGroup g);

/// One ray of a scan.
struct RayReading {
  SensorGroup group = SensorGroup::kEye;
  double angle = 0.0;  ///< world angle of the ray, radians
  double range = 0.0;  ///< the reading (noise included), <= r_max
  bool hit = false;    ///< an obstacle or wall lies within r_max
  Point end = Point::Zero();  ///< C + range * direction: the detected point when hit
};

/// A full scan at one pose.
struct Scan {
  std::vector<double> eye, body, tail;  ///< readings per group, in ray order
  std::vector<RayReading> rays;         ///< eye rays, then body, then tail
  double ofd = 0.0;  ///< rho_ofd = min of the active readings (eye, body; tail when reversing)
  bool reversing = false;
};

/// The world angles of a group's rays at heading theta (eye: fov centred on
/// theta; body: half the rays (the extra one on the left) in a fan of fov
/// centred on theta + 90 deg, the rest centred on theta - 90 deg; tail: fov
/// centred on theta + 180 deg).
[[nodiscard]] std::vector<double> RayAngles(const Sensors& s, SensorGroup g, double theta);

/// Reads every sensor at `pose`; tail readings are always taken (so pictures
/// and `mdle sense` can show them) but count in ofd only when `reversing`.
[[nodiscard]] Scan Sense(const World& w, const Sensors& s, const Pose& pose, bool reversing = false);

/// The executor's sensing callback over `w` for `robot` (copied). Each group
/// reports its shortest reading; tail is +infinity unless reversing.
[[nodiscard]] automata::SensingFunction MakeSensingFunction(const World& w, const Robot& robot);

}  // namespace mdle::geometry
