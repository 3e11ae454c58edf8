#pragma once
/// @file Hard generated families of worlds (docs: bench/peers/HARD-baseline.md):
/// u-traps, corridors with dead ends and side rooms, dense clutter, and a 3 x 3
/// grid of rooms with doors. Each generator maps a seed to one case,
/// deterministically (std::mt19937_64 and integer/double arithmetic only);
/// every obstacle is a rectangle (a convex polygon) or a circle at least
/// 0.3 m across in every direction. With `enclose_goal` the same world gets a
/// closed box of 0.3 m walls around the goal: unreachable by construction.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench/peers/lower_bound.h"
#include "geometry/world.h"

namespace mdle::peers {

/// The families, in the order HardSet lists them.
inline const std::vector<std::string>& HardFamilies() {
  static const std::vector<std::string> f{"utrap", "corridor", "clutter", "rooms"};
  return f;
}

/// One case of `family` ("utrap", "corridor", "clutter", "rooms") from `seed`.
/// `params` (may be null) receives the generator's draws (depth, widths, ...);
/// they are not part of the case, whose format allows no unknown keys.
/// @throws std::invalid_argument for an unknown family
[[nodiscard]] geometry::Case HardCase(const std::string& family, std::uint64_t seed,
                                      bool enclose_goal = false, nlohmann::json* params = nullptr);

/// A generated world with its label.
struct HardWorld {
  std::string name;  ///< "hard-<family>-<seed>" or "hard-<family>-enclosed-<seed>"
  std::string family;
  std::uint64_t seed = 0;
  bool enclosed = false;  ///< goal boxed in by construction
  bool solvable = false;  ///< the lower bound's search and the grid BFS both found a way
  LowerBound bound;
  bool grid_solvable = false;  ///< geometry::ProbablySolvable
  double bound_ms = 0.0;       ///< time of the lower bound's search
  /// Solvable worlds: the largest clearance c (to 5 mm) such that the grid
  /// BFS finds a way along points of clearance > c; its narrowest gap is
  /// about 2c wide. 0 when unsolvable.
  double bottleneck = 0.0;
  nlohmann::json params = nlohmann::json::object();  ///< the generator's draws
  geometry::Case c;
};

/// Labels a case: the lower bound (visibility graph in F' ⊇ F) and the grid
/// BFS over clearance > r. solvable = both found a way.
[[nodiscard]] HardWorld LabelCase(geometry::Case c, const std::string& family, std::uint64_t seed,
                                  bool enclosed, nlohmann::json params = nlohmann::json::object());

/// The fixed benchmark set: per family the first `per_family` seeds (from
/// seed 1 on) whose world both searches call solvable (seeds where the two
/// disagree are skipped as ambiguous, and so are worlds neither finds a way
/// through), then `enclosed_per_family` enclosed worlds (seeds from 1001 on)
/// that both call unsolvable. `progress` (may be null) is told each world.
[[nodiscard]] std::vector<HardWorld> HardSet(int per_family = 30, int enclosed_per_family = 3,
                                             void (*progress)(const HardWorld&) = nullptr);

}  // namespace mdle::peers
