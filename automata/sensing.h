#pragma once
/// @file The executor's view of the robot's range sensors.

#include <functional>
#include <limits>
#include <span>

namespace mdle::automata {

/// The sensor variables an expression sees: each group's shortest reading and
/// the obstacle-free disk radius rho_ofd = min of the active readings
/// (paper section 3.1). With no world every reading is +infinity.
struct SensorValues {
  static constexpr double kNone = std::numeric_limits<double>::infinity();
  double eye = kNone;   ///< front fan
  double body = kNone;  ///< both sides
  double tail = kNone;  ///< rear fan; +infinity unless reversing
  double ofd = kNone;   ///< free-disk radius
};

/// Reads the sensors at a state. `state` starts with x, y, theta (both
/// built-in models); `reversing` is true while the commanded speed is negative
/// (the tail sensors are on only then).
using SensingFunction = std::function<SensorValues(std::span<const double> state, bool reversing)>;

}  // namespace mdle::automata
