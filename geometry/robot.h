#pragma once
/// @file What a robot knows about itself: its body, its range sensors and the
/// readings they return, its pose, its goal and the task of a case without
/// the world. Nothing here reads obstacles: this header is what the planner
/// may see (see geometry/sensor_source.h for the readings themselves).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include <optional>

#include "geometry/types.h"

namespace mdle::geometry {

/// A fan of range sensors: `rays` rays spread evenly over `fov_deg` degrees.
struct SensorFan {
  int rays = 0;
  double fov_deg = 0.0;
  bool operator==(const SensorFan&) const = default;
};

/// The range sensors of paper section 3.1 (eye, body, tail), range r_max.
struct Sensors {
  double r_max = 2.0;
  SensorFan eye{9, 90.0};   ///< front fan centred on the heading
  SensorFan body{6, 60.0};  ///< rays split over both sides, each side's fan centred at +-90 deg
  SensorFan tail{3, 60.0};  ///< rear fan centred on heading + 180 deg; on only while reversing
  double noise_sigma = 0.0;  ///< standard deviation of Gaussian reading noise
  std::uint64_t seed = 0;    ///< noise seed (noise is a function of seed, pose and ray)
  bool operator==(const Sensors&) const = default;
};

/// The robot of a case; defaults as docs/FORMATS.md.
struct Robot {
  std::string model = "unicycle";  ///< "unicycle" or "car"
  double radius = 0.15;
  double v_max = 1.0;
  double omega_max = 1.5;
  double wheelbase = 0.5;
  double steer_max = 0.6;
  Sensors sensors;
  double r_crit = 0.4;  ///< R_crt of section 3.1: below it the planner traces boundaries
  bool operator==(const Robot&) const = default;
};

/// The robot's pose: position and heading (radians).
struct Pose {
  double x = 0.0, y = 0.0, theta = 0.0;
  bool operator==(const Pose&) const = default;
};

/// The goal region: a disk of radius `tolerance` around (x, y).
struct Goal {
  double x = 0.0, y = 0.0, tolerance = 0.25;
  bool operator==(const Goal&) const = default;
};

enum class SensorGroup { kEye, kBody, kTail };
[[nodiscard]] std::string_view to_string(SensorGroup g);

/// One ray of a scan.
struct RayReading {
  SensorGroup group = SensorGroup::kEye;
  double angle = 0.0;  ///< world angle of the ray, radians
  double range = 0.0;  ///< the reading (noise included), <= r_max
  bool hit = false;    ///< the ray returned an echo within r_max
  Point end = Point::Zero();  ///< C + range * direction: the detected point when hit
  bool operator==(const RayReading&) const = default;
};

/// A full scan at one pose.
struct Scan {
  std::vector<double> eye, body, tail;  ///< readings per group, in ray order
  std::vector<RayReading> rays;         ///< eye rays, then body, then tail
  double ofd = 0.0;  ///< rho_ofd = min of the active readings (eye, body; tail when reversing)
  bool reversing = false;
  bool operator==(const Scan&) const = default;
};

/// The world angles of a group's rays at heading theta (eye: fov centred on
/// theta; body: half the rays (the extra one on the left) in a fan of fov
/// centred on theta + 90 deg, the rest centred on theta - 90 deg; tail: fov
/// centred on theta + 180 deg).
[[nodiscard]] std::vector<double> RayAngles(const Sensors& s, SensorGroup g, double theta);

/// A case without its world: what the robot is told (paper section 3: the
/// goal, its own model and sensors) plus the planner's settings and the one
/// assumption about the world a case may declare.
struct Task {
  std::string name;
  Robot robot;
  Pose start;
  Goal goal;
  nlohmann::json planner = nlohmann::json::object();  ///< the case's `planner` object, verbatim
  double lambda = 0.1;                                ///< planner.lambda, seconds
  double max_time = 600.0;                            ///< planner.max_time, seconds
  std::optional<std::string> optimiser;               ///< planner.optimiser
  /// world.min_obstacle_width (m), 0 when the case declares none: every
  /// obstacle point lies within this width of the centre of a disk of this
  /// diameter inside the obstacle (checked by the world validator).
  double min_obstacle_width = 0.0;
};

}  // namespace mdle::geometry
