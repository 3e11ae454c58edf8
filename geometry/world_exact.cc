// Exact queries against a World: CGAL's filtered predicates (Epick) for
// orientation and segment intersection, Gmpq for squared distances. Doubles
// are taken as exact rationals throughout.

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cmath>
#include <limits>

#include "geometry/kernel.h"
#include "geometry/world.h"

namespace mdle::geometry {
namespace {

using kernel::EPoint;
using kernel::ESegment;
using kernel::Q;
using kernel::ToE;

int Sign(const Q& q) { return q < 0 ? -1 : (q > 0 ? 1 : 0); }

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

// One clearance constraint: distance from the point to an obstacle or a wall.
struct Constraint {
  enum Kind { kWall, kEdge, kCircle } kind;
  double approx;  // floating-point distance
  Point a = Point::Zero(), b = Point::Zero();  // kEdge: segment; kWall: a.x() = signed exact gap as (hi - lo) of a.x(), a.y()
  Disk circle;    // kCircle
};

// sign(d - r) for one constraint, exactly; r > 0.
int ExactSign(const Constraint& c, const Point& p, double r) {
  switch (c.kind) {
    case Constraint::kWall:
      return Sign(Q(c.a.y()) - Q(c.a.x()) - Q(r));
    case Constraint::kEdge:
      return Sign(SquaredDistance(p, c.a, c.b) - Q(r) * Q(r));
    case Constraint::kCircle: {
      const Q dx = Q(p.x()) - Q(c.circle.center.x()), dy = Q(p.y()) - Q(c.circle.center.y());
      const Q s = Q(r) + Q(c.circle.radius);
      return Sign(dx * dx + dy * dy - s * s);
    }
  }
  return 0;
}

// Every constraint of a point strictly inside the bounds and in no obstacle.
std::vector<Constraint> Constraints(const World& w, const Point& p) {
  std::vector<Constraint> out;
  const Box& b = w.bounds();
  // kWall stores (lo, hi) so that the gap is hi - lo exactly.
  out.push_back({Constraint::kWall, p.x() - b.xmin, Point(b.xmin, p.x()), Point::Zero(), {}});
  out.push_back({Constraint::kWall, b.xmax - p.x(), Point(p.x(), b.xmax), Point::Zero(), {}});
  out.push_back({Constraint::kWall, p.y() - b.ymin, Point(b.ymin, p.y()), Point::Zero(), {}});
  out.push_back({Constraint::kWall, b.ymax - p.y(), Point(p.y(), b.ymax), Point::Zero(), {}});
  for (const Obstacle& o : w.obstacles()) {
    if (o.kind == Obstacle::Kind::kCircle) {
      out.push_back({Constraint::kCircle, (p - o.circle.center).norm() - o.circle.radius, Point::Zero(),
                     Point::Zero(), o.circle});
    } else {
      const size_t n = o.polygon.size();
      for (size_t i = 0; i < n; ++i) {
        const Point& a = o.polygon[i];
        const Point& c = o.polygon[(i + 1) % n];
        out.push_back({Constraint::kEdge, DoubleSegmentDistance(p, a, c), a, c, {}});
      }
    }
  }
  return out;
}

// Absolute error allowance for the floating-point distances of a world.
double Margin(const World& w, const Point& p, double r) {
  const Box& b = w.bounds();
  const double m = std::max({std::abs(b.xmin), std::abs(b.xmax), std::abs(b.ymin),
                             std::abs(b.ymax), std::abs(p.x()), std::abs(p.y()), std::abs(r), 1.0});
  return 1e-9 * m;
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
  if (blocked || r <= 0) {
    // clearance is 0 when blocked, positive otherwise
    if (!blocked) return 1;
    return r > 0 ? -1 : (r == 0 ? 0 : 1);
  }
  const double margin = Margin(w, p, r);
  int result = 1;
  for (const Constraint& c : Constraints(w, p)) {
    if (c.approx - r > margin) continue;  // the filter decides: d > r
    result = std::min(result, ExactSign(c, p, r));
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
  const std::vector<Constraint> cs = Constraints(w, center);
  double m = hint;
  for (const Constraint& c : cs) m = std::min(m, c.approx);
  const double margin = Margin(w, center, m);
  double r = hint;
  for (const Constraint& c : cs) {
    if (c.approx > m + margin) continue;  // cannot be the binding constraint
    r = std::min(r, LargestDouble(std::min(c.approx, r),
                                  [&](double x) { return x == 0 || ExactSign(c, center, x) >= 0; }));
  }
  return r;
}

}  // namespace mdle::geometry
