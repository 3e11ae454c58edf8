#include "bench/peers/hard.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <random>
#include <set>
#include <stdexcept>
#include <utility>

#include "geometry/generate.h"

namespace mdle::peers {
namespace {

using geometry::Obstacle;
using geometry::Point;

constexpr double kPi = std::numbers::pi;
constexpr double kMinSize = 0.3;  // every obstacle is at least this wide in every direction

// Portable draws: std::uniform_*_distribution differ between libraries.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : g_(seed * 0x9E3779B97F4A7C15ull + 0x5851F42D4C957F2Dull) {}
  double U() { return static_cast<double>(g_() >> 11) * 0x1.0p-53; }
  double U(double lo, double hi) { return lo + (hi - lo) * U(); }
  int I(int lo, int hi) {  // inclusive
    return lo + static_cast<int>(g_() % static_cast<std::uint64_t>(hi - lo + 1));
  }
  bool B(double p) { return U() < p; }

 private:
  std::mt19937_64 g_;
};

Obstacle Rect(double x0, double y0, double x1, double y1) {
  if (x0 > x1) std::swap(x0, x1);
  if (y0 > y1) std::swap(y0, y1);
  if (x1 - x0 < kMinSize - 1e-9 || y1 - y0 < kMinSize - 1e-9)
    throw std::logic_error("hard: rectangle thinner than 0.3 m");
  return Obstacle::MakePolygon({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}});
}

// A closed box of 0.3 m walls around the goal: inner half-side 0.5 (the goal
// disk and the robot fit inside, the start stays outside).
void EncloseGoal(std::vector<Obstacle>& obs, double gx, double gy) {
  const double h = 0.5, t = 0.3;
  obs.push_back(Rect(gx - h - t, gy - h - t, gx + h + t, gy - h));
  obs.push_back(Rect(gx - h - t, gy + h, gx + h + t, gy + h + t));
  obs.push_back(Rect(gx - h - t, gy - h, gx - h, gy + h));
  obs.push_back(Rect(gx + h, gy - h, gx + h + t, gy + h));
}

geometry::Case Finish(const std::string& family, std::uint64_t seed, bool enclosed, double w,
                      double h, std::vector<Obstacle> obs, geometry::Pose start, double gx,
                      double gy) {
  if (enclosed) EncloseGoal(obs, gx, gy);
  geometry::Case c;
  c.name = "hard-" + family + (enclosed ? "-enclosed-" : "-") + std::to_string(seed);
  c.world = geometry::World(geometry::Box{0, 0, w, h}, std::move(obs));
  c.robot.model = "unicycle";
  c.robot.radius = 0.15;
  c.start = start;
  c.goal = {gx, gy, 0.25};
  c.lambda = 0.1;
  c.max_time = 600.0;  // simulated seconds (the case default)
  c.planner = {{"lambda", c.lambda}, {"max_time", c.max_time}};
  return c;
}

// ---- u-trap ----
// Built with the opening towards +x in a local frame, then turned by k * 90
// degrees about the world's centre.
geometry::Case UTrap(std::uint64_t seed, bool enclosed) {
  Rng r(seed);
  const double L = 20.0;
  const double t = r.U(0.3, 0.6), w = r.U(1.6, 4.0), d = r.U(2.0, 8.0);
  const double half = w / 2 + t;
  const bool sideways = r.B(0.4);
  const bool inside = sideways || r.B(0.5);
  double sx, sy, gx, gy, xb, yc;
  if (!sideways) {  // the open side faces away from the goal
    gx = r.U(1.5, 3.0);
    xb = r.U(gx + 1.6, L - 1.5 - t - d - (inside ? 0.0 : 2.6));
    yc = r.U(1.5 + half, L - 1.5 - half);
    gy = yc + (r.U() - 0.5) * w * 0.6;
    if (inside) {
      sx = xb + t + 0.5 + (d - 0.8) * r.U(0.2, 1.0);
      sy = yc + (r.U() - 0.5) * (w - 1.0);
    } else {
      sx = xb + t + d + r.U(0.8, 2.5);
      sy = yc + (r.U() - 0.5) * (w - 0.8) * 0.8;
    }
  } else {  // open side faces sideways; the goal lies beyond an arm
    xb = r.U(1.5, L - 1.5 - t - d);
    yc = r.U(half + 3.2, L - 1.5 - half);
    gy = r.U(1.5, yc - half - 1.6);
    sx = xb + t + 0.5 + (d - 0.8) * r.U(0.0, 0.6);  // the back half: deep in the trap
    sy = yc + (r.U() - 0.5) * (w - 1.0);
    gx = std::clamp(sx + (r.U() - 0.5) * d * 0.8, xb + t + 0.3, xb + t + d - 0.3);
  }
  struct R {
    double x0, y0, x1, y1;
  };
  std::vector<R> rects{{xb, yc - half, xb + t, yc + half},
                       {xb + t, yc + w / 2, xb + t + d, yc + half},
                       {xb + t, yc - half, xb + t + d, yc - w / 2}};
  const bool mirror = r.B(0.5);
  const int k = r.I(0, 3);
  auto tf = [&](double x, double y) {
    if (mirror) y = L - y;
    for (int i = 0; i < k; ++i) {
      const double nx = L - y, ny = x;  // +90 degrees about (L/2, L/2)
      x = nx;
      y = ny;
    }
    return Point(x, y);
  };
  std::vector<Obstacle> obs;
  for (const R& q : rects) {
    const Point a = tf(q.x0, q.y0), b = tf(q.x1, q.y1);
    obs.push_back(Rect(a.x(), a.y(), b.x(), b.y()));
  }
  const Point s = tf(sx, sy), g = tf(gx, gy);
  const double theta = std::atan2(g.y() - s.y(), g.x() - s.x());  // facing the goal: into the trap
  geometry::Case c =
      Finish("utrap", seed, enclosed, L, L, std::move(obs), {s.x(), s.y(), theta}, g.x(), g.y());
  c.extra["hard"] = {{"depth", d},
                     {"inner_width", w},
                     {"wall", t},
                     {"opening", sideways ? "sideways" : "away"},
                     {"start", inside ? "inside" : "in-front"}};
  return c;
}

