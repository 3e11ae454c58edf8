#include "planner/hit_map.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <queue>
#include <utility>

namespace mdle::planner {

namespace {

// A grid of more cells than this gets coarser cells (the proof holds for any
// cell size; the way only gets rougher).
constexpr double kMaxCells = 4.0e6;
// Room kept around everything covered, beyond the stamping band (m).
constexpr double kSlack = 3.0;
// The cost factor of a cell with less room than asked for.
constexpr double kTight = 3.0;

}  // namespace

HitMap::HitMap(double robot_radius, double clearance, double cell)
    : r_(robot_radius), clearance_(clearance), h_(cell), band_(robot_radius + clearance + cell) {}

int HitMap::CellOf(const Point& p) const {
  const int i = std::clamp(static_cast<int>(std::floor((p.x() - g_.x0) / h_)), 0, g_.nx - 1);
  const int j = std::clamp(static_cast<int>(std::floor((p.y() - g_.y0) / h_)), 0, g_.ny - 1);
  return Index(i, j);
}

Point HitMap::Centre(int i, int j) const {
  return Point(g_.x0 + (i + 0.5) * h_, g_.y0 + (j + 0.5) * h_);
}

void HitMap::Cover(const Point& p) {
  if (!have_box_) {
    bx0_ = bx1_ = p.x();
    by0_ = by1_ = p.y();
    have_box_ = true;
  } else {
    bx0_ = std::min(bx0_, p.x());
    bx1_ = std::max(bx1_, p.x());
    by0_ = std::min(by0_, p.y());
    by1_ = std::max(by1_, p.y());
  }
  // Every covered point keeps band_ + two cells from the grid's border, so
  // the border's cells are open to every search.
  const double need = band_ + 2 * h_;
  if (g_.nx > 0 && p.x() - need >= g_.x0 && p.x() + need <= g_.x0 + g_.nx * h_ &&
      p.y() - need >= g_.y0 && p.y() + need <= g_.y0 + g_.ny * h_)
    return;
  Regrow(p);
}

void HitMap::Regrow(const Point&) {
  // Room to grow into: at least kSlack, and a quarter of the extent, so a
  // map that keeps growing is rebuilt a logarithmic number of times.
  const double pad = band_ + 2 * h_ + std::max(kSlack, 0.25 * std::max(bx1_ - bx0_, by1_ - by0_));
  const double x0 = bx0_ - pad, x1 = bx1_ + pad, y0 = by0_ - pad, y1 = by1_ + pad;
  const double area = (x1 - x0) * (y1 - y0);
  if (area / (h_ * h_) > kMaxCells) {
    h_ = std::sqrt(area / kMaxCells);
    band_ = r_ + clearance_ + h_;
  }
  g_.x0 = x0;
  g_.y0 = y0;
  g_.nx = static_cast<int>(std::ceil((x1 - x0) / h_)) + 1;
  g_.ny = static_cast<int>(std::ceil((y1 - y0) / h_)) + 1;
  const std::size_t n = static_cast<std::size_t>(g_.nx) * static_cast<std::size_t>(g_.ny);
  dist_.assign(n, band_);
  cost_.assign(n, 0.0f);
  parent_.assign(n, -1);
  stamp_.assign(n, 0);
  blocked_.assign(n, 0);
  epoch_ = 0;
  for (const auto& [p, radius] : blocks_) StampBlock(p, radius);
  for (const Point& q : hits_) Stamp(q);
  for (int k = 0; k < static_cast<int>(hits_.size()); ++k) StampLinks(k);
}

namespace {

std::uint64_t Key(std::int64_t i, std::int64_t j) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(i)) << 32) | static_cast<std::uint32_t>(j);
}

}  // namespace

std::uint64_t HitMap::Bucket(const Point& p) const {
  const double side = 2 * r_;
  return Key(static_cast<std::int64_t>(std::floor(p.x() / side)),
             static_cast<std::int64_t>(std::floor(p.y() / side)));
}

template <class F>
bool HitMap::ForNear(const Point& p, F&& f) const {
  const double side = 2 * r_;
  const auto bi = static_cast<std::int64_t>(std::floor(p.x() / side));
  const auto bj = static_cast<std::int64_t>(std::floor(p.y() / side));
  for (std::int64_t dj = -1; dj <= 1; ++dj)
    for (std::int64_t di = -1; di <= 1; ++di) {
      const auto it = buckets_.find(Key(bi + di, bj + dj));
      if (it == buckets_.end()) continue;
      for (int k : it->second)
        if (f(k)) return true;
    }
  return false;
}

