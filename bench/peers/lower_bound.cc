#include "bench/peers/lower_bound.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <queue>

#ifndef MDLE_PEERS_NO_OMPL
#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>
#else
#include <stdexcept>
#endif

namespace mdle::peers {
namespace {

using geometry::Box;
using geometry::Point;

constexpr double kInf = std::numeric_limits<double>::infinity();
// Pieces shrink by this much before they block: F' only grows, so the bound holds.
constexpr double kEps = 1e-9;

double Cross(const Point& a, const Point& b) { return a.x() * b.y() - a.y() * b.x(); }

double SignedArea(const std::vector<Point>& p) {
  double a = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) a += Cross(p[i], p[(i + 1) % p.size()]);
  return 0.5 * a;
}

ConvexPiece MakePiece(std::vector<Point> v) {
  if (SignedArea(v) < 0) std::reverse(v.begin(), v.end());
  ConvexPiece piece;
  piece.box = {kInf, kInf, -kInf, -kInf};
  for (const Point& p : v) {
    piece.box.xmin = std::min(piece.box.xmin, p.x());
    piece.box.ymin = std::min(piece.box.ymin, p.y());
    piece.box.xmax = std::max(piece.box.xmax, p.x());
    piece.box.ymax = std::max(piece.box.ymax, p.y());
  }
  piece.vertices = std::move(v);
  return piece;
}

// A regular polygon inscribed in the circle (c, radius): inside the disk.
std::vector<Point> Inscribed(const Point& c, double radius, int sides, double phase) {
  std::vector<Point> v;
  v.reserve(sides);
  for (int i = 0; i < sides; ++i) {
    const double a = phase + 2.0 * std::numbers::pi * i / sides;
    v.emplace_back(c.x() + radius * std::cos(a), c.y() + radius * std::sin(a));
  }
  return v;
}

bool PointInTriangle(const Point& p, const Point& a, const Point& b, const Point& c) {
  return Cross(b - a, p - a) >= 0 && Cross(c - b, p - b) >= 0 && Cross(a - c, p - c) >= 0;
}

// Ear clipping of a simple counter-clockwise polygon.
std::vector<std::vector<Point>> Triangulate(std::vector<Point> v) {
  std::vector<std::vector<Point>> triangles;
  if (SignedArea(v) < 0) std::reverse(v.begin(), v.end());
  std::vector<int> idx(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) idx[i] = static_cast<int>(i);
  int guard = 0;
  while (idx.size() > 3 && guard < 100000) {
    ++guard;
    bool clipped = false;
    const std::size_t n = idx.size();
    for (std::size_t i = 0; i < n; ++i) {
      const Point& a = v[idx[(i + n - 1) % n]];
      const Point& b = v[idx[i]];
      const Point& c = v[idx[(i + 1) % n]];
      if (Cross(b - a, c - b) <= 0) continue;  // reflex or flat
      bool ear = true;
      for (std::size_t j = 0; j < n && ear; ++j) {
        const int k = idx[j];
        if (k == idx[(i + n - 1) % n] || k == idx[i] || k == idx[(i + 1) % n]) continue;
        if (PointInTriangle(v[k], a, b, c)) ear = false;
      }
      if (!ear) continue;
      triangles.push_back({a, b, c});
      idx.erase(idx.begin() + static_cast<long>(i));
      clipped = true;
      break;
    }
    if (!clipped) break;  // degenerate input: keep what we have (F' only grows)
  }
  if (idx.size() == 3) triangles.push_back({v[idx[0]], v[idx[1]], v[idx[2]]});
  return triangles;
}

// Interior of the piece, shrunk by kEps, meets the open segment (a, b).
bool SegmentBlocked(const ConvexPiece& piece, const Point& a, const Point& b) {
  double t0 = 0.0, t1 = 1.0;
  const auto& v = piece.vertices;
  const Point d = b - a;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Point e = v[(i + 1) % v.size()] - v[i];
    const double len = e.norm();
    if (len == 0) continue;
    const Point n(e.y() / len, -e.x() / len);  // outward for counter-clockwise
    const double num = -kEps - n.dot(a - v[i]);
    const double den = n.dot(d);
    if (den == 0) {
      if (num <= 0) return false;
    } else if (den > 0) {
      t1 = std::min(t1, num / den);
    } else {
      t0 = std::max(t0, num / den);
    }
    if (t0 >= t1) return false;
  }
  return t1 - t0 > 1e-12;
}

