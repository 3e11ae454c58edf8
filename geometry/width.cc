// world.min_obstacle_width: does an obstacle honour a declared width w?
//
// An obstacle O honours w when every point p of O lies on a segment [q, p]
// inside O with |p - q| <= w, where the closed disk B(q, w/2) lies inside O.
//
// Circles: iff radius >= w/2 (exact comparison).
//
// Polygons: for a polygon P let K be the intersection of its edges'
// half-planes, each moved inward by w/2 (clipped in floating point,
// Sutherland-Hodgman). Any q in K lies in the kernel of P at distance >= w/2
// from every edge line, so B(q, w/2) lies inside P and so does [q, p] for
// every p in P; the farthest point of P from the convex K is a vertex. So P
// honours w when K is non-empty and every vertex lies within w of K. For a
// convex P this is also necessary. A polygon that fails the test and has a
// reflex vertex is cut there (the extension of an edge at the reflex vertex,
// up to the boundary: a Steiner cut, so an L of arm width w splits into two
// rectangles of width w) and each piece must honour w on its own. This is
// sufficient, not necessary: a non-convex polygon whose every piece is too
// thin on its own but which honours w through overlapping disks is
// rejected. Distances carry a margin of 1e-9 relative to the obstacle's size,
// against the obstacle.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "geometry/world.h"

