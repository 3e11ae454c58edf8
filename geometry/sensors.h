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

/// Reads every sensor at `pose`; tail readings are always taken (so pictures
/// and `mdle sense` can show them) but count in ofd only when `reversing`.
[[nodiscard]] Scan Sense(const World& w, const Sensors& s, const Pose& pose, bool reversing = false);

/// The executor's sensing callback over `w` for `robot` (copied). Each group
/// reports its shortest reading; tail is +infinity unless reversing.
[[nodiscard]] automata::SensingFunction MakeSensingFunction(const World& w, const Robot& robot);

}  // namespace mdle::geometry
