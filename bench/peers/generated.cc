#include "bench/peers/generated.h"

#include <cmath>
#include <numbers>
#include <random>

#include "bench/peers/lower_bound.h"

namespace mdle::peers {
namespace {

using geometry::Obstacle;
using geometry::Point;

// Rectangles and disks scattered over a 10 m square, none within 0.6 m of
// the start (1, 1) or the goal (9, 9).
geometry::Case Scatter(std::mt19937_64& rng, int obstacles) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Point s(1, 1), g(9, 9);
  std::vector<Obstacle> obs;
  int guard = 0;
  while (static_cast<int>(obs.size()) < obstacles && guard++ < 100000) {
    const Point c(0.5 + 9 * u(rng), 0.5 + 9 * u(rng));
    if (u(rng) < 0.4) {
      const double r = 0.15 + 0.4 * u(rng);
      if ((c - s).norm() < r + 0.6 || (c - g).norm() < r + 0.6) continue;
      obs.push_back(Obstacle::MakeCircle(c, r));
    } else {
      const double w = 0.2 + 0.9 * u(rng), h = 0.2 + 0.9 * u(rng), a = std::numbers::pi * u(rng);
      const Point ex(std::cos(a) * w / 2, std::sin(a) * w / 2), ey(-std::sin(a) * h / 2, std::cos(a) * h / 2);
      const double reach = std::hypot(w, h) / 2;
      if ((c - s).norm() < reach + 0.6 || (c - g).norm() < reach + 0.6) continue;
      obs.push_back(Obstacle::MakePolygon({c - ex - ey, c + ex - ey, c + ex + ey, c - ex + ey}));
    }
  }
  geometry::Case cs;
  cs.world = geometry::World({0, 0, 10, 10}, std::move(obs));
  cs.start = {s.x(), s.y(), std::numbers::pi / 4};
  cs.goal = {g.x(), g.y(), 0.25};
  cs.robot.sensors.r_max = 2.0;
  return cs;
}

}  // namespace

geometry::Case GenerateCase(std::uint64_t seed, int obstacles, const std::string& model) {
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 1);
  for (int attempt = 0;; ++attempt) {
    geometry::Case c = Scatter(rng, obstacles);
    c.name = "gen-" + std::to_string(seed);
    c.robot.model = model;
    if (ComputeLowerBound(c).goal_reachable || attempt > 50) return c;
  }
}

}  // namespace mdle::peers