namespace mdle::geometry {
namespace {

using Poly = std::vector<Point>;

double Cross(const Point& a, const Point& b) { return a.x() * b.y() - a.y() * b.x(); }

double SignedArea2(const Poly& p) {
  double s = 0;
  for (size_t i = 0; i < p.size(); ++i) s += Cross(p[i], p[(i + 1) % p.size()]);
  return s;
}

std::string Num(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

std::string Dist(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

double SegmentDistance(const Point& p, const Point& a, const Point& b) {
  const Point d = b - a;
  const double l2 = d.squaredNorm();
  double t = l2 > 0 ? (p - a).dot(d) / l2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return (p - (a + t * d)).norm();
}

// The centres q of disks B(q, r) inside the half-planes of the CCW polygon
// p's edges (its kernel moved inward by r); empty when there are none.
Poly Centres(const Poly& p, double r, double scale) {
  double x0 = p[0].x(), x1 = x0, y0 = p[0].y(), y1 = y0;
  for (const Point& v : p) {
    x0 = std::min(x0, v.x()), x1 = std::max(x1, v.x());
    y0 = std::min(y0, v.y()), y1 = std::max(y1, v.y());
  }
  Poly k = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  for (size_t i = 0; i < p.size() && !k.empty(); ++i) {
    const Point a = p[i], d = p[(i + 1) % p.size()] - a;
    const double len = d.norm();
    if (!(len > 1e-15 * scale)) continue;  // a Steiner point on a vertex
    const Point n(-d.y() / len, d.x() / len);  // inward for CCW
    auto s = [&](const Point& q) { return n.dot(q - a) - r; };
    Poly out;
    for (size_t j = 0; j < k.size(); ++j) {
      const Point& u = k[j];
      const Point& v = k[(j + 1) % k.size()];
      const double su = s(u), sv = s(v);
      if (su >= 0) out.push_back(u);
      if ((su >= 0) != (sv >= 0)) out.push_back(u + (su / (su - sv)) * (v - u));
    }
    k = std::move(out);
  }
  return k;
}

double DistanceToSet(const Point& v, const Poly& k) {
  double d = INFINITY;
  for (size_t j = 0; j < k.size(); ++j) d = std::min(d, SegmentDistance(v, k[j], k[(j + 1) % k.size()]));
  return d;
}

struct Context {
  const Poly* original;  // CCW
  bool reversed;         // the original was clockwise: indices count backwards
  double w, tol, scale;
  int budget = 0;  // pieces left to try; rejects when spent
};

std::string VertexName(const Point& v, const Context& c) {
  const Poly& o = *c.original;
  for (size_t i = 0; i < o.size(); ++i)
    if (o[i] == v) {
      const size_t k = c.reversed ? o.size() - 1 - i : i;
      return "vertex " + std::to_string(k) + " (" + Num(v.x()) + ", " + Num(v.y()) + ")";
    }
  return "point (" + Num(v.x()) + ", " + Num(v.y()) + ")";
}

// Why the polygon piece (CCW, inside the original) fails the direct test,
// or nullopt when it passes.
std::optional<std::string> DirectDefect(const Poly& p, const Context& c, bool whole) {
  const Poly k = Centres(p, c.w / 2, c.scale);
  if (k.empty())
  {
    if (whole) return "no disk of diameter " + Num(c.w) + " fits inside it";
    std::string list;
    for (const Point& v : p) {
      std::string name = VertexName(v, c);
      if (name.rfind("vertex ", 0) == 0) name = name.substr(7);
      list += (list.empty() ? "" : ", ") + name;
    }
    return "no disk of diameter " + Num(c.w) + " fits inside its convex piece with vertices " + list;
  }
  // The farthest failing vertex, an original one when there is one.
  double worst = -1;
  size_t at = 0;
  bool at_original = false;
  for (size_t i = 0; i < p.size(); ++i) {
    const double d = DistanceToSet(p[i], k);
    if (!(d <= c.w - c.tol)) {
      const bool original = VertexName(p[i], c).rfind("vertex", 0) == 0;
      if (worst < 0 || (original && !at_original) || (original == at_original && d > worst))
        worst = d, at = i, at_original = original;
    }
  }
  if (worst < 0) return std::nullopt;
  return VertexName(p[at], c) + " lies " + Dist(worst) + " m from the centre of every disk of diameter " +
         Num(c.w) + " inside it" + (whole ? "" : " (in its convex piece)") + ", more than " + Num(c.w);
}

// The first reflex vertex of the CCW polygon, or -1.
int Reflex(const Poly& p, double scale) {
  const size_t n = p.size();
  for (size_t i = 0; i < n; ++i) {
    const Point& a = p[(i + n - 1) % n];
    const Point& b = p[i];
    const Point& d = p[(i + 1) % n];
    if (Cross(b - a, d - b) < -1e-12 * scale * scale) return static_cast<int>(i);
  }
  return -1;
}

// Cuts p at reflex vertex i along the ray from p[i] in direction dir, up to
// the first boundary point; false when no cut is found.
bool Cut(const Poly& p, int i, const Point& dir, Poly* left, Poly* right, double scale) {
  const int n = static_cast<int>(p.size());
  double best = INFINITY;
  int edge = -1;
  double best_s = 0;
  for (int j = 0; j < n; ++j) {
    if (j == i || (j + 1) % n == i) continue;
    const Point a = p[j], e = p[(j + 1) % n] - a;
    const double den = Cross(dir, e);
    if (den == 0) continue;
    const Point ap = a - p[i];
    const double t = Cross(ap, e) / den;
    const double s = Cross(ap, dir) / den;
    if (t > 1e-12 && s >= 0 && s <= 1 && t < best) best = t, edge = j, best_s = s;
  }
  if (edge < 0) return false;
  const int j1 = (edge + 1) % n;
  const Point x = p[i] + best * dir;
  const double tiny = 1e-12 * scale;
  // Piece A: p[i], ..., p[edge], x; piece B: x, p[edge+1], ..., p[i].
  left->clear();
  right->clear();
  for (int k = i;; k = (k + 1) % n) {
    left->push_back(p[k]);
    if (k == edge) break;
  }
  const bool at_start = (x - p[edge]).norm() <= tiny || best_s == 0;
  const bool at_end = (x - p[j1]).norm() <= tiny || best_s == 1;
  if (!at_start && !at_end) left->push_back(x);
  if (at_end) left->push_back(p[j1]);
  if (!at_start && !at_end) right->push_back(x);
  if (at_start) right->push_back(p[edge]);
  for (int k = j1;; k = (k + 1) % n) {
    right->push_back(p[k]);
    if (k == i) break;
  }
  return left->size() >= 3 && right->size() >= 3 && SignedArea2(*left) > 0 && SignedArea2(*right) > 0;
}

std::optional<std::string> PieceDefect(const Poly& p, Context& c, bool whole) {
  if (--c.budget < 0) return "too complex to decide (give it as convex pieces)";
  const std::optional<std::string> direct = DirectDefect(p, c, whole);
  if (!direct) return std::nullopt;
  const int i = Reflex(p, c.scale);
  if (i < 0) return direct;
  const int n = static_cast<int>(p.size());
  std::optional<std::string> first;
  // Extend the incoming edge, else the outgoing one, beyond the reflex vertex.
  for (const Point& dir : {Point(p[i] - p[(i + n - 1) % n]), Point(p[i] - p[(i + 1) % n])}) {
    Poly a, b;
    if (!Cut(p, i, dir, &a, &b, c.scale)) continue;
    std::optional<std::string> d = PieceDefect(a, c, false);
    if (!d) d = PieceDefect(b, c, false);
    if (!d) return std::nullopt;
    if (!first) first = d;
  }
  return first.value_or(*direct);
}

}  // namespace

std::optional<std::string> WidthDefect(const Obstacle& o, double w) {
  if (!(w > 0) || !std::isfinite(w)) return "the width " + Num(w) + " is not positive and finite";
  if (o.kind == Obstacle::Kind::kCircle) {
    if (o.circle.radius >= w / 2) return std::nullopt;
    return "radius " + Num(o.circle.radius) + " is less than half of " + Num(w);
  }
  Context c;
  Poly p = o.polygon;
  c.reversed = SignedArea2(p) < 0;
  if (c.reversed) std::reverse(p.begin(), p.end());
  c.original = &p;
  const Box b = o.BoundingBox();
  c.scale = std::max({w, b.width(), b.height(), std::abs(b.xmin), std::abs(b.xmax), std::abs(b.ymin),
                      std::abs(b.ymax)});
  c.w = w;
  c.budget = 4 * static_cast<int>(p.size()) + 64;
  c.tol = 1e-9 * std::max({w, b.width(), b.height()});
  return PieceDefect(p, c, true);
}

void ValidateMinObstacleWidth(const World& w, double min_obstacle_width, const SourceLocation& where) {
  const std::vector<Obstacle>& obstacles = w.obstacles();
  for (size_t i = 0; i < obstacles.size(); ++i) {
    const std::optional<std::string> defect = WidthDefect(obstacles[i], min_obstacle_width);
    MDLE_THROW_UNLESS(!defect, where.Field("obstacles").Field("[" + std::to_string(i) + "]"),
                      "narrower than world.min_obstacle_width " + Num(min_obstacle_width) + ": " +
                          defect.value_or(""));
  }
}

}  // namespace mdle::geometry
