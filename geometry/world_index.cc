// World construction and the fast floating-point queries: a uniform grid over
// the bounds holding obstacle edges and circles, walked cell by cell along a
// ray (Amanatides-Woo), so a ray tests only what lies near it.

#include <algorithm>
#include <cmath>
#include <limits>

#include "geometry/grid.h"
#include "geometry/world.h"
#include "geometry/world_index.h"

namespace mdle::geometry {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double Cross(const Point& a, const Point& b) { return a.x() * b.y() - a.y() * b.x(); }

// Ray o + t d (|d| = 1) against segment [a, b]: smallest t >= 0 or +inf.
double RaySegment(const Point& o, const Point& d, const Point& a, const Point& b) {
  const Point e = b - a;
  const double denom = Cross(d, e);
  if (denom == 0.0) return kInf;
  const Point f = a - o;
  const double t = Cross(f, e) / denom;
  const double s = Cross(f, d) / denom;
  if (t < 0.0 || s < 0.0 || s > 1.0) return kInf;
  return t;
}

// Ray against a closed disk: 0 if o is inside, else the entry t or +inf.
double RayCircle(const Point& o, const Point& d, const Point& c, double r) {
  const Point f = o - c;
  const double cc = f.squaredNorm() - r * r;
  if (cc <= 0.0) return 0.0;
  const double b = f.dot(d);
  if (b > 0.0) return kInf;
  const double disc = b * b - cc;
  if (disc < 0.0) return kInf;
  return -b - std::sqrt(disc);
}

bool PolygonContainsApprox(const std::vector<Point>& poly, const Point& p) {
  bool inside = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Point& a = poly[i];
    const Point& b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

double SegmentDistance(const Point& p, const Point& a, const Point& b) {
  const Point e = b - a;
  const double ee = e.squaredNorm();
  const double t = ee > 0 ? std::clamp((p - a).dot(e) / ee, 0.0, 1.0) : 0.0;
  return (p - (a + t * e)).norm();
}

double BoxDistance(const Box& b, const Point& p) {
  const double dx = std::max({b.xmin - p.x(), 0.0, p.x() - b.xmax});
  const double dy = std::max({b.ymin - p.y(), 0.0, p.y() - b.ymax});
  return std::hypot(dx, dy);
}

// Segment [a, b] may meet the box (conservative: bbox overlap and the box's
// corners not all strictly on one side of the line).
bool SegmentMayMeetBox(const Point& a, const Point& b, const Box& box) {
  const Point e = b - a;
  int pos = 0, neg = 0;
  for (const Point& c : {Point(box.xmin, box.ymin), Point(box.xmax, box.ymin),
                         Point(box.xmin, box.ymax), Point(box.xmax, box.ymax)}) {
    const double s = Cross(e, c - a);
    pos += s > 0;
    neg += s < 0;
  }
  return !(pos == 4 || neg == 4);
}

double WallDistance(const Box& b, const Point& o, const Point& d) {
  double t = kInf;
  if (d.x() > 0) t = std::min(t, (b.xmax - o.x()) / d.x());
  if (d.x() < 0) t = std::min(t, (b.xmin - o.x()) / d.x());
  if (d.y() > 0) t = std::min(t, (b.ymax - o.y()) / d.y());
  if (d.y() < 0) t = std::min(t, (b.ymin - o.y()) / d.y());
  return std::max(t, 0.0);
}

bool StrictlyInside(const Box& b, const Point& p) {
  return b.xmin < p.x() && p.x() < b.xmax && b.ymin < p.y() && p.y() < b.ymax;
}

}  // namespace

Box Obstacle::BoundingBox() const {
  if (kind == Kind::kCircle)
    return {circle.center.x() - circle.radius, circle.center.y() - circle.radius,
            circle.center.x() + circle.radius, circle.center.y() + circle.radius};
  Box b{kInf, kInf, -kInf, -kInf};
  for (const Point& p : polygon) {
    b.xmin = std::min(b.xmin, p.x());
    b.ymin = std::min(b.ymin, p.y());
    b.xmax = std::max(b.xmax, p.x());
    b.ymax = std::max(b.ymax, p.y());
  }
  return b;
}

Obstacle Obstacle::MakePolygon(std::vector<Point> vertices) {
  Obstacle o;
  o.kind = Kind::kPolygon;
  o.polygon = std::move(vertices);
  return o;
}

Obstacle Obstacle::MakeCircle(const Point& center, double radius) {
  Obstacle o;
  o.kind = Kind::kCircle;
  o.circle = {center, radius};
  return o;
}

WorldIndex::WorldIndex(const Box& bounds, std::vector<Obstacle> obstacles_in)
    : bounds_(bounds), obstacles_(std::move(obstacles_in)) {
  const std::vector<Obstacle>& obstacles = obstacles_;
  for (size_t i = 0; i < obstacles.size(); ++i) {
    const Obstacle& o = obstacles[i];
    boxes_.push_back(o.BoundingBox());
    if (o.kind == Obstacle::Kind::kCircle) {
      items_.push_back({static_cast<int>(i), true, o.circle.center, o.circle.center,
                        o.circle.radius});
    } else {
      for (size_t k = 0; k < o.polygon.size(); ++k)
        items_.push_back({static_cast<int>(i), false, o.polygon[k],
                          o.polygon[(k + 1) % o.polygon.size()], 0.0});
    }
  }
  const double w = bounds.width(), h = bounds.height();
  const double target = std::max<double>(16.0, 2.0 * static_cast<double>(items_.size()));
  cell_ = std::sqrt(w * h / target);
  // Clamp before the int cast: bounds of a very long, thin world (1e190 by 8)
  // ask for more cells than an int holds.
  auto count = [](double cells) { return !(cells > 1) ? 1 : cells >= 1024 ? 1024 : static_cast<int>(cells); };
  nx_ = count(std::ceil(w / cell_));
  ny_ = count(std::ceil(h / cell_));
  cell_ = std::max(w / nx_, h / ny_);
  std::vector<std::vector<int>> cells(static_cast<size_t>(nx_) * ny_);
  std::vector<std::vector<int>> polys(cells.size());
  const double pad = 1e-9 * cell_;
  for (size_t it = 0; it < items_.size(); ++it) {
    const Item& item = items_[it];
    const Box b = item.circle ? boxes_[item.obstacle]
                              : Box{std::min(item.a.x(), item.b.x()), std::min(item.a.y(), item.b.y()),
                                    std::max(item.a.x(), item.b.x()), std::max(item.a.y(), item.b.y())};
    const int i0 = CellX(b.xmin - pad), i1 = CellX(b.xmax + pad);
    const int j0 = CellY(b.ymin - pad), j1 = CellY(b.ymax + pad);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const Box cb{bounds_.xmin + i * cell_ - pad, bounds_.ymin + j * cell_ - pad,
                     bounds_.xmin + (i + 1) * cell_ + pad, bounds_.ymin + (j + 1) * cell_ + pad};
        if (item.circle || SegmentMayMeetBox(item.a, item.b, cb))
          cells[static_cast<size_t>(j) * nx_ + i].push_back(static_cast<int>(it));
      }
  }
  for (size_t i = 0; i < obstacles.size(); ++i) {
    if (obstacles[i].kind != Obstacle::Kind::kPolygon) continue;
    const Box& b = boxes_[i];
    for (int y = CellY(b.ymin - pad); y <= CellY(b.ymax + pad); ++y)
      for (int x = CellX(b.xmin - pad); x <= CellX(b.xmax + pad); ++x)
        polys[static_cast<size_t>(y) * nx_ + x].push_back(static_cast<int>(i));
  }
  auto flatten = [](const std::vector<std::vector<int>>& lists, std::vector<int>& start,
                    std::vector<int>& flat) {
    start.assign(lists.size() + 1, 0);
    for (size_t c = 0; c < lists.size(); ++c) {
      start[c + 1] = start[c] + static_cast<int>(lists[c].size());
      flat.insert(flat.end(), lists[c].begin(), lists[c].end());
    }
  };
  flatten(cells, cell_start_, cell_items_);
  flatten(polys, poly_start_, cell_polys_);
}

