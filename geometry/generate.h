#pragma once
/// @file Seeded random worlds, for tests and benchmarks.

#include <cstdint>
#include <string>

#include "geometry/world.h"

namespace mdle::geometry {

struct GenerateOptions {
  std::uint64_t seed = 1;
  double width = 20, height = 20;
  int obstacles = 20;
  double circle_fraction = 0.5;  ///< share of circles; the rest are star-shaped polygons
  double min_radius = 0.3, max_radius = 1.5;  ///< obstacle size (bounding-circle radius)
  double min_gap = 0.5;  ///< between obstacles' bounding circles, and to start, goal and walls
  std::string model = "unicycle";
};

/// A valid case (start near the lower-left corner heading 0, goal near the
/// upper-right); the same options give the same case. Fewer obstacles than
/// asked if they do not fit. Solvable-ness is not guaranteed.
[[nodiscard]] Case GenerateCase(const GenerateOptions& options);

/// Grid BFS (8-connected, cells of `resolution`) over the points whose
/// clearance exceeds the robot's radius: a quick, approximate solvability test.
[[nodiscard]] bool ProbablySolvable(const Case& c, double resolution = 0.1);

}  // namespace mdle::geometry
