// HitMap::ProvenNoPath is a claim ("no way exists"): checked against a
// second, deliberately simple path finder that shares no code with it (a
// fine lattice whose points and edges are checked point by point against
// every obstacle point, brute force), on thousands of random point sets,
// rings with gaps just wider and just narrower than the robot, tangencies,
// and far-away coordinates.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>

#include <cmath>
#include <deque>
#include <numbers>
#include <random>
#include <vector>

#include "planner/hit_map.h"

namespace mdle::planner {
namespace {

// Distance from p to the segment [a, b].
double SegmentDistance(const Point& p, const Point& a, const Point& b) {
  const Point d = b - a;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

bool SegmentKeeps(const Point& a, const Point& b, const std::vector<Point>& pts, double r) {
  for (const Point& q : pts)
    if (SegmentDistance(q, a, b) < r) return false;
  return true;
}

// A witness path, if the simple finder has one: lattice points of spacing
// `step` over [lo, hi]^2, an edge wherever the straight segment keeps r
// from every point; the start joins every lattice point it sees within two
// steps; the goal is reached at a lattice point inside B(goal, tol).
bool WitnessPathExists(const Point& start, const Point& goal, double tol, double r,
                       const std::vector<Point>& pts, Point lo, Point hi, double step) {
  const int nx = static_cast<int>((hi.x() - lo.x()) / step) + 1;
  const int ny = static_cast<int>((hi.y() - lo.y()) / step) + 1;
  auto at = [&](int i, int j) { return Point(lo.x() + i * step, lo.y() + j * step); };
  std::vector<char> seen(static_cast<std::size_t>(nx) * ny, 0);
  std::deque<int> queue;
  if ((start - goal).norm() <= tol) return true;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      if ((at(i, j) - start).norm() <= 2 * step && SegmentKeeps(start, at(i, j), pts, r)) {
        seen[j * nx + i] = 1;
        queue.push_back(j * nx + i);
      }
  while (!queue.empty()) {
    const int k = queue.front();
    queue.pop_front();
    const int i = k % nx, j = k / nx;
    if ((at(i, j) - goal).norm() <= tol) return true;
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        const int a = i + di, b = j + dj;
        if ((di == 0 && dj == 0) || a < 0 || b < 0 || a >= nx || b >= ny) continue;
        if (seen[b * nx + a] || !SegmentKeeps(at(i, j), at(a, b), pts, r)) continue;
        seen[b * nx + a] = 1;
        queue.push_back(b * nx + a);
      }
  }
  return false;
}

// A ring of points of radius R around c, spaced `gap` apart, with one
// opening of width `opening` (0: none) at angle 0.
std::vector<Point> Ring(const Point& c, double R, double gap, double opening) {
  std::vector<Point> pts;
  const double a0 = opening > 0 ? 2 * std::asin(std::min(1.0, opening / (2 * R))) : 0.0;
  const double span = 2 * std::numbers::pi - a0;
  const int n = static_cast<int>(std::ceil(span * R / gap));
  for (int k = 0; k <= (opening > 0 ? n : n - 1); ++k) {
    const double a = a0 / 2 + span * k / n;
    pts.push_back(c + R * Point(std::cos(a), std::sin(a)));
  }
  return pts;
}

TEST(HitMap, EnclosedGoalIsProven) {
  const double r = 0.15;
  HitMap map(r, 0.35, 0.1);
  for (const Point& p : Ring(Point(5, 5), 1.5, 0.25, 0)) map.Add(p);
  EXPECT_TRUE(map.ProvenNoPath(Point(0, 0), Point(5, 5), 0.25, r));
  // and from inside, out
  EXPECT_TRUE(map.ProvenNoPath(Point(5, 5), Point(0, 0), 0.25, r));
  // Not with a goal region that reaches the ring, nor for a smaller robot.
  EXPECT_FALSE(map.ProvenNoPath(Point(0, 0), Point(5, 5), 1.6, r));
  // A goal region inside the ring, short of it: still none.
  EXPECT_TRUE(map.ProvenNoPath(Point(0, 0), Point(5, 5), 1.4, r));
  EXPECT_FALSE(map.ProvenNoPath(Point(0, 0), Point(5, 5), 0.25, 0.12));
  // A start inside the ring and a goal inside too: nothing between them.
  EXPECT_FALSE(map.ProvenNoPath(Point(4.5, 5), Point(5.5, 5), 0.1, r));
}

TEST(HitMap, GapWiderThanTheRobotIsNotClosed) {
  const double r = 0.15;
  for (double extra : {0.005, 0.02, 0.06, 0.2}) {
    HitMap map(r, 0.35, 0.1);
    for (const Point& p : Ring(Point(5, 5), 1.5, 0.25, 2 * r + extra)) map.Add(p);
    EXPECT_FALSE(map.ProvenNoPath(Point(0, 0), Point(5, 5), 0.25, r)) << extra;
    EXPECT_TRUE(map.Plan(Point(0, 0), Point(5, 5), 0.25).found) << extra;
  }
}

TEST(HitMap, TangentGapIsNotClosed) {
  // Two points exactly 2r apart: the robot's centre passes touching both.
  const double r = 0.15;
  HitMap map(1.1 * r, 0.35, 0.1);
  // A wall of points 0.2 apart from (3, -5) to (3, 5) but for two points at
  // y = +-r, so the gap is exactly 2r.
  for (double y = -5; y <= 5.0001; y += 0.02)
    if (std::abs(y) >= r - 1e-12) map.Add(Point(3, y));
  map.Add(Point(3, r));
  map.Add(Point(3, -r));
  // Walls closing the sides so the gap is the only way.
  for (double x = -2; x <= 8.0001; x += 0.02) {
    map.Add(Point(x, 5));
    map.Add(Point(x, -5));
  }
  for (double y = -5; y <= 5.0001; y += 0.02) {
    map.Add(Point(-2, y));
    map.Add(Point(8, y));
  }
  EXPECT_FALSE(map.ProvenNoPath(Point(0, 0), Point(6, 0), 0.2, r));
  // A robot a tenth wider cannot pass, and the proof sees that.
  EXPECT_TRUE(map.ProvenNoPath(Point(0, 0), Point(6, 0), 0.2, r * 1.1));
}

// The claim against the witness finder on random point sets.
void RandomClaims(double offset, int trials, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int proven = 0, witnessed = 0;
  for (int t = 0; t < trials; ++t) {
    const double r = 0.1 + 0.2 * u(rng);
    const double cell = 0.05 + 0.15 * u(rng);
    HitMap map(r, 0.3, cell);
    const Point o(offset, -offset);
    const Point start = o + Point(0.5, 0.5), goal = o + Point(3.5, 3.5);
    std::vector<Point> pts;
    // A ring around the goal with random spacing near 2r and a random
    // opening, plus clutter.
    const double spacing = 2 * r * (0.7 + 0.6 * u(rng));
    const double opening = u(rng) < 0.5 ? 0.0 : 2 * r * (0.8 + 0.6 * u(rng));
    for (const Point& p : Ring(goal, 0.6 + 0.8 * u(rng), spacing, opening)) pts.push_back(p);
    const int clutter = static_cast<int>(30 * u(rng));
    for (int k = 0; k < clutter; ++k) pts.push_back(o + Point(4 * u(rng), 4 * u(rng)));
    // Nothing on the start or the goal itself.
    std::erase_if(pts, [&](const Point& p) { return (p - start).norm() < r || (p - goal).norm() < r + 0.1; });
    for (const Point& p : pts) map.Add(p);
    const bool claim = map.ProvenNoPath(start, goal, 0.1, r);
    const bool witness = WitnessPathExists(start, goal, 0.1, r, pts, o + Point(-1.5, -1.5),
                                           o + Point(5.5, 5.5), r / 3);
    proven += claim;
    witnessed += witness;
    ASSERT_FALSE(claim && witness) << "trial " << t << ": no-path claimed, but a path exists (r " << r
                                   << ", cell " << cell << ")";
  }
  // Both outcomes occur (the test is not vacuous).
  EXPECT_GT(proven, trials / 20);
  EXPECT_GT(witnessed, trials / 20);
}

// MDLE_TEST_SCALE (the sanitizer pass sets 0.3) runs that share of the trials.
int Scaled(int trials) {
  const char* s = std::getenv("MDLE_TEST_SCALE");
  const double f = s != nullptr && *s != '\0' ? std::atof(s) : 1.0;
  return std::max(100, static_cast<int>(trials * std::clamp(f, 0.0, 1.0)));
}

TEST(HitMap, NoPathClaimsNeverRefutedRandom) { RandomClaims(0.0, Scaled(1500), 7); }
TEST(HitMap, NoPathClaimsNeverRefutedFarAway) { RandomClaims(1.0e5, 300, 11); }

TEST(HitMap, WayKeepsClearOfPointsWhenItCan) {
  const double r = 0.15;
  HitMap map(r, 0.35, 0.1);
  // A wall from (2, -3) to (2, 3): the way goes round an end.
  std::vector<Point> pts;
  for (double y = -3; y <= 3.0001; y += 0.05) pts.push_back(Point(2, y));
  for (const Point& p : pts) map.Add(p);
  const HitMap::Way way = map.Plan(Point(0, 0), Point(4, 0), 0.2);
  ASSERT_TRUE(way.found);
  for (std::size_t i = 1; i + 1 < way.points.size(); ++i)
    EXPECT_TRUE(SegmentKeeps(way.points[i - 1], way.points[i], pts, r)) << i;
  // Round the end: at least 2 * hypot(2, 3) long.
  EXPECT_GT(way.length, 2 * std::hypot(2.0, 3.0));
  EXPECT_LT(way.length, 2 * std::hypot(2.0, 3.0) * 1.35);
}

// The way through disks stays in them (every segment, densely sampled),
// keeps clear of the points, and is near the shortest path in their union.
TEST(HitMap, WayInDisksStaysInTheUnion) {
  HitMap map(0.15, 0.35, 0.1);
  // An L of three disks; a point near the inner corner.
  const std::vector<geometry::Disk> disks{{Point(0, 0), 1.0}, {Point(1.5, 0), 1.0}, {Point(1.5, 1.5), 1.0}};
  const Point hit(0.9, 0.9);
  map.Add(hit);
  const double keep = 0.23;
  const HitMap::Way way = map.WayInDisks(Point(-0.5, 0), Point(1.5, 2.0), 0.1, disks, keep);
  ASSERT_TRUE(way.found);
  ASSERT_GE(way.points.size(), 2u);
  for (std::size_t i = 1; i < way.points.size(); ++i) {
    const Point a = way.points[i - 1], b = way.points[i];
    for (int k = 0; k <= 100; ++k) {
      const Point p = a + (b - a) * (k / 100.0);
      bool in = false;
      for (const auto& d : disks) in = in || (p - d.center).norm() < d.radius;
      EXPECT_TRUE(in) << p.transpose();
    }
    if (i + 1 < way.points.size()) EXPECT_GT(SegmentDistance(hit, a, b), keep - 1e-9);
  }
  // The straight segment is blocked by the corner point's clearance; the way
  // is longer than it and not much longer than going round the point.
  const double direct = (Point(1.5, 2.0) - Point(-0.5, 0)).norm();
  EXPECT_GT(way.length, direct - 0.1);
  EXPECT_LT(way.length, 1.25 * direct);
  // Disks that do not meet: no way.
  const std::vector<geometry::Disk> apart{{Point(0, 0), 1.0}, {Point(5, 0), 1.0}};
  EXPECT_FALSE(map.WayInDisks(Point(0, 0), Point(5, 0), 0.1, apart, keep).found);
}

}  // namespace
}  // namespace mdle::planner