int WorldIndex::CellX(double x) const {
  return internal::ClampedCell((x - bounds_.xmin) / cell_, nx_);
}
int WorldIndex::CellY(double y) const {
  return internal::ClampedCell((y - bounds_.ymin) / cell_, ny_);
}

double WorldIndex::ItemHit(const Item& item, const Point& o, const Point& d) const {
  return item.circle ? RayCircle(o, d, item.a, item.r) : RaySegment(o, d, item.a, item.b);
}

bool WorldIndex::InsideObstacle(const Point& p, int* which) const {
  const int c = CellY(p.y()) * nx_ + CellX(p.x());
  for (int k = poly_start_[c]; k < poly_start_[c + 1]; ++k) {
    const int i = cell_polys_[k];
    const Box& b = boxes_[i];
    if (p.x() < b.xmin || p.x() > b.xmax || p.y() < b.ymin || p.y() > b.ymax) continue;
    if (PolygonContainsApprox(obstacles_[i].polygon, p)) {
      if (which) *which = i;
      return true;
    }
  }
  for (int k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
    const Item& it = items_[cell_items_[k]];
    if (it.circle && (p - it.a).squaredNorm() <= it.r * it.r) {
      if (which) *which = it.obstacle;
      return true;
    }
  }
  return false;
}