// ---- corridors with dead ends and side rooms ----
geometry::Case Corridor(std::uint64_t seed, bool enclosed) {
  Rng r(seed);
  const double t = r.U(0.3, 0.5), W = r.U(1.2, 2.0), p = W + t;
  const int n = static_cast<int>(std::floor((20.0 - t) / p));
  const double L = n * p + t;
  // kind: 0 unused, 1 main corridor, 2 branch, 3 room
  std::vector<int> kind(static_cast<std::size_t>(n) * n, 0);
  auto id = [&](int i, int j) { return j * n + i; };
  std::set<std::pair<int, int>> open;  // connected neighbour cells (a < b)
  auto link = [&](int a, int b) { open.insert({std::min(a, b), std::max(a, b)}); };

  // Main corridor: from column 0 to column n-1, vertical runs between steps
  // of one or two columns to the right, so it never meets itself.
  std::vector<int> path;
  int i = 0, j = r.I(0, n - 1);
  path.push_back(id(i, j));
  kind[id(i, j)] = 1;
  auto step = [&](int ni, int nj) {
    link(id(i, j), id(ni, nj));
    i = ni;
    j = nj;
    kind[id(i, j)] = 1;
    path.push_back(id(i, j));
  };
  while (i < n - 1) {
    const int run = std::min(r.I(1, 2), n - 1 - i);
    for (int q = 0; q < run; ++q) step(i + 1, j);
    if (i == n - 1) break;
    const int target = r.I(0, n - 1);
    while (j != target) step(i, j + (target > j ? 1 : -1));
  }
  const int goal_cell = path.back();

  auto neighbours = [&](int c) {
    std::vector<int> v;
    const int ci = c % n, cj = c / n;
    if (ci > 0) v.push_back(id(ci - 1, cj));
    if (ci < n - 1) v.push_back(id(ci + 1, cj));
    if (cj > 0) v.push_back(id(ci, cj - 1));
    if (cj < n - 1) v.push_back(id(ci, cj + 1));
    return v;
  };
  auto used_cells = [&]() {
    std::vector<int> v;
    for (int c = 0; c < n * n; ++c)
      if (kind[c] == 1 || kind[c] == 2) v.push_back(c);
    return v;
  };
  // Dead-end branches off the corridor (and off earlier branches).
  const int branches = r.I(4, 8);
  for (int b = 0; b < branches; ++b) {
    const auto cells = used_cells();
    int c = cells[r.I(0, static_cast<int>(cells.size()) - 1)];
    if (c == goal_cell) continue;
    const int len = r.I(1, 5);
    for (int q = 0; q < len; ++q) {
      std::vector<int> free;
      for (int nb : neighbours(c))
        if (kind[nb] == 0) free.push_back(nb);
      if (free.empty()) break;
      const int nb = free[r.I(0, static_cast<int>(free.size()) - 1)];
      kind[nb] = 2;
      link(c, nb);
      c = nb;
    }
  }
  // Side rooms: 2 x 2 or 2 x 3 blocks of unused cells with one door.
  const int rooms = r.I(1, 3);
  int made = 0;
  for (int attempt = 0; attempt < 300 && made < rooms; ++attempt) {
    const int rw = r.I(2, 3), rh = r.I(2, 3);
    if (rw * rh > 6) continue;
    const int i0 = r.I(0, n - rw), j0 = r.I(0, n - rh);
    bool ok = true;
    for (int a = i0; a < i0 + rw && ok; ++a)
      for (int b = j0; b < j0 + rh && ok; ++b) ok = kind[id(a, b)] == 0;
    if (!ok) continue;
    std::vector<std::pair<int, int>> doors;
    for (int a = i0; a < i0 + rw; ++a)
      for (int b = j0; b < j0 + rh; ++b)
        for (int nb : neighbours(id(a, b)))
          if ((kind[nb] == 1 || kind[nb] == 2) && nb != goal_cell) doors.push_back({id(a, b), nb});
    if (doors.empty()) continue;
    for (int a = i0; a < i0 + rw; ++a)
      for (int b = j0; b < j0 + rh; ++b) {
        kind[id(a, b)] = 3;
        if (a + 1 < i0 + rw) link(id(a, b), id(a + 1, b));
        if (b + 1 < j0 + rh) link(id(a, b), id(a, b + 1));
      }
    const auto& door = doors[r.I(0, static_cast<int>(doors.size()) - 1)];
    link(door.first, door.second);
    ++made;
  }

  // Walls: a grid line piece between two cells is a wall when either cell is
  // used and they are not connected; the grid's rim counts as unused.
  auto used = [&](int ci, int cj) {
    return ci >= 0 && cj >= 0 && ci < n && cj < n && kind[id(ci, cj)] != 0;
  };
  auto connected = [&](int ai, int aj, int bi, int bj) {
    if (!used(ai, aj) || !used(bi, bj)) return false;
    const int a = id(ai, aj), b = id(bi, bj);
    return open.count({std::min(a, b), std::max(a, b)}) > 0;
  };
  std::vector<Obstacle> obs;
  for (int line = 0; line <= n; ++line) {  // horizontal line y = line * p
    int run = -1;
    for (int k = 0; k <= n; ++k) {
      const bool wall =
          k < n && (used(k, line - 1) || used(k, line)) && !connected(k, line - 1, k, line);
      if (wall && run < 0) run = k;
      if (!wall && run >= 0) {
        obs.push_back(Rect(run * p, line * p, k * p + t, line * p + t));
        run = -1;
      }
    }
  }
  for (int line = 0; line <= n; ++line) {  // vertical line x = line * p
    int run = -1;
    for (int k = 0; k <= n; ++k) {
      const bool wall =
          k < n && (used(line - 1, k) || used(line, k)) && !connected(line - 1, k, line, k);
      if (wall && run < 0) run = k;
      if (!wall && run >= 0) {
        obs.push_back(Rect(line * p, run * p, line * p + t, k * p + t));
        run = -1;
      }
    }
  }
  auto centre = [&](int c) { return Point((c % n) * p + t + W / 2, (c / n) * p + t + W / 2); };
  const Point s = centre(path.front()), s2 = centre(path[1]), g = centre(goal_cell);
  const double theta = std::atan2(s2.y() - s.y(), s2.x() - s.x());
  geometry::Case c =
      Finish("corridor", seed, enclosed, L, L, std::move(obs), {s.x(), s.y(), theta}, g.x(), g.y());
  c.extra["hard"] = {{"corridor_width", W},  {"wall", t},
                     {"cells", n},           {"main_cells", path.size()},
                     {"branches", branches}, {"side_rooms", made}};
  return c;
}

