// Issue 12, "Exact means exact": the exact disk-versus-obstacle queries
// (ExactCompareClearance, ExactDiskIsFree, ExactFreeRadius) and the
// disk-union predicates checked against an independent reference at scales
// from 1e-6 to 1e15, with obstacles far larger than the disks (a circle of
// radius 2^53, triangles with vertices near 1e12, thin slivers), exact
// tangencies and the two regressions of the issue.
//
// The reference is boost::multiprecision::cpp_rational (not the library's
// Gmpq, not CGAL), straight from the definitions: the open disk B(p, r) is
// free iff p is strictly inside the walls, in no closed obstacle, and every
// wall, edge and circle is at distance >= r (world.h: obstacles are closed,
// the disk is open, so a tangent disk is free). The squared distance to a
// segment uses the clamped projection parameter, a rational, so every
// comparison is exact.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <limits>
#include <random>
#include <vector>

#include <boost/multiprecision/cpp_int.hpp>
#include <gtest/gtest.h>

#include "geometry/predicates.h"
#include "geometry/world.h"

namespace {

using namespace mdle::geometry;
using Rat = boost::multiprecision::cpp_rational;

constexpr double kInf = std::numeric_limits<double>::infinity();

Rat Q(double d) { return Rat(d); }  // exact: a double is a dyadic rational

int SignOf(const Rat& x) { return x < 0 ? -1 : (x > 0 ? 1 : 0); }

// ---- the reference ----

Rat RefSquaredDistanceToSegment(const Point& p, const Point& a, const Point& b) {
  const Rat ax = Q(a.x()), ay = Q(a.y());
  const Rat ex = Q(b.x()) - ax, ey = Q(b.y()) - ay;
  const Rat px = Q(p.x()), py = Q(p.y());
  const Rat ee = ex * ex + ey * ey;
  Rat t = ((px - ax) * ex + (py - ay) * ey) / ee;
  if (t < 0) t = 0;
  if (t > 1) t = 1;
  const Rat qx = ax + t * ex - px, qy = ay + t * ey - py;
  return qx * qx + qy * qy;
}

// Closed polygon contains p: on an edge, or an odd number of crossings of the
// ray to +x (the crossing abscissa is a rational).
bool RefPolygonContains(const std::vector<Point>& poly, const Point& p) {
  const size_t n = poly.size();
  for (size_t i = 0; i < n; ++i)
    if (RefSquaredDistanceToSegment(p, poly[i], poly[(i + 1) % n]) == 0) return true;
  bool inside = false;
  const Rat px = Q(p.x()), py = Q(p.y());
  for (size_t i = 0; i < n; ++i) {
    const Point& a = poly[i];
    const Point& b = poly[(i + 1) % n];
    const Rat ay = Q(a.y()), by = Q(b.y());
    if ((ay > py) == (by > py)) continue;
    const Rat x = Q(a.x()) + (py - ay) * (Q(b.x()) - Q(a.x())) / (by - ay);
    if (px < x) inside = !inside;
  }
  return inside;
}

bool RefCircleContains(const Disk& d, const Point& p) {
  const Rat dx = Q(p.x()) - Q(d.center.x()), dy = Q(p.y()) - Q(d.center.y());
  return dx * dx + dy * dy <= Q(d.radius) * Q(d.radius);
}

// sign(clearance(p) - r), r > 0 finite.
int RefCompareClearance(const World& w, const Point& p, double r) {
  const Box& b = w.bounds();
  if (!(b.xmin < p.x() && p.x() < b.xmax && b.ymin < p.y() && p.y() < b.ymax)) return -1;
  for (const Obstacle& o : w.obstacles()) {
    const bool in = o.kind == Obstacle::Kind::kCircle ? RefCircleContains(o.circle, p)
                                                       : RefPolygonContains(o.polygon, p);
    if (in) return -1;
  }
  const Rat px = Q(p.x()), py = Q(p.y()), rr = Q(r);
  int s = 1;
  for (const Rat& gap : {px - Q(b.xmin), Q(b.xmax) - px, py - Q(b.ymin), Q(b.ymax) - py})
    s = std::min(s, SignOf(gap - rr));
  for (const Obstacle& o : w.obstacles()) {
    if (o.kind == Obstacle::Kind::kCircle) {
      const Rat dx = px - Q(o.circle.center.x()), dy = py - Q(o.circle.center.y());
      const Rat sum = Q(o.circle.radius) + rr;
      s = std::min(s, SignOf(dx * dx + dy * dy - sum * sum));
    } else {
      const size_t n = o.polygon.size();
      for (size_t i = 0; i < n; ++i)
        s = std::min(s, SignOf(RefSquaredDistanceToSegment(p, o.polygon[i], o.polygon[(i + 1) % n]) -
                               rr * rr));
    }
  }
  return s;
}

bool RefPointInDisk(const Point& p, const Disk& d) { return RefCircleContains(d, p); }
bool RefDisksIntersect(const Disk& a, const Disk& b) {
  const Rat dx = Q(a.center.x()) - Q(b.center.x()), dy = Q(a.center.y()) - Q(b.center.y());
  const Rat s = Q(a.radius) + Q(b.radius);
  return dx * dx + dy * dy <= s * s;
}
bool RefDisksOverlap(const Disk& a, const Disk& b) {
  const Rat dx = Q(a.center.x()) - Q(b.center.x()), dy = Q(a.center.y()) - Q(b.center.y());
  const Rat s = Q(a.radius) + Q(b.radius);
  return dx * dx + dy * dy < s * s;
}
bool RefDiskInDisk(const Disk& a, const Disk& b) {
  const Rat gap = Q(b.radius) - Q(a.radius);
  if (gap < 0) return false;
  const Rat dx = Q(a.center.x()) - Q(b.center.x()), dy = Q(a.center.y()) - Q(b.center.y());
  return dx * dx + dy * dy <= gap * gap;
}

// ---- random cases ----

struct Rng {
  std::mt19937_64 gen;
  explicit Rng(std::uint64_t seed) : gen(seed) {}
  double U(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(gen); }
  int Int(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(gen); }
  double LogU(double lo, double hi) { return std::pow(10.0, U(std::log10(lo), std::log10(hi))); }
  double Sign() { return Int(0, 1) ? 1.0 : -1.0; }
};

// Tallies against the reference; "false free" is the unsound direction.
struct Tally {
  long cases = 0, free = 0, tangent = 0, false_free = 0, false_blocked = 0, sign_mismatch = 0;
  void Add(int prod_sign, int ref_sign) {
    ++cases;
    free += ref_sign >= 0;
    tangent += ref_sign == 0;
    const bool prod_free = prod_sign >= 0, ref_free = ref_sign >= 0;
    false_free += prod_free && !ref_free;
    false_blocked += !prod_free && ref_free;
    sign_mismatch += prod_sign != ref_sign;
  }
  void Report(const char* what) const {
    std::cout << "[exact-scale] " << what << ": " << cases << " cases, " << free << " free ("
              << tangent << " exactly tangent), false free " << false_free
              << ", free reported not free " << false_blocked << ", sign mismatches "
              << sign_mismatch << "\n";
  }
};

// Walls far enough not to decide, close enough to keep every coordinate sane:
// a square of half-size h around p, strictly containing p.
Box WallsAround(const Point& p, double h) {
  Box b{p.x() - h, p.y() - h, p.x() + h, p.y() + h};
  b.xmin = std::min(b.xmin, std::nextafter(p.x(), -kInf));
  b.ymin = std::min(b.ymin, std::nextafter(p.y(), -kInf));
  b.xmax = std::max(b.xmax, std::nextafter(p.x(), kInf));
  b.ymax = std::max(b.ymax, std::nextafter(p.y(), kInf));
  return b;
}

// Radii near the decision boundary: the float distance perturbed by a few
// ulps or by relative amounts, or a random radius of the disk's scale.
double RadiusNear(Rng& g, double approx, double scale) {
  approx = std::abs(approx);
  switch (g.Int(0, 5)) {
    case 0: return scale * g.U(0.1, 10.0);
    case 5: return approx * (1.0 - g.LogU(1e-10, 0.9));  // below the float distance
    case 1: {
      double r = approx;
      for (int k = g.Int(-4, 4); k != 0; k += k > 0 ? -1 : 1) r = std::nextafter(r, k > 0 ? kInf : 0.0);
      return r;
    }
    case 2: return approx * (1.0 + g.Sign() * g.LogU(1e-16, 1e-6));
    case 3: return approx + g.Sign() * g.LogU(1e-9, 1.0) * scale;
    default: return approx;
  }
}

double FloatSegmentDistance(const Point& p, const Point& a, const Point& b) {
  const Point e = b - a;
  const double t = std::clamp((p - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * e)).norm();
}

// Checks one query: ExactCompareClearance and ExactDiskIsFree against the reference.
void Check(const World& w, const Point& p, double r, Tally& t) {
  if (!(r > 0) || !std::isfinite(r)) return;
  const int ref = RefCompareClearance(w, p, r);
  const int prod = ExactCompareClearance(w, p, r);
  EXPECT_EQ(ExactDiskIsFree(w, p, r), prod >= 0);
  if (prod >= 0 && ref < 0)
    ADD_FAILURE() << "false free: p = (" << p.x() << ", " << p.y() << "), r = " << r;
  t.Add(prod, ref);
}

// ExactFreeRadius returns a radius the reference proves free, and the next
// double up is not (unless the hint bound it).
void CheckFreeRadius(const World& w, const Point& p, double hint, Tally& t) {
  const double r = ExactFreeRadius(w, p, hint);
  ++t.cases;
  t.free += r > 0;  // here: a positive radius returned
  if (r == 0) {
    // only when p itself is blocked
    const bool blocked = RefCompareClearance(w, p, std::numeric_limits<double>::min()) < 0;
    if (!blocked) ++t.false_blocked;
    return;
  }
  if (RefCompareClearance(w, p, r) < 0) {
    ++t.false_free;
    ADD_FAILURE() << "ExactFreeRadius not free: p = (" << p.x() << ", " << p.y() << "), r = " << r;
  }
  if (r < hint && RefCompareClearance(w, p, std::nextafter(r, kInf)) >= 0) ++t.false_blocked;
}

// ---- disk vs circle obstacle far larger than the disk ----

TEST(ExactScaleTest, ReferenceTakesDoublesExactly) {
  EXPECT_EQ(Q(0.1), Rat(3602879701896397) / Rat(36028797018963968));
  EXPECT_EQ(Q(1e15) * Q(1e15), Rat(1000000000000000) * Rat(1000000000000000));
  EXPECT_EQ(Q(std::ldexp(1.0, 53)) + 1, Rat(9007199254740993));
}

TEST(ExactScaleTest, DiskVersusHugeCircleMatchesExactReference) {
  Rng g(12001);
  Tally t, fr;
  for (int i = 0; i < 3000; ++i) {
    const double s = g.LogU(1e-6, 1e15);  // the disk's scale
    double R;
    switch (g.Int(0, 2)) {
      case 0: R = std::ldexp(1.0, 53); break;
      case 1: R = std::min(1e18, s * g.LogU(1e3, 1e12)); break;
      default: R = g.LogU(1e6, 1e15); break;
    }
    const double th = g.U(0, 2 * M_PI);
    const Point u(std::cos(th), std::sin(th));
    const double delta = g.Sign() * s * g.LogU(1e-3, 3.0);
    Point c, p;
    if (i % 2 == 0) {  // anywhere
      c = Point(g.Sign() * g.LogU(1e-6, 1e15), g.Sign() * g.LogU(1e-6, 1e15));
      p = c + (R + delta) * u;
    } else {  // the disk and the walls near a point q of any scale, the circle's centre far off
      const Point q(g.Sign() * g.LogU(1e-6, 1e15), g.Sign() * g.LogU(1e-6, 1e15));
      c = q - (R + delta) * u;
      p = q;
    }
    const double approx = (p - c).norm() - R;
    const double r = RadiusNear(g, approx, s);
    const World w(WallsAround(p, std::max(8 * std::abs(r), 1e-3 * s) + 1e-12 * p.cwiseAbs().maxCoeff()),
                  {Obstacle::MakeCircle(c, R)});
    Check(w, p, r, t);
    if (i % 10 == 0) CheckFreeRadius(w, p, std::abs(r) * 2 + 1e-300, fr);
  }
  t.Report("disk vs huge circle");
  fr.Report("ExactFreeRadius vs huge circle");
  EXPECT_EQ(t.false_free, 0);
  EXPECT_EQ(fr.false_free, 0);
  EXPECT_EQ(t.sign_mismatch, 0);  // exact: complete too
  EXPECT_EQ(fr.false_blocked, 0);
}

// ---- disk vs polygons far larger than the disk, and thin slivers ----

TEST(ExactScaleTest, DiskVersusHugeTrianglesAndSliversMatchesExactReference) {
  Rng g(12002);
  Tally t, fr;
  for (int i = 0; i < 3000; ++i) {
    const double s = g.LogU(1e-6, 1e15);
    const double L = std::min(1e16, s * g.LogU(1e2, 1e14));  // the obstacle's scale
    const Point o(g.Sign() * g.LogU(1e-6, 1e12), g.Sign() * g.LogU(1e-6, 1e12));
    std::vector<Point> tri;
    const int kind = g.Int(0, 2);
    if (kind == 0) {  // vertices near 1e12
      for (int k = 0; k < 3; ++k) tri.push_back(Point(1e12 + g.U(-1, 1) * L, 1e12 + g.U(-1, 1) * L));
    } else if (kind == 1) {  // general triangle of size L around o
      for (int k = 0; k < 3; ++k) tri.push_back(o + L * Point(g.U(-1, 1), g.U(-1, 1)));
    } else {  // thin sliver: long edge, apex a hair off its middle
      const Point a = o + L * Point(g.U(-1, 1), g.U(-1, 1));
      const Point b = o + L * Point(g.U(-1, 1), g.U(-1, 1));
      const Point n = Point(a.y() - b.y(), b.x() - a.x()).normalized();
      tri = {a, b, 0.5 * (a + b) + g.LogU(1e-9, 1e-3) * L * n};
    }
    if (PolygonDefect(tri)) continue;
    if (i % 2 == 1) {
      // The disk and the walls near a point q of any scale, the triangle huge:
      // a long edge passes near q, the apex is far off on one side.
      const Point q(g.Sign() * g.LogU(1e-6, 1e15), g.Sign() * g.LogU(1e-6, 1e15));
      const double th = g.U(0, 2 * M_PI);
      const Point d(std::cos(th), std::sin(th)), n(-d.y(), d.x());
      const double big = std::max(L, g.LogU(1e9, 1e13));
      const Point off = g.Sign() * s * g.LogU(1e-3, 3.0) * n;
      tri = {q + off + big * g.U(0.5, 1.5) * d, q + off - big * g.U(0.5, 1.5) * d,
             q + off + big * g.U(-1, 1) * d + g.Sign() * big * g.LogU(1e-6, 1.0) * n};
      if (PolygonDefect(tri)) continue;
      double approx = kInf;
      for (int k = 0; k < 3; ++k) approx = std::min(approx, FloatSegmentDistance(q, tri[k], tri[(k + 1) % 3]));
      const double r = RadiusNear(g, approx, s);
      const World w(WallsAround(q, std::max(8 * std::abs(r), 1e-3 * s) + 1e-12 * q.cwiseAbs().maxCoeff()),
                    {Obstacle::MakePolygon(tri)});
      Check(w, q, r, t);
      if (i % 10 == 1) CheckFreeRadius(w, q, std::abs(r) * 2 + 1e-300, fr);
      continue;
    }
    // A point near an edge (or a vertex), on either side.
    const int e = g.Int(0, 2);
    const Point a = tri[e], b = tri[(e + 1) % 3];
    const Point dir = b - a;
    const Point n = Point(-dir.y(), dir.x()).normalized();
    const double u = g.Int(0, 4) == 0 ? g.U(-0.01, 0.01) : g.U(0, 1);
    const Point p = a + u * dir + g.Sign() * s * g.LogU(1e-3, 3.0) * n;
    double approx = kInf;
    for (int k = 0; k < 3; ++k) approx = std::min(approx, FloatSegmentDistance(p, tri[k], tri[(k + 1) % 3]));
    const double r = RadiusNear(g, approx, s);
    const World w(WallsAround(p, std::max(8 * std::abs(r), 1e-3 * s) + 1e-12 * p.cwiseAbs().maxCoeff()),
                  {Obstacle::MakePolygon(tri)});
    Check(w, p, r, t);
    if (i % 10 == 0) CheckFreeRadius(w, p, std::abs(r) * 2 + 1e-300, fr);
  }
  t.Report("disk vs huge triangles and slivers");
  fr.Report("ExactFreeRadius vs huge triangles and slivers");
  EXPECT_GT(t.cases, 2500);
  EXPECT_EQ(t.false_free, 0);
  EXPECT_EQ(fr.false_free, 0);
  EXPECT_EQ(t.sign_mismatch, 0);
  EXPECT_EQ(fr.false_blocked, 0);
}

// ---- exact tangencies: the disk touches the obstacle, so it is free ----

TEST(ExactScaleTest, ExactTangenciesAreFreeAndOneUlpMoreIsNot) {
  Rng g(12003);
  Tally t;
  long tangent = 0;
  for (int i = 0; i < 1500; ++i) {
    const int e = g.Int(-20, 50);  // 2^-20 ~ 1e-6 .. 2^50 ~ 1e15
    const double unit = std::ldexp(1.0, e);
    // integer multiples of unit (< 2^31 of them), so every sum below is exact
    const Point c(unit * g.Int(-(1 << 30), 1 << 30), unit * g.Int(-(1 << 30), 1 << 30));
    const double T = 5 * unit;  // |(3, 4) unit| = T
    const Point p = c + Point(3 * unit, 4 * unit);
    double R, r;
    World w;
    if (i % 2 == 0) {
      // circle: R + r = T exactly (Sterbenz: R in [T/2, T))
      R = T * g.U(0.5, 1.0);
      if (g.Int(0, 2) == 0) R = std::nextafter(T, 0.0);
      r = T - R;
      w = World(WallsAround(p, 4 * T), {Obstacle::MakeCircle(c, R)});
    } else {
      // a huge square whose edge passes at distance r from p, or a vertex at (3,4) r
      const double big = std::ldexp(1.0, std::min(e + 40, 60));
      r = T;
      const Point v = p - Point(3 * unit, 4 * unit);  // a vertex, if the corner is at v
      if (g.Int(0, 1)) {
        const double y0 = p.y() - r;  // top edge at y0, the square below it
        w = World(WallsAround(p, 4 * T),
                  {Obstacle::MakePolygon({{p.x() - big, y0 - big}, {p.x() + big, y0 - big},
                                          {p.x() + big, y0}, {p.x() - big, y0}})});
      } else {
        w = World(WallsAround(p, 4 * T),
                  {Obstacle::MakePolygon({{v.x() - big, v.y() - big}, {v.x(), v.y() - big},
                                          v, {v.x() - big, v.y()}})});
      }
    }
    const int ref = RefCompareClearance(w, p, r);
    tangent += ref == 0;
    Check(w, p, r, t);
    Check(w, p, std::nextafter(r, kInf), t);
    Check(w, p, std::nextafter(r, 0.0), t);
    if (ref == 0) {
      EXPECT_TRUE(ExactDiskIsFree(w, p, r));
      EXPECT_FALSE(ExactDiskIsFree(w, p, std::nextafter(r, kInf)));
      EXPECT_EQ(ExactFreeRadius(w, p, 2 * r), r);
    }
  }
  t.Report("exact tangencies (+- 1 ulp)");
  std::cout << "[exact-scale] exact tangencies constructed: " << tangent << "\n";
  EXPECT_GT(tangent, 700);
  EXPECT_EQ(t.false_free, 0);
  EXPECT_EQ(t.sign_mismatch, 0);
}

// ---- the two regressions of issue 12 ----

// A world [0,10]^2 crossed by the rim of a circle of radius 2^53: the float
// distance (|p - c| - R) is off by about 1, so the old filter, whose bound
// 1e-9 * max(bounds, |p|, r, 1) ignored the obstacle, passed an overlapping disk.
TEST(ExactScaleTest, RegressionHugeCircleOverlapIsNotFree) {
  const double R = std::ldexp(1.0, 53);
  const World w(Box{0, 0, 10, 10}, {Obstacle::MakeCircle({5 - R, 5}, R)});
  for (const auto& [p, r] : {std::pair{Point(6.981740348367763, 4.545419583098643), 1.99999998},
                             std::pair{Point(8.055098475906457, 2.7956212316547955), 3.99999998},
                             std::pair{Point(8.343060415679478, 4.39490361114548), 3.99999998}}) {
    ASSERT_LT(RefCompareClearance(w, p, r), 0);  // the reference: it overlaps
    // the float distance exceeds r by more than the old bound (1e-8 here)
    EXPECT_GT((p - Point(5 - R, 5)).norm() - R - r, 1e-8);
    EXPECT_FALSE(ExactDiskIsFree(w, p, r));
    EXPECT_EQ(ExactCompareClearance(w, p, r), -1);
    const double fr = ExactFreeRadius(w, p, 10.0);
    EXPECT_LT(fr, r);
    EXPECT_GE(RefCompareClearance(w, p, fr), 0);
    EXPECT_LT(RefCompareClearance(w, p, std::nextafter(fr, kInf)), 0);
  }
}

// The same with a triangle whose vertices are near 1e12 and whose edge
// crosses [0,10]^2: the float segment distance is off by ~1e-4.
TEST(ExactScaleTest, RegressionTriangleNear1e12OverlapIsNotFree) {
  const std::vector<Point> tri{{-1e12, -3e11 + 1.0}, {1e12 + 7.0, 3e11 + 9.0}, {0, 1e12}};
  ASSERT_FALSE(PolygonDefect(tri));
  const World w(Box{0, 0, 10, 10}, {Obstacle::MakePolygon(tri)});
  for (const auto& [p, r] : {std::pair{Point(8.952342465006595, 3.930838139193912), 2.590802087739764},
                             std::pair{Point(2.4493945741755203, 4.299049180244456), 0.3695115529943018},
                             std::pair{Point(2.5977600523181534, 2.5777988738688586), 2.0608028378103977}}) {
    ASSERT_LT(RefCompareClearance(w, p, r), 0);
    // the float distance exceeds r by more than the old bound (1e-8 here)
    EXPECT_GT(FloatSegmentDistance(p, tri[0], tri[1]) - r, 1e-8);
    EXPECT_FALSE(ExactDiskIsFree(w, p, r));
    const double fr = ExactFreeRadius(w, p, 10.0);
    EXPECT_LT(fr, r);
    EXPECT_GE(RefCompareClearance(w, p, fr), 0);
    EXPECT_LT(RefCompareClearance(w, p, std::nextafter(fr, kInf)), 0);
  }
}

// Non-finite radii and points are never free; a finite far point is decided.
TEST(ExactScaleTest, NonFiniteInputsAreNeverFree) {
  const World w(Box{0, 0, 10, 10}, {Obstacle::MakeCircle({5, 5}, 1)});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(ExactDiskIsFree(w, {1, 1}, nan));
  EXPECT_FALSE(ExactDiskIsFree(w, {1, 1}, kInf));
  EXPECT_FALSE(ExactDiskIsFree(w, {nan, 1}, 0.5));
  EXPECT_FALSE(ExactDiskIsFree(w, {kInf, 1}, 0.5));
  EXPECT_FALSE(ExactObstacleAt(w, {nan, nan}).has_value());
  EXPECT_TRUE(ExactSegmentHitsObstacle(w, {1, 1}, {nan, 1}));
  EXPECT_EQ(ExactFreeRadius(w, {1, 1}, nan), 0.0);
  EXPECT_EQ(ExactFreeRadius(w, {1, 1}, kInf), 1.0);  // the walls
  // A world whose obstacle reaches 1e308 (its squares overflow every float
  // filter): decided exactly, as the reference does.
  const World big(Box{-1e300, -1e300, 1e300, 1e300},
                  {Obstacle::MakeCircle({1e308, 0}, 1e308 - 5e299)});
  for (const auto& [p, r] : {std::pair{Point(4e299, 0), 2e299}, std::pair{Point(4e299, 0), 0.5e299},
                             std::pair{Point(0, 0), 1e299}, std::pair{Point(9e299, 0), 2e299},
                             std::pair{Point(-4e299, 9e299), 0.9e299}}) {
    const int ref = RefCompareClearance(big, p, r);
    EXPECT_EQ(ExactCompareClearance(big, p, r), ref) << p.transpose() << " " << r;
    const double fr = ExactFreeRadius(big, p, 1e300);
    EXPECT_GE(fr, 0.0);
    if (fr > 0) EXPECT_GE(RefCompareClearance(big, p, fr), 0);
    EXPECT_LT(RefCompareClearance(big, p, std::nextafter(fr, kInf)), 0);
  }
  EXPECT_EQ(RefCompareClearance(big, {4e299, 0}, 2e299), -1);
  EXPECT_EQ(RefCompareClearance(big, {4e299, 0}, 0.5e299), 1);
}

// ---- disk-union predicates at extreme scales ----

TEST(ExactScaleTest, DiskPredicatesMatchExactReferenceAtExtremeScales) {
  Rng g(12004);
  long n = 0, wrong = 0, boundary = 0;
  for (int i = 0; i < 4000; ++i) {
    const Point c(g.Sign() * g.LogU(1e-6, 1e15), g.Sign() * g.LogU(1e-6, 1e15));
    const double r = g.LogU(1e-6, 1e15);
    const Disk d{c, r};
    const double th = g.U(0, 2 * M_PI);
    Point p = c + r * (1 + g.Sign() * g.LogU(1e-17, 1e-3)) * Point(std::cos(th), std::sin(th));
    if (i % 4 == 0) {  // an exact boundary point: (3, 4, 5) scaled by a power of two
      const int e = std::max(std::ilogb(r) - 3, std::ilogb(c.cwiseAbs().maxCoeff()) - 45);
      const double u = std::ldexp(1.0, e);
      const Point cq(u * std::round(c.x() / u), u * std::round(c.y() / u));  // a multiple of u
      const Disk on{cq, 5 * u};
      for (const Point& q : {Point(cq + Point(3 * u, 4 * u)), Point(cq + Point(-4 * u, 3 * u)),
                             Point(cq + Point(std::nextafter(3 * u, kInf), 4 * u))}) {
        ++n;
        const bool ref = RefPointInDisk(q, on);
        const Rat dx = Q(q.x()) - Q(cq.x()), dy = Q(q.y()) - Q(cq.y());
        boundary += dx * dx + dy * dy == Q(on.radius) * Q(on.radius);
        wrong += PointInDisk(q, on) != ref;
      }
    }
    ++n;
    wrong += PointInDisk(p, d) != RefPointInDisk(p, d);
    // a second disk near tangency with d, far larger or far smaller
    const double r2 = r * g.LogU(1e-6, 1e6);
    const double gap = g.Sign() * g.LogU(1e-17, 1e-2) * std::min(r, r2);
    const Point c2 = c + (r + r2 + gap) * Point(std::cos(th), std::sin(th));
    const Disk d2{c2, r2};
    if (!std::isfinite(c2.x()) || !std::isfinite(c2.y())) continue;
    n += 4;
    wrong += DisksIntersect(d, d2) != RefDisksIntersect(d, d2);
    wrong += DisksOverlap(d, d2) != RefDisksOverlap(d, d2);
    // inner tangency for containment: centre at distance r - r3 (+ gap)
    const double r3 = r * g.U(0.01, 0.99);
    const Disk d3{c + (r - r3 + gap) * Point(std::cos(th), std::sin(th)), r3};
    wrong += DiskInDisk(d3, d) != RefDiskInDisk(d3, d);
    // the segment between the centres is covered iff the closed disks meet
    const std::vector<Disk> two{d, d2};
    wrong += SegmentInUnion(c, c2, two) != RefDisksIntersect(d, d2);
  }
  std::cout << "[exact-scale] disk predicates: " << n << " checks (" << boundary
            << " exact boundary points), wrong " << wrong << "\n";
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(boundary, 900);
}

// A full circle lies in one disk iff that disk contains its disk.
TEST(ExactScaleTest, FullArcInDiskMatchesExactReference) {
  Rng g(12005);
  long n = 0, wrong = 0;
  for (int i = 0; i < 1000; ++i) {
    const Point c(g.Sign() * g.LogU(1e-6, 1e15), g.Sign() * g.LogU(1e-6, 1e15));
    const double r = g.LogU(1e-6, 1e15);
    const double R = r * g.U(0.01, 0.99);
    const double th = g.U(0, 2 * M_PI);
    const double gap = g.Sign() * g.LogU(1e-17, 1e-2) * R;
    Arc arc;
    arc.center = c + (r - R + gap) * Point(std::cos(th), std::sin(th));
    arc.radius = R;
    arc.full = true;
    const std::vector<Disk> one{{c, r}};
    ++n;
    wrong += ArcInUnion(arc, one) != RefDiskInDisk({arc.center, R}, {c, r});
  }
  std::cout << "[exact-scale] full arcs: " << n << " checks, wrong " << wrong << "\n";
  EXPECT_EQ(wrong, 0);
}

// BoxInUnion and BoxOutsideAllDisks: "inside" and "outside" are proofs.
// One disk: the box is inside iff its four corners are (convexity), so the
// verdict must match the reference exactly; an "outside" witness must lie in
// the box and outside every disk. Two disks: an "inside" claim is checked on
// a grid of exact points of the box.
TEST(ExactScaleTest, BoxPredicatesAreSoundAtExtremeScales) {
  Rng g(12006);
  long n = 0, wrong = 0, inside = 0, outside = 0, unknown = 0;
  auto corners_in = [](const Box& b, const Disk& d) {
    for (double x : {b.xmin, b.xmax})
      for (double y : {b.ymin, b.ymax})
        if (!RefPointInDisk({x, y}, d)) return false;
    return true;
  };
  auto in_any = [](const Point& p, const std::vector<Disk>& ds) {
    for (const Disk& d : ds)
      if (RefPointInDisk(p, d)) return true;
    return false;
  };
  auto in_box = [](const Point& p, const Box& b) {
    return b.xmin <= p.x() && p.x() <= b.xmax && b.ymin <= p.y() && p.y() <= b.ymax;
  };
  for (int i = 0; i < 1500; ++i) {
    const Point c(g.Sign() * g.LogU(1e-6, 1e15), g.Sign() * g.LogU(1e-6, 1e15));
    const double r = g.LogU(1e-6, 1e15);
    const double th = g.U(0, 2 * M_PI);
    // a box whose corner sits near the rim, of a size far smaller than the disk
    const double side = r * g.LogU(1e-12, 0.5);
    const Point q = c + r * (1 + g.Sign() * g.LogU(1e-17, 1e-6)) * Point(std::cos(th), std::sin(th));
    const double sx = std::cos(th) > 0 ? -1 : 1, sy = std::sin(th) > 0 ? -1 : 1;
    const Point q2 = q + side * Point(sx, sy);
    const Box box{std::min(q.x(), q2.x()), std::min(q.y(), q2.y()), std::max(q.x(), q2.x()),
                  std::max(q.y(), q2.y())};
    std::vector<Disk> ds{{c, r}};
    if (i % 2 == 1) {  // a second, smaller disk over the corner near the rim
      ds.push_back({q, side * g.U(0.1, 3.0)});
    }
    const BoxVerdict v = BoxInUnion(box, ds, 8);
    ++n;
    if (v.status == BoxStatus::kInside) {
      ++inside;
      if (ds.size() == 1) {
        wrong += !corners_in(box, ds[0]);
      } else {
        for (int a = 0; a <= 8; ++a)
          for (int b = 0; b <= 8; ++b) {
            const Point p(box.xmin + (box.xmax - box.xmin) * a / 8, box.ymin + (box.ymax - box.ymin) * b / 8);
            if (in_box(p, box)) wrong += !in_any(p, ds);
          }
      }
    } else if (v.status == BoxStatus::kOutside) {
      ++outside;
      wrong += !v.witness || !in_box(*v.witness, box) || in_any(*v.witness, ds);
      if (ds.size() == 1) wrong += corners_in(box, ds[0]);
    } else {
      ++unknown;
      if (ds.size() == 1) ++wrong;  // one disk is always decided
    }
    // BoxOutsideAllDisks against the nearest box point, exactly
    ++n;
    bool ref_out = true;
    for (const Disk& d : ds) {
      const Point near(std::clamp(d.center.x(), box.xmin, box.xmax),
                       std::clamp(d.center.y(), box.ymin, box.ymax));
      ref_out = ref_out && !RefPointInDisk(near, d);
    }
    wrong += BoxOutsideAllDisks(box, ds) != ref_out;
  }
  std::cout << "[exact-scale] boxes: " << n << " checks (" << inside << " inside, " << outside
            << " outside, " << unknown << " unknown), wrong " << wrong << "\n";
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(inside, 100);
  EXPECT_GT(outside, 100);
}

// Non-finite inputs prove nothing.
TEST(ExactScaleTest, DiskPredicatesRejectNonFiniteInputs) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Disk d{{0, 0}, 1};
  EXPECT_FALSE(PointInDisk({nan, 0}, d));
  EXPECT_FALSE(PointInDisk({0, 0}, {{0, 0}, kInf}));
  EXPECT_FALSE(DisksIntersect(d, {{kInf, 0}, 1}));
  EXPECT_FALSE(DisksOverlap(d, {{0, nan}, 1}));
  EXPECT_FALSE(DiskInDisk(d, {{0, 0}, kInf}));
  const std::vector<Disk> one{d};
  EXPECT_FALSE(SegmentInUnion({0, 0}, {nan, 0}, one));
  EXPECT_FALSE(BoxOutsideAllDisks({nan, nan, nan, nan}, one));
  EXPECT_EQ(BoxInUnion({-kInf, 0, 0, 0}, one).status, BoxStatus::kUnknown);
  Arc zero;
  zero.radius = 0.5;
  zero.from = Point::Zero();
  EXPECT_FALSE(ArcInUnion(zero, one));
  // A box at 1e308: the split point stays in the box, so a witness is in it.
  const std::vector<Disk> far{{{1.7e308, 1.7e308}, 1e307}};
  const Box huge{1.6e308, 1.6e308, 1.79e308, 1.79e308};
  const BoxVerdict v = BoxInUnion(huge, far, 4);
  ASSERT_EQ(v.status, BoxStatus::kOutside);
  EXPECT_TRUE(huge.xmin <= v.witness->x() && v.witness->x() <= huge.xmax);
  EXPECT_TRUE(huge.ymin <= v.witness->y() && v.witness->y() <= huge.ymax);
}

}  // namespace