RayHit WorldIndex::Cast(const Point& o, const Point& dir, double max_range) const {
  RayHit out;
  const Point d = dir.normalized();
  if (!StrictlyInside(bounds_, o)) return {0.0, true, -1, o};
  int inside = -1;
  if (InsideObstacle(o, &inside)) return {0.0, true, inside, o};
  const double wall = WallDistance(bounds_, o, d);
  const double limit = std::min(wall, max_range);
  double best = kInf;
  int best_obstacle = -1;
  int ix = CellX(o.x()), iy = CellY(o.y());
  const int sx = d.x() > 0 ? 1 : (d.x() < 0 ? -1 : 0);
  const int sy = d.y() > 0 ? 1 : (d.y() < 0 ? -1 : 0);
  const double dtx = sx != 0 ? cell_ / std::abs(d.x()) : kInf;
  const double dty = sy != 0 ? cell_ / std::abs(d.y()) : kInf;
  double tx = sx > 0 ? (bounds_.xmin + (ix + 1) * cell_ - o.x()) / d.x()
              : sx < 0 ? (bounds_.xmin + ix * cell_ - o.x()) / d.x() : kInf;
  double ty = sy > 0 ? (bounds_.ymin + (iy + 1) * cell_ - o.y()) / d.y()
              : sy < 0 ? (bounds_.ymin + iy * cell_ - o.y()) / d.y() : kInf;
  for (;;) {
    const int c = iy * nx_ + ix;
    for (int k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
      const Item& it = items_[cell_items_[k]];
      const double t = ItemHit(it, o, d);
      if (t < best) {
        best = t;
        best_obstacle = it.obstacle;
      }
    }
    const double exit = std::min(tx, ty);
    if (best <= exit || exit > limit) break;
    if (tx < ty) {
      ix += sx;
      tx += dtx;
    } else {
      iy += sy;
      ty += dty;
    }
    if (ix < 0 || ix >= nx_ || iy < 0 || iy >= ny_) break;
  }
  if (best <= limit) {
    out = {best, true, best_obstacle, o + best * d};
  } else if (wall <= max_range) {
    out = {wall, true, -1, o + wall * d};
  } else {
    out = {max_range, false, -1, o + max_range * d};
  }
  return out;
}

RayHit WorldIndex::CastBruteForce(const Point& o, const Point& dir, double max_range) const {
  const Point d = dir.normalized();
  if (!StrictlyInside(bounds_, o)) return {0.0, true, -1, o};
  const auto& obs = obstacles_;
  double best = kInf;
  int which = -1;
  for (size_t i = 0; i < obs.size(); ++i) {
    const Obstacle& ob = obs[i];
    double t = kInf;
    if (ob.kind == Obstacle::Kind::kCircle) {
      t = RayCircle(o, d, ob.circle.center, ob.circle.radius);
    } else if (PolygonContainsApprox(ob.polygon, o)) {
      t = 0.0;
    } else {
      for (size_t k = 0; k < ob.polygon.size(); ++k)
        t = std::min(t, RaySegment(o, d, ob.polygon[k], ob.polygon[(k + 1) % ob.polygon.size()]));
    }
    if (t < best) {
      best = t;
      which = static_cast<int>(i);
    }
  }
  const double wall = WallDistance(bounds_, o, d);
  if (best <= std::min(wall, max_range)) return {best, true, which, o + best * d};
  if (wall <= max_range) return {wall, true, -1, o + wall * d};
  return {max_range, false, -1, o + max_range * d};
}

double WorldIndex::Clearance(const Point& p) const {
  if (!StrictlyInside(bounds_, p)) return 0.0;
  if (InsideObstacle(p, nullptr)) return 0.0;
  double best = std::min({p.x() - bounds_.xmin, bounds_.xmax - p.x(), p.y() - bounds_.ymin,
                          bounds_.ymax - p.y()});
  const auto& obs = obstacles_;
  for (size_t i = 0; i < obs.size(); ++i) {
    if (BoxDistance(boxes_[i], p) >= best) continue;
    const Obstacle& ob = obs[i];
    if (ob.kind == Obstacle::Kind::kCircle) {
      best = std::min(best, std::max(0.0, (p - ob.circle.center).norm() - ob.circle.radius));
    } else {
      for (size_t k = 0; k < ob.polygon.size(); ++k)
        best = std::min(best,
                        SegmentDistance(p, ob.polygon[k], ob.polygon[(k + 1) % ob.polygon.size()]));
    }
  }
  return best;
}

World::World() : World(Box{0, 0, 1, 1}, {}) {}

World::World(const Box& bounds, std::vector<Obstacle> obstacles, const SourceLocation& where) {
  ValidateWorld(bounds, obstacles, where);
  index_ = std::make_shared<const WorldIndex>(bounds, std::move(obstacles));
}

const Box& World::bounds() const { return index_->bounds(); }
const std::vector<Obstacle>& World::obstacles() const { return index_->obstacles(); }

double Clearance(const World& w, const Point& p) { return w.index().Clearance(p); }

RayHit RayCast(const World& w, const Point& origin, const Point& direction, double max_range) {
  return w.index().Cast(origin, direction, max_range);
}

RayHit RayCastBruteForce(const World& w, const Point& origin, const Point& direction,
                         double max_range) {
  return w.index().CastBruteForce(origin, direction, max_range);
}

}  // namespace mdle::geometry