void HitMap::StampLinks(int k) {
  const Point p = hits_[k];
  const double side = 2 * r_;
  ForNear(p, [&](int m) {
    if (m >= k) return false;  // each link once, from its later end
    const Point q = hits_[m];
    const double len = (q - p).norm();
    if (len >= side || len <= h_) return false;  // short links: the ends' stamps cover them
    const int n = static_cast<int>(std::ceil(len / h_));
    for (int s = 1; s < n; ++s) {
      const Point x = p + (q - p) * (static_cast<double>(s) / n);
      const int ci = static_cast<int>(std::floor((x.x() - g_.x0) / h_));
      const int cj = static_cast<int>(std::floor((x.y() - g_.y0) / h_));
      if (ci >= 0 && cj >= 0 && ci < g_.nx && cj < g_.ny && dist_[Index(ci, cj)] < 0.5 * h_) continue;
      Stamp(x);
    }
    return false;
  });
}

void HitMap::Stamp(const Point& hit) {
  const int ci = static_cast<int>(std::floor((hit.x() - g_.x0) / h_));
  const int cj = static_cast<int>(std::floor((hit.y() - g_.y0) / h_));
  const int w = static_cast<int>(std::ceil(band_ / h_)) + 1;
  for (int j = std::max(0, cj - w); j <= std::min(g_.ny - 1, cj + w); ++j)
    for (int i = std::max(0, ci - w); i <= std::min(g_.nx - 1, ci + w); ++i) {
      const double d = (Centre(i, j) - hit).norm();
      double& slot = dist_[Index(i, j)];
      if (d < slot) slot = d;
    }
}

void HitMap::Block(const Point& p, double radius) {
  if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !(radius > 0)) return;
  blocks_.emplace_back(p, radius);
  Cover(p);
  StampBlock(p, radius);  // again after a regrowth: stamping is idempotent
}

void HitMap::StampBlock(const Point& p, double radius) {
  const int ci = static_cast<int>(std::floor((p.x() - g_.x0) / h_));
  const int cj = static_cast<int>(std::floor((p.y() - g_.y0) / h_));
  const int w = static_cast<int>(std::ceil(radius / h_)) + 1;
  for (int j = std::max(0, cj - w); j <= std::min(g_.ny - 1, cj + w); ++j)
    for (int i = std::max(0, ci - w); i <= std::min(g_.nx - 1, ci + w); ++i)
      if ((Centre(i, j) - p).norm() <= radius) blocked_[Index(i, j)] = 1;
}

void HitMap::Add(const Point& hit) {
  if (!std::isfinite(hit.x()) || !std::isfinite(hit.y())) return;
  const double q = h_ / 100.0;
  const double kx = std::floor(hit.x() / q), ky = std::floor(hit.y() / q);
  if (std::abs(kx) < 2.0e9 && std::abs(ky) < 2.0e9) {
    const auto key = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(static_cast<std::int64_t>(kx))) << 32) |
                     static_cast<std::uint32_t>(static_cast<std::int64_t>(ky));
    if (!keys_.insert(key).second) return;
  }
  hits_.push_back(hit);
  const int k = static_cast<int>(hits_.size()) - 1;
  buckets_[Bucket(hit)].push_back(k);
  Cover(hit);
  Stamp(hit);  // again after a regrowth: stamping is idempotent
  StampLinks(k);
}