// ---- dense clutter ----
geometry::Case Clutter(std::uint64_t seed, bool enclosed) {
  Rng r(seed);
  const double L = 20.0;
  const int count = r.I(25, 60);
  const bool up = r.B(0.5);
  const Point s(1.2, up ? 1.2 : L - 1.2), g(L - 1.2, up ? L - 1.2 : 1.2);
  std::vector<Obstacle> obs;
  int circles = 0;
  for (int attempt = 0; attempt < 100000 && static_cast<int>(obs.size()) < count; ++attempt) {
    const bool circle = r.B(0.5);
    double R;  // bounding radius
    double a = 0, b = 0, phi = 0;
    if (circle) {
      R = r.U(0.15, 1.0);
    } else {
      a = r.U(0.3, 2.0);
      b = r.U(0.3, 2.0);
      phi = r.U(0, kPi / 2);
      R = 0.5 * std::hypot(a, b);
    }
    const Point p(r.U(R + 0.1, L - R - 0.1), r.U(R + 0.1, L - R - 0.1));
    if ((p - s).norm() < R + 0.9 || (p - g).norm() < R + 0.9) continue;
    if (circle) {
      obs.push_back(Obstacle::MakeCircle(p, R));
      ++circles;
    } else {
      const Point u(std::cos(phi), std::sin(phi)), v(-std::sin(phi), std::cos(phi));
      obs.push_back(Obstacle::MakePolygon({p - a / 2 * u - b / 2 * v, p + a / 2 * u - b / 2 * v,
                                           p + a / 2 * u + b / 2 * v, p - a / 2 * u + b / 2 * v}));
    }
  }
  const double theta = std::atan2(g.y() - s.y(), g.x() - s.x());
  geometry::Case c =
      Finish("clutter", seed, enclosed, L, L, std::move(obs), {s.x(), s.y(), theta}, g.x(), g.y());
  c.extra["hard"] = {{"obstacles", count}, {"circles", circles}};
  return c;
}

