#pragma once
/// @file Seeded random cases for the comparison.

#include <cstdint>
#include <string>

#include "geometry/world.h"

namespace mdle::peers {

/// A solvable random case (the lower bound finds a way) named "gen-<seed>",
/// `obstacles` obstacles, robot `model` ("unicycle" or "car").
[[nodiscard]] geometry::Case GenerateCase(std::uint64_t seed, int obstacles, const std::string& model);

}  // namespace mdle::peers
