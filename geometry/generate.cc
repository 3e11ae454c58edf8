#include "geometry/generate.h"

#include <cmath>
#include <deque>
#include <random>

namespace mdle::geometry {

Case GenerateCase(const GenerateOptions& o) {
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  Case c;
  c.name = "generated-" + std::to_string(o.seed);
  c.robot.model = o.model;
  const Point start(1.5, 1.5), goal(o.width - 1.5, o.height - 1.5);
  c.start = {start.x(), start.y(), 0.0};
  c.goal = {goal.x(), goal.y(), 0.25};
  std::vector<Obstacle> obstacles;
  std::vector<Disk> hulls;
  const double keep = c.robot.radius + o.min_gap;
  for (int attempt = 0; attempt < 200 * std::max(o.obstacles, 1) &&
                        static_cast<int>(obstacles.size()) < o.obstacles;
       ++attempt) {
    const double r = o.min_radius + (o.max_radius - o.min_radius) * U(rng);
    const Point p(r + o.min_gap + (o.width - 2 * (r + o.min_gap)) * U(rng),
                  r + o.min_gap + (o.height - 2 * (r + o.min_gap)) * U(rng));
    bool ok = (p - start).norm() > r + keep && (p - goal).norm() > r + keep;
    for (const Disk& h : hulls) ok = ok && (p - h.center).norm() > r + h.radius + o.min_gap;
    if (!ok) continue;
    if (U(rng) < o.circle_fraction) {
      obstacles.push_back(Obstacle::MakeCircle(p, r));
    } else {
      // star-shaped about p: sorted angles, radii in [0.5 r, r], so simple
      const int n = 3 + static_cast<int>(U(rng) * 5);
      const double phase = 2 * M_PI * U(rng);
      std::vector<Point> v;
      for (int k = 0; k < n; ++k) {
        const double a = phase + 2 * M_PI * (k + 0.3 * U(rng)) / n;
        const double rr = r * (0.5 + 0.5 * U(rng));
        v.push_back(p + rr * Point(std::cos(a), std::sin(a)));
      }
      if (PolygonDefect(v)) continue;
      obstacles.push_back(Obstacle::MakePolygon(std::move(v)));
    }
    hulls.push_back({p, r});
  }
  c.world = World(Box{0, 0, o.width, o.height}, std::move(obstacles));
  return c;
}

bool ProbablySolvable(const Case& c, double resolution) {
  const Box& b = c.world.bounds();
  const int nx = std::max(1, static_cast<int>(std::ceil(b.width() / resolution)));
  const int ny = std::max(1, static_cast<int>(std::ceil(b.height() / resolution)));
  auto centre = [&](int i, int j) {
    return Point(b.xmin + (i + 0.5) * resolution, b.ymin + (j + 0.5) * resolution);
  };
  auto cell = [&](double x, double y) {
    return std::pair<int, int>{std::clamp(static_cast<int>((x - b.xmin) / resolution), 0, nx - 1),
                               std::clamp(static_cast<int>((y - b.ymin) / resolution), 0, ny - 1)};
  };
  std::vector<signed char> state(static_cast<size_t>(nx) * ny, -1);  // -1 unknown, 0 blocked, 1 seen
  auto free = [&](int i, int j) {
    signed char& s = state[static_cast<size_t>(j) * nx + i];
    if (s == -1) s = Clearance(c.world, centre(i, j)) > c.robot.radius ? 2 : 0;
    return s == 2;
  };
  const auto [si, sj] = cell(c.start.x, c.start.y);
  const auto [gi, gj] = cell(c.goal.x, c.goal.y);
  if (!free(si, sj) || !free(gi, gj)) return false;
  std::deque<std::pair<int, int>> q{{si, sj}};
  state[static_cast<size_t>(sj) * nx + si] = 1;
  while (!q.empty()) {
    const auto [i, j] = q.front();
    q.pop_front();
    if (i == gi && j == gj) return true;
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        const int a = i + di, bb = j + dj;
        if ((di == 0 && dj == 0) || a < 0 || bb < 0 || a >= nx || bb >= ny) continue;
        if (!free(a, bb)) continue;
        state[static_cast<size_t>(bb) * nx + a] = 1;
        q.push_back({a, bb});
      }
  }
  return false;
}

}  // namespace mdle::geometry