// ---- 3 x 3 rooms with doors ----
geometry::Case Rooms(std::uint64_t seed, bool enclosed) {
  Rng r(seed);
  const double L = 20.0, t = 0.3;
  const double c[4] = {0.0, L / 3, 2 * L / 3, L};  // wall centre lines (0 and L: the bounds)
  auto lo = [&](int a) { return a == 0 ? 0.0 : c[a] + t / 2; };
  auto hi = [&](int a) { return a == 2 ? L : c[a + 1] - t / 2; };
  auto room = [](int a, int b) { return b * 3 + a; };
  // Doors: a random spanning tree of the 3 x 3 room graph, plus extra doors.
  std::vector<std::pair<int, int>> pairs;  // adjacent rooms (lower id first)
  for (int b = 0; b < 3; ++b)
    for (int a = 0; a < 3; ++a) {
      if (a < 2) pairs.push_back({room(a, b), room(a + 1, b)});
      if (b < 2) pairs.push_back({room(a, b), room(a, b + 1)});
    }
  std::set<std::pair<int, int>> doors;
  std::vector<int> in_tree{r.I(0, 8)};
  std::vector<char> seen(9, 0);
  seen[in_tree[0]] = 1;
  while (in_tree.size() < 9) {
    std::vector<std::pair<int, int>> frontier;
    for (const auto& pr : pairs)
      if (seen[pr.first] != seen[pr.second]) frontier.push_back(pr);
    const auto pr = frontier[r.I(0, static_cast<int>(frontier.size()) - 1)];
    doors.insert(pr);
    const int nw = seen[pr.first] ? pr.second : pr.first;
    seen[nw] = 1;
    in_tree.push_back(nw);
  }
  for (const auto& pr : pairs)
    if (!doors.count(pr) && r.B(0.25)) doors.insert(pr);
  // Each door: centre along the wall and width.
  struct Door {
    double centre, width;
  };
  auto make_door = [&](double a0, double a1) {
    const double dw = r.U(0.8, 1.3);
    return Door{r.U(a0 + 0.6 + dw / 2, a1 - 0.6 - dw / 2), dw};
  };
  std::vector<Obstacle> obs;
  // Horizontal walls y = c[1], c[2], whole width, cut at their doors.
  for (int line = 1; line <= 2; ++line) {
    std::vector<Door> ds;
    for (int a = 0; a < 3; ++a)
      if (doors.count({room(a, line - 1), room(a, line)})) ds.push_back(make_door(lo(a), hi(a)));
    double x = 0;
    for (const Door& d : ds) {
      obs.push_back(Rect(x, c[line] - t / 2, d.centre - d.width / 2, c[line] + t / 2));
      x = d.centre + d.width / 2;
    }
    obs.push_back(Rect(x, c[line] - t / 2, L, c[line] + t / 2));
  }
  // Vertical walls x = c[1], c[2], one piece per row of rooms.
  for (int line = 1; line <= 2; ++line)
    for (int b = 0; b < 3; ++b) {
      const double y0 = lo(b), y1 = hi(b);
      if (doors.count({room(line - 1, b), room(line, b)})) {
        const Door d = make_door(y0, y1);
        obs.push_back(Rect(c[line] - t / 2, y0, c[line] + t / 2, d.centre - d.width / 2));
        obs.push_back(Rect(c[line] - t / 2, d.centre + d.width / 2, c[line] + t / 2, y1));
      } else {
        obs.push_back(Rect(c[line] - t / 2, y0, c[line] + t / 2, y1));
      }
    }
  // Start and goal in different rooms, two doors apart or more when possible.
  const int rs = r.I(0, 8);
  std::vector<int> dist(9, -1);
  dist[rs] = 0;
  for (int round = 0; round < 9; ++round)
    for (const auto& pr : doors) {
      if (dist[pr.first] >= 0 && dist[pr.second] < 0) dist[pr.second] = dist[pr.first] + 1;
      if (dist[pr.second] >= 0 && dist[pr.first] < 0) dist[pr.first] = dist[pr.second] + 1;
    }
  std::vector<int> far, other;
  for (int q = 0; q < 9; ++q) {
    if (q == rs) continue;
    other.push_back(q);
    if (dist[q] >= 2) far.push_back(q);
  }
  const auto& pool = far.empty() ? other : far;
  const int rg = pool[r.I(0, static_cast<int>(pool.size()) - 1)];
  auto spot = [&](int q) {
    const int a = q % 3, b = q / 3;
    return Point(r.U(lo(a) + 1.2, hi(a) - 1.2), r.U(lo(b) + 1.2, hi(b) - 1.2));
  };
  const Point s = spot(rs), g = spot(rg);
  const double theta = std::atan2(g.y() - s.y(), g.x() - s.x());
  geometry::Case cs =
      Finish("rooms", seed, enclosed, L, L, std::move(obs), {s.x(), s.y(), theta}, g.x(), g.y());
  cs.extra["hard"] = {
      {"doors", doors.size()}, {"start_room", rs}, {"goal_room", rg}, {"room_distance", dist[rg]}};
  return cs;
}

}  // namespace