template <class Open, class Cost>
HitMap::Way HitMap::Search(const Point& from, const Point& goal, double reach, Open open, Cost cost) {
  Way way;
  if (g_.nx == 0) return way;
  if (++epoch_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0);
    epoch_ = 1;
  }
  auto heuristic = [&](int k) {
    const Point c = Centre(k % g_.nx, k / g_.nx);
    return static_cast<float>(std::max(0.0, (c - goal).norm() - reach));
  };
  using Entry = std::pair<float, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
  const int source = CellOf(from);
  stamp_[source] = epoch_;
  cost_[source] = 0;
  parent_[source] = -1;
  queue.emplace(heuristic(source), source);
  static constexpr int kDi[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  static constexpr int kDj[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  const float diag = static_cast<float>(std::sqrt(2.0) * h_), side = static_cast<float>(h_);
  int found = -1;
  while (!queue.empty()) {
    const auto [f, k] = queue.top();
    queue.pop();
    const float g = cost_[k];
    if (f > g + heuristic(k) + 1e-6f) continue;  // stale entry
    const int i = k % g_.nx, j = k / g_.nx;
    if ((Centre(i, j) - goal).norm() <= reach) {
      found = k;
      break;
    }
    for (int n = 0; n < 8; ++n) {
      const int a = i + kDi[n], b = j + kDj[n];
      if (a < 0 || b < 0 || a >= g_.nx || b >= g_.ny) continue;
      const int m = Index(a, b);
      if (!open(m)) continue;
      const float step = (n < 4 ? side : diag) * cost(m);
      const float next = g + step;
      if (stamp_[m] == epoch_ && cost_[m] <= next) continue;
      stamp_[m] = epoch_;
      cost_[m] = next;
      parent_[m] = k;
      queue.emplace(next + heuristic(m), m);
    }
  }
  if (found < 0) return way;
  way.found = true;
  for (int k = found; k >= 0; k = parent_[k]) way.points.push_back(Centre(k % g_.nx, k / g_.nx));
  std::reverse(way.points.begin(), way.points.end());
  way.points.front() = from;
  way.points.push_back(goal);
  for (std::size_t i = 1; i < way.points.size(); ++i)
    way.length += (way.points[i] - way.points[i - 1]).norm();
  return way;
}

HitMap::Way HitMap::Plan(const Point& from, const Point& goal, double tol, double room) {
  Cover(from);
  Cover(goal);
  const double reach = tol + h_ * std::sqrt(0.5);
  const double closed = r_ - h_ * std::sqrt(0.5);
  const double keep = r_ + room + 0.5 * h_;
  return Search(
      from, goal, reach, [&](int k) { return dist_[k] >= closed && !blocked_[k]; },
      [&](int k) {
        const double d = dist_[k];
        double c = 1.0 + 3.0 * std::max(0.0, r_ + clearance_ - d) / clearance_;
        // A place with less room than the robot needs to move on: passed only
        // when nothing else goes through.
        // Tighter costs more, so a way through a gap keeps to its middle.
        if (d <= keep) c += kTight * (1.0 + 10.0 * (keep - d) / keep);
        return static_cast<float>(c);
      });
}

HitMap::Way HitMap::WayInDisks(const Point& from, const Point& goal, double tol,
                               const std::vector<geometry::Disk>& disks, double keep) {
  Cover(from);
  Cover(goal);
  for (const geometry::Disk& d : disks) {
    Cover(d.center + Point(d.radius, d.radius));
    Cover(d.center - Point(d.radius, d.radius));
  }
  std::vector<char> inside(dist_.size(), 0);
  for (const geometry::Disk& d : disks) {
    const double r = d.radius - 0.01;
    if (r <= 0) continue;
    const int i0 = std::max(0, static_cast<int>(std::floor((d.center.x() - r - g_.x0) / h_)));
    const int i1 = std::min(g_.nx - 1, static_cast<int>(std::floor((d.center.x() + r - g_.x0) / h_)));
    const int j0 = std::max(0, static_cast<int>(std::floor((d.center.y() - r - g_.y0) / h_)));
    const int j1 = std::min(g_.ny - 1, static_cast<int>(std::floor((d.center.y() + r - g_.y0) / h_)));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i)
        if ((Centre(i, j) - d.center).squaredNorm() < r * r) inside[Index(i, j)] = 1;
  }
  auto open = [&](int k) { return inside[k] && dist_[k] > keep && !blocked_[k]; };
  Way way = Search(from, goal, tol, open, [](int) { return 1.0f; });
  if (!way.found || way.points.size() < 3) return way;
  // Pull straight: every cell the segment passes through between those of
  // its ends is open (the cells in order, after Amanatides and Woo).
  auto straight = [&](const Point& a, const Point& b) {
    const double fx = (a.x() - g_.x0) / h_, fy = (a.y() - g_.y0) / h_;
    const double tx = (b.x() - g_.x0) / h_, ty = (b.y() - g_.y0) / h_;
    int i = static_cast<int>(std::floor(fx)), j = static_cast<int>(std::floor(fy));
    const int ie = static_cast<int>(std::floor(tx)), je = static_cast<int>(std::floor(ty));
    const double dx = tx - fx, dy = ty - fy;
    const int si = dx > 0 ? 1 : -1, sj = dy > 0 ? 1 : -1;
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const double step_x = dx != 0 ? 1.0 / std::abs(dx) : kInf;
    const double step_y = dy != 0 ? 1.0 / std::abs(dy) : kInf;
    double next_x = dx != 0 ? (si > 0 ? i + 1 - fx : fx - i) * step_x : kInf;
    double next_y = dy != 0 ? (sj > 0 ? j + 1 - fy : fy - j) * step_y : kInf;
    for (int left = std::abs(ie - i) + std::abs(je - j); left > 0; --left) {
      if (next_x < next_y) {
        next_x += step_x;
        i += si;
      } else {
        next_y += step_y;
        j += sj;
      }
      if (i == ie && j == je) break;
      if (i < 0 || j < 0 || i >= g_.nx || j >= g_.ny || !open(Index(i, j))) return false;
    }
    return true;
  };
  std::vector<Point> pulled{way.points.front()};
  std::size_t at = 0;
  while (at + 1 < way.points.size()) {
    std::size_t next = at + 1;
    for (std::size_t j = way.points.size() - 1; j > at + 1; --j)
      if (straight(way.points[at], way.points[j])) {
        next = j;
        break;
      }
    pulled.push_back(way.points[next]);
    at = next;
  }
  way.points = std::move(pulled);
  way.length = 0;
  for (std::size_t i = 1; i < way.points.size(); ++i)
    way.length += (way.points[i] - way.points[i - 1]).norm();
  return way;
}

