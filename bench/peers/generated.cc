#include "bench/peers/generated.h"

#include "bench/peers/lower_bound.h"
#include "geometry/generate.h"

namespace mdle::peers {

geometry::Case SolvableCase(std::uint64_t seed, int obstacles, const std::string& model, double size,
                            std::uint64_t* used_seed) {
  for (std::uint64_t s = seed;; s += 1000003) {  // stride keeps consecutive seeds' worlds distinct
    geometry::GenerateOptions o;
    o.seed = s;
    o.obstacles = obstacles;
    o.width = o.height = size;
    o.model = model;
    geometry::Case c = geometry::GenerateCase(o);
    if (s > seed + 100 * 1000003ull ||
        (geometry::ProbablySolvable(c) && ComputeLowerBound(c).goal_reachable)) {
      c.name = "gen-" + std::to_string(seed) + "-" + std::to_string(obstacles) +
               (model == "car" ? "-car" : "");
      if (used_seed) *used_seed = s;
      return c;
    }
  }
}

}  // namespace mdle::peers