bool StrictlyInside(const ConvexPiece& piece, const Point& p) {
  const auto& v = piece.vertices;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Point e = v[(i + 1) % v.size()] - v[i];
    const double len = e.norm();
    if (len == 0) continue;
    const Point n(e.y() / len, -e.x() / len);
    if (n.dot(p - v[i]) >= -kEps) return false;
  }
  return true;
}

/// Uniform grid of pieces for segment queries.
class PieceGrid {
 public:
  PieceGrid(const std::vector<ConvexPiece>& pieces, const Box& box) : pieces_(pieces) {
    box_ = box;
    for (const auto& p : pieces) {
      box_.xmin = std::min(box_.xmin, p.box.xmin);
      box_.ymin = std::min(box_.ymin, p.box.ymin);
      box_.xmax = std::max(box_.xmax, p.box.xmax);
      box_.ymax = std::max(box_.ymax, p.box.ymax);
    }
    const double area = std::max(box_.width() * box_.height(), 1e-12);
    const double cells = std::clamp(static_cast<double>(pieces.size()) * 2.0, 16.0, 65536.0);
    cell_ = std::sqrt(area / cells);
    nx_ = std::max(1, static_cast<int>(std::ceil(box_.width() / cell_)));
    ny_ = std::max(1, static_cast<int>(std::ceil(box_.height() / cell_)));
    cells_.resize(static_cast<std::size_t>(nx_) * ny_);
    for (std::size_t i = 0; i < pieces.size(); ++i) {
      const auto& b = pieces[i].box;
      for (int x = CellX(b.xmin); x <= CellX(b.xmax); ++x)
        for (int y = CellY(b.ymin); y <= CellY(b.ymax); ++y)
          cells_[static_cast<std::size_t>(y) * nx_ + x].push_back(static_cast<int>(i));
    }
    stamp_.assign(pieces.size(), 0);
  }

  bool Blocked(const Point& a, const Point& b) {
    ++tick_;
    // Walk the cells the segment's (slightly widened) bounding box covers row by row.
    const Point d = b - a;
    const int y0 = CellY(std::min(a.y(), b.y())), y1 = CellY(std::max(a.y(), b.y()));
    for (int y = y0; y <= y1; ++y) {
      // x-range of the segment within this row
      double lo = box_.ymin + y * cell_, hi = lo + cell_;
      double xa, xb;
      if (std::abs(d.y()) < 1e-15) {
        xa = std::min(a.x(), b.x());
        xb = std::max(a.x(), b.x());
      } else {
        double ta = (lo - a.y()) / d.y(), tb = (hi - a.y()) / d.y();
        if (ta > tb) std::swap(ta, tb);
        ta = std::clamp(ta, 0.0, 1.0);
        tb = std::clamp(tb, 0.0, 1.0);
        xa = std::min(a.x() + ta * d.x(), a.x() + tb * d.x());
        xb = std::max(a.x() + ta * d.x(), a.x() + tb * d.x());
      }
      for (int x = CellX(xa - 1e-9); x <= CellX(xb + 1e-9); ++x) {
        for (int i : cells_[static_cast<std::size_t>(y) * nx_ + x]) {
          if (stamp_[i] == tick_) continue;
          stamp_[i] = tick_;
          const auto& pb = pieces_[i].box;
          if (std::max(a.x(), b.x()) < pb.xmin || std::min(a.x(), b.x()) > pb.xmax ||
              std::max(a.y(), b.y()) < pb.ymin || std::min(a.y(), b.y()) > pb.ymax)
            continue;
          if (SegmentBlocked(pieces_[i], a, b)) return true;
        }
      }
    }
    return false;
  }