geometry::Case HardCase(const std::string& family, std::uint64_t seed, bool enclose_goal,
                        nlohmann::json* params) {
  geometry::Case c;
  if (family == "utrap") {
    c = UTrap(seed, enclose_goal);
  } else if (family == "corridor") {
    c = Corridor(seed, enclose_goal);
  } else if (family == "clutter") {
    c = Clutter(seed, enclose_goal);
  } else if (family == "rooms") {
    c = Rooms(seed, enclose_goal);
  } else {
    throw std::invalid_argument("hard: unknown family '" + family + "'");
  }
  // The generators note their draws in extra["hard"]; a case file may not
  // carry unknown keys, so they leave the case here.
  if (params) *params = c.extra.value("hard", nlohmann::json::object());
  c.extra.erase("hard");
  return c;
}

HardWorld LabelCase(geometry::Case c, const std::string& family, std::uint64_t seed, bool enclosed,
                    nlohmann::json params) {
  HardWorld h;
  h.params = std::move(params);
  h.name = c.name;
  h.family = family;
  h.seed = seed;
  h.enclosed = enclosed;
  const auto t0 = std::chrono::steady_clock::now();
  h.bound = ComputeLowerBound(c);
  h.bound_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  h.grid_solvable = geometry::ProbablySolvable(c);
  h.solvable = h.bound.goal_reachable && h.grid_solvable;
  if (h.solvable) {
    double lo = c.robot.radius, hi = 3.0;
    while (hi - lo > 0.005) {
      geometry::Case wider = c;
      wider.robot.radius = 0.5 * (lo + hi);
      (geometry::ProbablySolvable(wider) ? lo : hi) = wider.robot.radius;
    }
    h.bottleneck = lo;
  }
  h.c = std::move(c);
  return h;
}

std::vector<HardWorld> HardSet(int per_family, int enclosed_per_family,
                               void (*progress)(const HardWorld&)) {
  std::vector<HardWorld> out;
  for (const auto& family : HardFamilies()) {
    int got = 0;
    for (std::uint64_t seed = 1; got < per_family && seed < 1000; ++seed) {
      nlohmann::json params;
      geometry::Case c = HardCase(family, seed, false, &params);
      HardWorld h = LabelCase(std::move(c), family, seed, false, std::move(params));
      if (progress) progress(h);
      // Keep the worlds both searches agree are solvable.
      if (!h.solvable) continue;
      out.push_back(std::move(h));
      ++got;
    }
    got = 0;
    for (std::uint64_t seed = 1001; got < enclosed_per_family && seed < 2000; ++seed) {
      nlohmann::json params;
      geometry::Case c = HardCase(family, seed, true, &params);
      HardWorld h = LabelCase(std::move(c), family, seed, true, std::move(params));
      if (progress) progress(h);
      if (h.bound.goal_reachable || h.grid_solvable) continue;
      out.push_back(std::move(h));
      ++got;
    }
  }
  return out;
}

}  // namespace mdle::peers
