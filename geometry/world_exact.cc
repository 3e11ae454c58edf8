// Exact queries against a World: CGAL's filtered predicates (Epick) for
// orientation and segment intersection; squared distances over an interval
// filter (CGAL::Interval_nt, every operand an interval, so the error bound
// covers the obstacle's coordinates as well as the point's and the radius)
// with a Gmpq fallback. Doubles are taken as exact rationals throughout.

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cmath>
#include <limits>
#include <vector>

#include "geometry/kernel.h"
#include "geometry/world.h"

namespace mdle::geometry {
namespace {

using kernel::EPoint;
using kernel::ESegment;
using kernel::I;
using kernel::Q;
using kernel::ToE;

// Squared distance from p to the segment [a, b], exactly.
Q SquaredDistance(const Point& p, const Point& a, const Point& b) {
  const Q ax(a.x()), ay(a.y()), ex = Q(b.x()) - ax, ey = Q(b.y()) - ay;
  const Q wx = Q(p.x()) - ax, wy = Q(p.y()) - ay;
  const Q t = wx * ex + wy * ey;
  const Q ww = wx * wx + wy * wy;
  if (t <= 0) return ww;
  const Q ee = ex * ex + ey * ey;
  if (t >= ee) {
    const Q ux = Q(p.x()) - Q(b.x()), uy = Q(p.y()) - Q(b.y());
    return ux * ux + uy * uy;
  }
  return ww - t * t / ee;
}

double DoubleSegmentDistance(const Point& p, const Point& a, const Point& b) {
  const Point e = b - a;
  const double ee = e.squaredNorm();
  const double t = ee > 0 ? std::clamp((p - a).dot(e) / ee, 0.0, 1.0) : 0.0;
  return (p - (a + t * e)).norm();
}

bool OnSegment(const EPoint& p, const EPoint& a, const EPoint& b) {
  return CGAL::orientation(a, b, p) == CGAL::COLLINEAR &&
         std::min(a.x(), b.x()) <= p.x() && p.x() <= std::max(a.x(), b.x()) &&
         std::min(a.y(), b.y()) <= p.y() && p.y() <= std::max(a.y(), b.y());
}

// Closed polygon contains p: on an edge, or odd crossing number (exact).
bool PolygonContains(const std::vector<Point>& poly, const Point& pt) {
  const EPoint p = ToE(pt);
  bool inside = false;
  const size_t n = poly.size();
  for (size_t i = 0; i < n; ++i) {
    const EPoint a = ToE(poly[i]), b = ToE(poly[(i + 1) % n]);
    if (OnSegment(p, a, b)) return true;
    if (a.y() <= p.y() && p.y() < b.y()) {
      if (CGAL::orientation(a, b, p) == CGAL::LEFT_TURN) inside = !inside;
    } else if (b.y() <= p.y() && p.y() < a.y()) {
      if (CGAL::orientation(a, b, p) == CGAL::RIGHT_TURN) inside = !inside;
    }
  }
  return inside;
}

bool CircleContains(const Disk& d, const Point& p) {
  const Q dx = Q(p.x()) - Q(d.center.x()), dy = Q(p.y()) - Q(d.center.y());
  return dx * dx + dy * dy <= Q(d.radius) * Q(d.radius);
}

bool BoxContains(const Box& b, const Point& p) {
  return b.xmin <= p.x() && p.x() <= b.xmax && b.ymin <= p.y() && p.y() <= b.ymax;
}

// Largest double r >= 0 with ok(r), starting from the estimate r0; ok is
// monotone (true up to a threshold). Returns 0 if ok(0) fails.
template <class Ok>
double LargestDouble(double r0, Ok ok) {
  // Bracket [lo, hi] with ok(lo), !ok(hi) by doubling steps from r0, then
  // bisect over the ordered bit patterns of non-negative doubles.
  double lo = std::max(0.0, r0), hi;
  if (!ok(0.0)) return 0.0;
  if (ok(lo)) {
    double step = std::max(lo * 1e-15, 1e-300);
    hi = lo + step;
    while (ok(hi)) {
      lo = hi;
      step *= 2;
      hi = lo + step;
      if (!std::isfinite(hi)) return lo;
    }
  } else {
    hi = lo;
    double step = std::max(lo * 1e-15, 1e-300);
    lo = std::max(0.0, hi - step);
    while (!ok(lo)) {
      hi = lo;
      step *= 2;
      lo = std::max(0.0, hi - step);
    }
  }
  auto bits = [](double x) { return std::bit_cast<std::uint64_t>(x); };
  std::uint64_t l = bits(lo), h = bits(hi);
  while (h - l > 1) {
    const std::uint64_t m = l + (h - l) / 2;
    if (ok(std::bit_cast<double>(m))) l = m; else h = m;
  }
  return std::bit_cast<double>(l);
}

// One clearance constraint: distance from the point to an obstacle edge, a
// circle obstacle or a wall.
struct Constraint {
  enum Kind { kWall, kEdge, kCircle } kind;
  double approx;  // floating-point distance: an ordering hint and a search start, never a proof
  Point a = Point::Zero(), b = Point::Zero();  // kEdge: segment; kWall: gap = a.y() - a.x() exactly
  Disk circle;    // kCircle
};

// Sign of a number; over intervals, throws CGAL::Uncertain_conversion_exception
// when the interval contains 0 and is not [0, 0].
template <class NT>
int Sg(const NT& x) {
  if (x < NT(0)) return -1;
  if (x > NT(0)) return 1;
  return 0;
}

// sign(d - r) for one constraint, d its distance from p, r >= 0 finite.
// Over Q it is exact; over I (needs CGAL::Protect_FPU_rounding<true>) every
// operand -- the point, the radius and the obstacle's own coordinates -- is
// an interval, so the result is proven whatever the magnitudes, or the call
// throws. Squared distances only: no square root, no division.
template <class NT>
int SignT(const Constraint& c, const Point& p, double r) {
  switch (c.kind) {
    case Constraint::kWall:
      return Sg(NT(c.a.y()) - NT(c.a.x()) - NT(r));
    case Constraint::kEdge: {
      const NT ax(c.a.x()), ay(c.a.y());
      const NT ex = NT(c.b.x()) - ax, ey = NT(c.b.y()) - ay;
      const NT wx = NT(p.x()) - ax, wy = NT(p.y()) - ay;
      const NT rr = NT(r) * NT(r);
      const NT t = wx * ex + wy * ey;
      if (Sg(t) <= 0) return Sg(wx * wx + wy * wy - rr);  // nearest point: a
      const NT ee = ex * ex + ey * ey;
      if (Sg(t - ee) >= 0) {  // nearest point: b
        const NT ux = NT(p.x()) - NT(c.b.x()), uy = NT(p.y()) - NT(c.b.y());
        return Sg(ux * ux + uy * uy - rr);
      }
      // 0 < t < ee: d^2 = cross(w, e)^2 / ee, ee > 0
      const NT cr = wx * ey - wy * ex;
      return Sg(cr * cr - rr * ee);
    }
    case Constraint::kCircle: {
      // p is outside the closed disk: d = |p - c| - R, so sign(|p - c|^2 - (R + r)^2)
      const NT dx = NT(p.x()) - NT(c.circle.center.x()), dy = NT(p.y()) - NT(c.circle.center.y());
      const NT s = NT(r) + NT(c.circle.radius);
      return Sg(dx * dx + dy * dy - s * s);
    }
  }
  return 0;
}

// SignT over intervals, then, only if undecided, exactly.
int FilteredSign(const Constraint& c, const Point& p, double r) {
  {
    CGAL::Protect_FPU_rounding<true> guard;
    try {
      return SignT<I>(c, p, r);
    } catch (const CGAL::Uncertain_conversion_exception&) {
    }
  }
  return SignT<Q>(c, p, r);
}

// The four walls of p (p strictly inside the bounds); kWall stores (lo, hi)
// so that the gap is hi - lo exactly.
void WallConstraints(const World& w, const Point& p, std::vector<Constraint>& out) {
  const Box& b = w.bounds();
  out.push_back({Constraint::kWall, p.x() - b.xmin, Point(b.xmin, p.x()), Point::Zero(), {}});
  out.push_back({Constraint::kWall, b.xmax - p.x(), Point(p.x(), b.xmax), Point::Zero(), {}});
  out.push_back({Constraint::kWall, p.y() - b.ymin, Point(b.ymin, p.y()), Point::Zero(), {}});
  out.push_back({Constraint::kWall, b.ymax - p.y(), Point(p.y(), b.ymax), Point::Zero(), {}});
}

Constraint CircleConstraint(const Point& p, const Disk& d) {
  return {Constraint::kCircle, (p - d.center).norm() - d.radius, Point::Zero(), Point::Zero(), d};
}

Constraint EdgeConstraint(const Point& p, const Point& a, const Point& b) {
  return {Constraint::kEdge, DoubleSegmentDistance(p, a, b), a, b, {}};
}

// Every constraint of a point strictly inside the bounds and in no obstacle.
std::vector<Constraint> Constraints(const World& w, const Point& p) {
  std::vector<Constraint> out;
  WallConstraints(w, p, out);
  for (const Obstacle& o : w.obstacles()) {
    if (o.kind == Obstacle::Kind::kCircle) {
      out.push_back(CircleConstraint(p, o.circle));
    } else {
      const size_t n = o.polygon.size();
      for (size_t i = 0; i < n; ++i) out.push_back(EdgeConstraint(p, o.polygon[i], o.polygon[(i + 1) % n]));
    }
  }
  // The hint may be NaN or negative after overflow or rounding; it orders only.
  for (Constraint& c : out)
    if (!(c.approx >= 0)) c.approx = 0.0;
  return out;
}

// The polygon's box (exact: min and max of its vertices) lies farther than r
// from p along some axis, so every edge is farther than r. Needs
// CGAL::Protect_FPU_rounding<true>; false when unsure.
bool BoxCertainlyFarther(const Box& b, const Point& p, double r) {
  const I px(p.x()), py(p.y()), ri(r);
  return CGAL::certainly(px + ri < I(b.xmin)) || CGAL::certainly(px - ri > I(b.xmax)) ||
         CGAL::certainly(py + ri < I(b.ymin)) || CGAL::certainly(py - ri > I(b.ymax));
}

}  // namespace

std::optional<std::string> PolygonDefect(const std::vector<Point>& v) {
  const size_t n = v.size();
  if (n < 3) return "needs at least 3 vertices, has " + std::to_string(n);
  for (size_t j = 1; j < n; ++j)
    for (size_t i = 0; i < j; ++i)
      if (v[i] == v[j]) return "repeated vertex " + std::to_string(j);
  bool collinear = true;
  for (size_t i = 2; i < n && collinear; ++i)
    collinear = CGAL::orientation(ToE(v[0]), ToE(v[1]), ToE(v[i])) == CGAL::COLLINEAR;
  if (collinear) return std::string("zero area");
  for (size_t j = 1; j < n; ++j) {
    const ESegment ej(ToE(v[j]), ToE(v[(j + 1) % n]));
    for (size_t i = 0; i < j; ++i) {
      const ESegment ei(ToE(v[i]), ToE(v[(i + 1) % n]));
      const bool adjacent = j == i + 1 || (i == 0 && j == n - 1);
      bool bad;
      if (adjacent) {
        // Adjacent edges share one vertex; they must not fold back over each other.
        const EPoint shared = j == i + 1 ? ej.source() : ei.source();
        const EPoint p = j == i + 1 ? ei.source() : ei.target();
        const EPoint q = j == i + 1 ? ej.target() : ej.source();
        bad = CGAL::orientation(p, shared, q) == CGAL::COLLINEAR &&
              CGAL::angle(p, shared, q) == CGAL::ACUTE;
      } else {
        bad = CGAL::do_intersect(ei, ej);
      }
      if (bad) return "self-intersecting at vertex " + std::to_string(j);
    }
  }
  Q area2 = 0;
  for (size_t i = 0; i < n; ++i) {
    const Point& a = v[i];
    const Point& b = v[(i + 1) % n];
    area2 += Q(a.x()) * Q(b.y()) - Q(b.x()) * Q(a.y());
  }
  if (area2 == 0) return std::string("zero area");
  return std::nullopt;
}

std::optional<int> ExactObstacleAt(const World& w, const Point& p) {
  // Obstacles are finite: a non-finite point is in none (and is outside the walls).
  if (!std::isfinite(p.x()) || !std::isfinite(p.y())) return std::nullopt;
  const auto& obs = w.obstacles();
  for (size_t i = 0; i < obs.size(); ++i) {
    const Obstacle& o = obs[i];
    if (!BoxContains(o.BoundingBox(), p)) continue;
    const bool in = o.kind == Obstacle::Kind::kCircle ? CircleContains(o.circle, p)
                                                       : PolygonContains(o.polygon, p);
    if (in) return static_cast<int>(i);
  }
  return std::nullopt;
}

bool ExactInsideBounds(const World& w, const Point& p) {
  const Box& b = w.bounds();
  return b.xmin < p.x() && p.x() < b.xmax && b.ymin < p.y() && p.y() < b.ymax;
}

bool ExactSegmentHitsObstacle(const World& w, const Point& a, const Point& b) {
  if (!ExactInsideBounds(w, a) || !ExactInsideBounds(w, b)) return true;
  const ESegment s(ToE(a), ToE(b));
  const Box sb{std::min(a.x(), b.x()), std::min(a.y(), b.y()), std::max(a.x(), b.x()),
               std::max(a.y(), b.y())};
  for (const Obstacle& o : w.obstacles()) {
    const Box ob = o.BoundingBox();
    if (ob.xmax < sb.xmin || sb.xmax < ob.xmin || ob.ymax < sb.ymin || sb.ymax < ob.ymin) continue;
    if (o.kind == Obstacle::Kind::kCircle) {
      const Q r(o.circle.radius);
      if (SquaredDistance(o.circle.center, a, b) <= r * r) return true;
    } else {
      if (PolygonContains(o.polygon, a)) return true;
      const size_t n = o.polygon.size();
      for (size_t i = 0; i < n; ++i)
        if (CGAL::do_intersect(s, ESegment(ToE(o.polygon[i]), ToE(o.polygon[(i + 1) % n]))))
          return true;
    }
  }
  return false;
}

int ExactCompareClearance(const World& w, const Point& p, double r) {
  const bool blocked = !ExactInsideBounds(w, p) || ExactObstacleAt(w, p).has_value();
  if (std::isnan(r)) return -1;  // no claim about clearance >= NaN: never "free"
  if (blocked || r <= 0) {
    // clearance is 0 when blocked, positive otherwise
    if (!blocked) return 1;
    return r > 0 ? -1 : (r == 0 ? 0 : 1);
  }
  if (std::isinf(r)) return -1;  // the walls are finite
  // Interval filter over every operand; what it cannot decide is redone
  // exactly (Gmpq) after the rounding mode is restored.
  std::vector<Constraint> undecided;
  int result = 1;
  {
    CGAL::Protect_FPU_rounding<true> guard;
    auto consider = [&](const Constraint& c) {
      try {
        result = std::min(result, SignT<I>(c, p, r));
      } catch (const CGAL::Uncertain_conversion_exception&) {
        undecided.push_back(c);
      }
      return result < 0;
    };
    std::vector<Constraint> walls;
    WallConstraints(w, p, walls);
    for (const Constraint& c : walls)
      if (consider(c)) return -1;
    for (const Obstacle& o : w.obstacles()) {
      if (o.kind == Obstacle::Kind::kCircle) {
        if (consider({Constraint::kCircle, 0.0, Point::Zero(), Point::Zero(), o.circle})) return -1;
        continue;
      }
      if (BoxCertainlyFarther(o.BoundingBox(), p, r)) continue;
      const size_t n = o.polygon.size();
      for (size_t i = 0; i < n; ++i)
        if (consider({Constraint::kEdge, 0.0, o.polygon[i], o.polygon[(i + 1) % n], {}})) return -1;
    }
  }
  for (const Constraint& c : undecided) {
    result = std::min(result, SignT<Q>(c, p, r));
    if (result < 0) return result;
  }
  return result;
}

bool ExactDiskIsFree(const World& w, const Point& center, double radius) {
  return ExactCompareClearance(w, center, radius) >= 0;
}

double ExactFreeRadius(const World& w, const Point& center, double hint) {
  if (!(hint > 0)) return 0.0;
  if (!ExactInsideBounds(w, center) || ExactObstacleAt(w, center).has_value()) return 0.0;
  std::vector<Constraint> cs = Constraints(w, center);
  // Nearest first (by the float hint), so r drops early and the proven check
  // below dismisses the rest. A constraint is skipped only when it is proven
  // (filtered exact sign) to allow the current r, which only shrinks: the
  // result is min(hint, the largest allowed double of every constraint).
  std::stable_sort(cs.begin(), cs.end(),
                   [](const Constraint& x, const Constraint& y) { return x.approx < y.approx; });
  double r = std::min(hint, std::numeric_limits<double>::max());
  for (const Constraint& c : cs) {
    if (FilteredSign(c, center, r) >= 0) continue;  // proven: d >= r
    r = std::min(r, LargestDouble(std::min(c.approx, r), [&](double x) {
                   return x == 0 || FilteredSign(c, center, x) >= 0;
                 }));
  }
  return r;
}

}  // namespace mdle::geometry