  bool Inside(const Point& p) {
    const int x = CellX(p.x()), y = CellY(p.y());
    for (int i : cells_[static_cast<std::size_t>(y) * nx_ + x])
      if (StrictlyInside(pieces_[i], p)) return true;
    return false;
  }

 private:
  int CellX(double x) const {
    return std::clamp(static_cast<int>(std::floor((x - box_.xmin) / cell_)), 0, nx_ - 1);
  }
  int CellY(double y) const {
    return std::clamp(static_cast<int>(std::floor((y - box_.ymin) / cell_)), 0, ny_ - 1);
  }

  const std::vector<ConvexPiece>& pieces_;
  Box box_;
  double cell_ = 1.0;
  int nx_ = 1, ny_ = 1;
  std::vector<std::vector<int>> cells_;
  std::vector<unsigned> stamp_;
  unsigned tick_ = 0;
};

bool InBox(const Box& b, const Point& p) {
  return p.x() >= b.xmin - kEps && p.x() <= b.xmax + kEps && p.y() >= b.ymin - kEps &&
         p.y() <= b.ymax + kEps;
}

}  // namespace

std::vector<ConvexPiece> InflatedPieces(const geometry::World& world, double r, int vertex_sides,
                                        int circle_sides) {
  std::vector<ConvexPiece> pieces;
  for (const auto& ob : world.obstacles()) {
    if (ob.kind == geometry::Obstacle::Kind::kCircle) {
      // Inscribed in the grown circle (c, R + r): inside the C-obstacle.
      pieces.push_back(MakePiece(Inscribed(ob.circle.center, ob.circle.radius + r, circle_sides, 0.0)));
      continue;
    }
    const auto& v = ob.polygon;
    for (auto& tri : Triangulate(v)) pieces.push_back(MakePiece(std::move(tri)));
    if (r <= 0) continue;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const Point a = v[i], b = v[(i + 1) % v.size()];
      const Point e = b - a;
      const double len = e.norm();
      if (len == 0) continue;
      const Point n(-e.y() / len, e.x() / len);
      pieces.push_back(MakePiece({a - r * n, b - r * n, b + r * n, a + r * n}));
      // At a, a polygon inscribed in B(a, r) with a vertex on each adjacent edge normal.
      pieces.push_back(MakePiece(Inscribed(a, r, vertex_sides, std::atan2(n.y(), n.x()))));
    }
  }
  return pieces;
}

double DistanceToPiece(const ConvexPiece& piece, const Point& p) {
  if (StrictlyInside(piece, p)) return 0.0;
  double best = kInf;
  const auto& v = piece.vertices;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Point a = v[i], b = v[(i + 1) % v.size()];
    const Point e = b - a;
    const double t = std::clamp(e.squaredNorm() > 0 ? (p - a).dot(e) / e.squaredNorm() : 0.0, 0.0, 1.0);
    best = std::min(best, (a + t * e - p).norm());
  }
  return best;
}

namespace {

// Dijkstra/A* over the lazily built visibility graph. With `exact_goal`, the
// search targets node `goal` with the straight-line heuristic; otherwise it
// settles every reachable node (heuristic 0).
struct SearchResult {
  std::vector<double> dist;
  std::vector<int> parent;
};

SearchResult Search(const std::vector<Point>& nodes, PieceGrid& grid, int start, int goal) {
  const int n = static_cast<int>(nodes.size());
  SearchResult r;
  r.dist.assign(n, kInf);
  r.parent.assign(n, -1);
  std::vector<char> closed(n, 0);
  auto h = [&](int i) { return goal >= 0 ? (nodes[i] - nodes[goal]).norm() : 0.0; };
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  r.dist[start] = 0;
  open.push({h(start), start});
  while (!open.empty()) {
    const auto [f, u] = open.top();
    open.pop();
    if (closed[u]) continue;
    closed[u] = 1;
    if (u == goal) break;
    for (int w = 0; w < n; ++w) {
      if (closed[w]) continue;
      const double g = r.dist[u] + (nodes[u] - nodes[w]).norm();
      if (g >= r.dist[w]) continue;
      if (grid.Blocked(nodes[u], nodes[w])) continue;
      r.dist[w] = g;
      r.parent[w] = u;
      open.push({g + h(w), w});
    }
  }
  return r;
}

}  // namespace