double HitMap::NearestSeen(const Point& p) const {
  double best = 2 * r_;
  ForNear(p, [&](int k) {
    best = std::min(best, (hits_[k] - p).norm());
    return false;
  });
  return best;
}

namespace {

// The orientation of c against the line a -> b, or 0 when floating point
// cannot tell its sign (the error bound of the determinant, with room).
double Orient(const Point& a, const Point& b, const Point& c) {
  const double l = (b.x() - a.x()) * (c.y() - a.y()), r = (b.y() - a.y()) * (c.x() - a.x());
  const double det = l - r;
  const double bound = 1e-12 * (std::abs(l) + std::abs(r));
  return std::abs(det) > bound ? det : 0.0;
}

double SegmentDistance(const Point& p, const Point& a, const Point& b) {
  const Point d = b - a;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

}  // namespace

bool HitMap::ProvenNoPath(const Point& from, const Point& goal, double tol, double r) const {
  if (!(r > 0) || r > r_ || hits_.empty()) return false;
  const double scale = 1.0 + std::abs(from.x()) + std::abs(from.y()) + std::abs(goal.x()) + std::abs(goal.y());
  const double room = 1e-9 * scale;
  // A link p-q (|p - q| < 2r) and whether [from, goal] crosses it; nullopt
  // when it is not usable: too near the goal disk or the start, or a
  // crossing floating point cannot decide.
  auto link = [&](const Point& p, const Point& q) -> std::optional<bool> {
    if ((p - q).norm() >= 2 * r) return std::nullopt;
    if (SegmentDistance(goal, p, q) <= tol + room || SegmentDistance(from, p, q) <= room)
      return std::nullopt;
    const double o1 = Orient(from, goal, p), o2 = Orient(from, goal, q);
    const double o3 = Orient(p, q, from), o4 = Orient(p, q, goal);
    const bool sides_pq = (o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0);
    const bool sides_s = (o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0);
    if (sides_pq && sides_s) return true;
    // Not crossing for sure: p and q strictly on one side of the line, or
    // from and goal strictly on one side of the link's line.
    if ((o1 > 0 && o2 > 0) || (o1 < 0 && o2 < 0) || (o3 > 0 && o4 > 0) || (o3 < 0 && o4 < 0))
      return false;
    return std::nullopt;
  };
  // Two-colour the link graph by the parity of crossings: a link that joins
  // two points of the same colour with an odd crossing (or of different
  // colours with an even one) closes a chain that crosses an odd number of
  // times.
  const int n = static_cast<int>(hits_.size());
  std::vector<signed char> colour(n, -1);
  std::vector<int> stack;
  for (int s0 = 0; s0 < n; ++s0) {
    if (colour[s0] >= 0) continue;
    colour[s0] = 0;
    stack.assign(1, s0);
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      const Point p = hits_[v];
      const bool odd = ForNear(p, [&](int u) {
        if (u == v) return false;
        const std::optional<bool> crosses = link(p, hits_[u]);
        if (!crosses) return false;
        const signed char want = static_cast<signed char>(colour[v] ^ (*crosses ? 1 : 0));
        if (colour[u] < 0) {
          colour[u] = want;
          stack.push_back(u);
          return false;
        }
        return colour[u] != want;
      });
      if (odd) return true;
    }
  }
  return false;
}

}  // namespace mdle::planner
