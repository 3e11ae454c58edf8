#pragma once
/// @file Plain value types shared by the geometry library: points, disks, boxes.
///
/// Every double is an exact rational; the exact predicates (predicates.h,
/// world.h) take the doubles at face value, so a caller never rounds twice.

#include <Eigen/Core>

namespace mdle::geometry {

/// A point or a vector in the plane.
using Point = Eigen::Vector2d;

/// A closed disk B(center, radius); radius > 0 for disks that matter.
struct Disk {
  Point center = Point::Zero();
  double radius = 0.0;
  bool operator==(const Disk&) const = default;
};

/// An axis-aligned closed box [xmin, xmax] x [ymin, ymax].
struct Box {
  double xmin = 0.0, ymin = 0.0, xmax = 0.0, ymax = 0.0;
  [[nodiscard]] double width() const { return xmax - xmin; }
  [[nodiscard]] double height() const { return ymax - ymin; }
  [[nodiscard]] Point center() const { return {0.5 * (xmin + xmax), 0.5 * (ymin + ymax)}; }
  bool operator==(const Box&) const = default;
};

}  // namespace mdle::geometry