double ShortestPathAmongPieces(const std::vector<ConvexPiece>& pieces, const Box& free_box,
                               const Point& start, const Point& goal, std::vector<Point>* path,
                               int* node_count) {
  PieceGrid grid(pieces, free_box);
  std::vector<Point> nodes{start, goal};
  for (const auto& piece : pieces)
    for (const Point& p : piece.vertices)
      if (InBox(free_box, p) && !grid.Inside(p)) nodes.push_back(p);
  if (node_count) *node_count = static_cast<int>(nodes.size());
  if (!InBox(free_box, start) || !InBox(free_box, goal) || grid.Inside(start) || grid.Inside(goal))
    return kInf;
  const SearchResult r = Search(nodes, grid, 0, 1);
  if (path && r.dist[1] < kInf) {
    path->clear();
    for (int i = 1; i >= 0; i = r.parent[i]) path->push_back(nodes[i]);
    std::reverse(path->begin(), path->end());
  }
  return r.dist[1];
}

double ReedsSheppFreeBound(const geometry::Pose& start, const geometry::Goal& goal, double rho) {
  const double sx = start.x - goal.x, sy = start.y - goal.y;
  if (std::hypot(sx, sy) <= goal.tolerance) return 0.0;
#ifdef MDLE_PEERS_NO_OMPL
  // Built without OMPL (mdle_hard's worlds are unicycle only): no car bound.
  (void)rho;
  throw std::logic_error("ReedsSheppFreeBound: built without OMPL (MDLE_PEERS_NO_OMPL)");
#else
  auto space = std::make_shared<ompl::base::ReedsSheppStateSpace>(rho);
  ompl::base::ScopedState<ompl::base::SE2StateSpace> s(space), q(space), o(space);
  s->setXY(start.x, start.y);
  s->setYaw(start.theta);
  o->setXY(0, 0);
  o->setYaw(0);
  // Branch and bound over cells (arc of the goal circle x heading interval):
  // the shortest path first enters the goal disk on its boundary circle. The
  // Reeds-Shepp length is a metric invariant under rigid motions, so over a
  // cell it is at least its value at the cell's centre pose less
  // delta(level) = the largest length from a pose to any pose within the
  // cell's half sizes (position offset <= half arc, heading <= half width),
  // found by probing the extreme offsets.
  const double circumference = 2 * std::numbers::pi * goal.tolerance;
  constexpr int kPos0 = 64, kYaw0 = 64, kMaxLevel = 24;
  std::vector<double> delta(kMaxLevel + 1, -1.0);
  auto delta_at = [&](int level) {
    if (delta[level] >= 0) return delta[level];
    const double hp = circumference / kPos0 / 2 / std::ldexp(1.0, level);
    const double ht = std::numbers::pi / kYaw0 / std::ldexp(1.0, level);
    double d = 0;
    for (int k = 0; k < 72; ++k) {
      const double phi = 2 * std::numbers::pi * k / 72;
      for (double dyaw : {-ht, -ht / 2, 0.0, ht / 2, ht}) {
        q->setXY(hp * std::cos(phi), hp * std::sin(phi));
        q->setYaw(dyaw);
        d = std::max(d, space->distance(o.get(), q.get()));
      }
    }
    return delta[level] = d;
  };
  struct Cell {
    double lb, arc, yaw;  // centre: arc position (0..1 of the circle), heading
    int level;
    bool operator>(const Cell& other) const { return lb > other.lb; }
  };
  double best = kInf;
  auto value = [&](double arc, double yaw) {
    const double a = 2 * std::numbers::pi * arc;
    q->setXY(goal.x + goal.tolerance * std::cos(a), goal.y + goal.tolerance * std::sin(a));
    q->setYaw(yaw);
    const double v = space->distance(s.get(), q.get());
    best = std::min(best, v);
    return v;
  };
  std::priority_queue<Cell, std::vector<Cell>, std::greater<>> open;
  for (int i = 0; i < kPos0; ++i)
    for (int j = 0; j < kYaw0; ++j) {
      const double arc = (i + 0.5) / kPos0, yaw = -std::numbers::pi + 2 * std::numbers::pi * (j + 0.5) / kYaw0;
      open.push({value(arc, yaw) - delta_at(0), arc, yaw, 0});
    }
  int evaluations = 0;
  while (!open.empty()) {
    const Cell c = open.top();
    if (c.lb >= best - 1e-3 || c.level == kMaxLevel || evaluations > 400000) break;
    open.pop();
    const int level = c.level + 1;
    const double da = 0.25 / kPos0 / std::ldexp(1.0, c.level);
    const double dy = 0.5 * std::numbers::pi / kYaw0 / std::ldexp(1.0, c.level);
    for (double sa : {-da, da})
      for (double sy2 : {-dy, dy}) {
        const double arc = c.arc + sa, yaw = c.yaw + sy2;
        open.push({value(arc, yaw) - delta_at(level), arc, yaw, level});
        ++evaluations;
      }
  }
  const double lower = open.empty() ? best : std::min(best, open.top().lb);
  return std::max(0.0, lower);
#endif
}

