#pragma once
/// @file Seeded random cases for the comparison, from geometry's generator.

#include <cstdint>
#include <string>

#include "geometry/world.h"

namespace mdle::peers {

/// The first case from geometry::GenerateCase with seed >= `seed` that the
/// lower bound's search and geometry::ProbablySolvable both find a way
/// through; named "gen-<seed>-<obstacles>". `used_seed` receives the seed.
[[nodiscard]] geometry::Case SolvableCase(std::uint64_t seed, int obstacles, const std::string& model,
                                          double size = 20.0, std::uint64_t* used_seed = nullptr);

}  // namespace mdle::peers
