#pragma once
/// @file The potential field of paper section 3.3: charges on sensed obstacle
/// points and on the robot, the opposite charge on the goal; the control
/// point where the resultant field leaves the obstacle-free disk; the speed
/// bound g(fa, fr).
///
/// @par Reference
/// Manikonda, Krishnaprasad, Hendler (1995), section 3.3, "Planning in the
/// Obstacle Free Disk".

#include <span>
#include <vector>

#include "geometry/types.h"

namespace mdle::planner {

using geometry::Point;

/// Which sensor group saw an obstacle point (its charge weight depends on it).
enum class SensorGroup { kEye, kBody, kTail };

/// A point charge. Obstacle points and the robot carry q > 0; the goal q < 0.
struct Charge {
  Point at = Point::Zero();
  double q = 0.0;
};

/// Weights of the charges (the paper's "intelligently chosen weights").
struct FieldWeights {
  double eye = 1.0;    ///< charge of a point seen by an eye ray
  double body = 0.6;   ///< ... by a body ray
  double tail = 0.4;   ///< ... by a tail ray
  double robot = 1.0;  ///< the robot's own (positive) charge
  double goal = 1.0;   ///< magnitude of the goal's (negative) charge
  /// Distance (m) up to which the goal's pull grows linearly; constant beyond.
  double goal_saturation = 2.0;
  /// k of g(fa, fr) = min(v_max, (|fa| + |fr|) / k).
  double k = 1.0;
  /// Obstacle charges are divided by the number of rays of their group, so
  /// the field does not depend on how finely a group samples.
  bool normalise_by_rays = true;
};

/// The forces on the robot: fa (goal, attractive), fr (obstacles, repulsive).
struct Forces {
  Point attractive = Point::Zero();  ///< fa
  Point repulsive = Point::Zero();   ///< fr
  [[nodiscard]] Point resultant() const { return attractive + repulsive; }
};

/// The force on a positive unit charge of weight `robot` at `p`:
/// obstacles repel by Coulomb's law, q (p - s) / |p - s|^3; the goal pulls
/// with |fa| = goal * min(|g - p|, goal_saturation) toward it (a charge
/// scaled with distance, so the pull does not vanish far from the goal and
/// fades close to it, as the paper's g(fa, fr) asks).
[[nodiscard]] Forces ForcesAt(const Point& p, std::span<const Charge> obstacles,
                              const Point& goal, const FieldWeights& w);

/// g(fa, fr) = min(v_max, (|fa| + |fr|) / k)  (section 3.3).
[[nodiscard]] double SpeedBound(const Forces& f, double v_max, double k);

/// How the control point is found.
enum class ControlPointMode {
  kRay,        ///< the resultant's direction at the centre, cut with the circle
  kFieldLine,  ///< the field line from the centre, followed to the circle
};

/// Where the field leaves the disk B(center, radius).
struct ControlPoint {
  Point point = Point::Zero();
  Point direction = Point(1.0, 0.0);  ///< unit resultant at the centre
  bool goal_inside = false;           ///< the goal lies in the disk: point = goal
};

/// The control point x_f on the boundary of B(center, radius): the ray of the
/// resultant field from the centre (kRay) or its field line followed in steps
/// of radius / steps (kFieldLine) until it leaves the disk; the goal itself
/// when it lies inside. A vanishing field (a local minimum of the potential)
/// gives the goal direction.
/// @pre radius > 0
[[nodiscard]] ControlPoint FindControlPoint(const Point& center, double radius,
                                            std::span<const Charge> obstacles, const Point& goal,
                                            const FieldWeights& w,
                                            ControlPointMode mode = ControlPointMode::kFieldLine,
                                            int steps = 16);

}  // namespace mdle::planner