LowerBound ComputeLowerBound(const geometry::Case& c) {
  LowerBound lb;
  const double r = c.robot.radius;
  const auto& b = c.world.bounds();
  const Box free_box{b.xmin + r, b.ymin + r, b.xmax - r, b.ymax - r};
  const auto pieces = InflatedPieces(c.world, r);
  const Point s(c.start.x, c.start.y), g(c.goal.x, c.goal.y);
  const double tol = c.goal.tolerance;
  bool goal_disk_clear = InBox(free_box, g);
  for (const auto& p : pieces)
    if (DistanceToPiece(p, g) < tol) goal_disk_clear = false;
  if ((s - g).norm() <= tol) {
    lb.euclidean = 0;
  } else if (goal_disk_clear) {
    // Any path to q in the goal disk extends by the segment q-g (in F'),
    // so d(s, g) <= d(s, q) + tol.
    const double d = ShortestPathAmongPieces(pieces, free_box, s, g, &lb.path, &lb.graph_nodes);
    lb.goal_reachable = d < kInf;
    lb.euclidean = std::max(0.0, d - tol);
  } else {
    // Always valid: a path ends with a segment from its last bend w, of
    // length >= |w g| - tol.
    PieceGrid grid(pieces, free_box);
    std::vector<Point> nodes{s};
    for (const auto& piece : pieces)
      for (const Point& p : piece.vertices)
        if (InBox(free_box, p) && !grid.Inside(p)) nodes.push_back(p);
    lb.graph_nodes = static_cast<int>(nodes.size());
    const SearchResult sr = Search(nodes, grid, 0, -1);
    double best = kInf;
    for (std::size_t i = 0; i < nodes.size(); ++i)
      if (sr.dist[i] < kInf) best = std::min(best, sr.dist[i] + std::max(0.0, (nodes[i] - g).norm() - tol));
    lb.euclidean = best;
    lb.goal_reachable = best < kInf;
  }
  if (c.robot.model == "car") {
    const double rho = c.robot.wheelbase / std::tan(c.robot.steer_max);
    lb.reeds_shepp = ReedsSheppFreeBound(c.start, c.goal, rho);
  }
  lb.value = std::max(lb.euclidean, lb.reeds_shepp);
  return lb;
}

}  // namespace mdle::peers
