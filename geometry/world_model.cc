#include "geometry/world_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

#include "geometry/disks.h"
#include "geometry/predicates.h"

namespace mdle::geometry {

namespace {

// Floating-point filters in front of the exact predicates: a pair is decided
// in double when it is clear by a relative 1e-9 of its scale, else exactly.
constexpr double kFilter = 1e-9;

double Scale(const Disk& a, const Disk& b) {
  return 1.0 + std::abs(a.center.x()) + std::abs(a.center.y()) + std::abs(b.center.x()) +
         std::abs(b.center.y()) + a.radius + b.radius;
}

// a in b (closed), exactly.
bool InDisk(const Disk& a, const Disk& b) {
  const double d = (a.center - b.center).norm(), gap = b.radius - a.radius - d;
  const double tol = kFilter * Scale(a, b);
  if (gap > tol) return true;
  if (gap < -tol) return false;
  return DiskInDisk(a, b);
}

// Overlap of the open disks (open = true) or of the closed ones, exactly.
bool Meet(const Disk& a, const Disk& b, bool open) {
  const double d = (a.center - b.center).norm(), gap = a.radius + b.radius - d;
  const double tol = kFilter * Scale(a, b);
  if (gap > tol) return true;
  if (gap < -tol) return false;
  return open ? DisksOverlap(a, b) : DisksIntersect(a, b);
}

// For each disk, the others it meets: a sweep over the disks sorted by their
// left edge, so only pairs whose x-extents meet are tested.
std::vector<std::vector<int>> Neighbours(const std::vector<Disk>& disks, bool open) {
  const int n = static_cast<int>(disks.size());
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return disks[a].center.x() - disks[a].radius < disks[b].center.x() - disks[b].radius;
  });
  std::vector<std::vector<int>> out(n);
  for (int k = 0; k < n; ++k) {
    const Disk& a = disks[order[k]];
    const double right = a.center.x() + a.radius;
    for (int m = k + 1; m < n; ++m) {
      const Disk& b = disks[order[m]];
      const double tol = kFilter * Scale(a, b);
      if (b.center.x() - b.radius > right + tol) break;
      if (Meet(a, b, open)) {
        out[order[k]].push_back(order[m]);
        out[order[m]].push_back(order[k]);
      }
    }
  }
  for (auto& v : out) std::sort(v.begin(), v.end());
  return out;
}

}  // namespace

int WorldModel::Add(const Disk& disk, std::vector<Point> hits, int run) {
  for (auto& n : nodes_) {
    if (n.removed || n.run != run) continue;
    const bool inside = (disk.center - n.disk.center).norm() <= n.disk.radius;
    if (inside && !n.inside) ++n.visits;
    n.inside = inside;
  }
  nodes_.push_back(DiskNode{disk, std::move(hits), run, 1, true, false});
  return size() - 1;
}

int WorldModel::live() const {
  return static_cast<int>(std::count_if(nodes_.begin(), nodes_.end(),
                                        [](const DiskNode& n) { return !n.removed; }));
}

int WorldModel::VisitsAt(const Point& p, int run) const {
  int most = 0;
  for (const auto& n : nodes_)
    if (!n.removed && n.run == run && (p - n.disk.center).norm() <= n.disk.radius)
      most = std::max(most, n.visits);
  return most;
}

std::vector<int> WorldModel::LocalWorld(int run) const {
  std::vector<int> out;
  for (int i = 0; i < size(); ++i)
    if (nodes_[i].run == run) out.push_back(i);
  return out;
}

int WorldModel::RemoveContained() {
  int removed = 0;
  for (int i = 0; i < size(); ++i) {
    if (nodes_[i].removed) continue;
    for (int j = 0; j < size(); ++j) {
      if (i == j || nodes_[j].removed) continue;
      if (!InDisk(nodes_[i].disk, nodes_[j].disk)) continue;
      // Equal disks: keep the earlier one.
      if (nodes_[i].disk == nodes_[j].disk && i < j) continue;
      nodes_[i].removed = true;
      ++removed;
      break;
    }
  }
  return removed;
}

std::vector<Disk> WorldModel::Shrunk(double margin, std::vector<int>* index) const {
  std::vector<Disk> out;
  if (index) index->clear();
  for (int i = 0; i < size(); ++i) {
    const auto& n = nodes_[i];
    if (n.removed || n.disk.radius - margin <= 1e-6) continue;
    out.push_back(Disk{n.disk.center, n.disk.radius - margin});
    if (index) index->push_back(i);
  }
  return out;
}

std::vector<int> WorldModel::ShortestChain(const std::vector<Disk>& disks, const Point& from,
                                           const Point& to) {
  const int n = static_cast<int>(disks.size());
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> dist(n, kInf);
  std::vector<int> prev(n, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  for (int i = 0; i < n; ++i) {
    if ((from - disks[i].center).norm() <= disks[i].radius) {
      dist[i] = (from - disks[i].center).norm();
      queue.push({dist[i], i});
    }
  }
  if (queue.empty()) return {};
  const std::vector<std::vector<int>> links = Neighbours(disks, /*open=*/true);
  while (!queue.empty()) {
    auto [d, i] = queue.top();
    queue.pop();
    if (d > dist[i]) continue;
    for (int j : links[i]) {
      const double nd = d + (disks[i].center - disks[j].center).norm();
      if (nd < dist[j]) {
        dist[j] = nd;
        prev[j] = i;
        queue.push({nd, j});
      }
    }
  }
  // The end: a reached disk containing `to` (shortest), else the reached disk nearest it.
  int best = -1;
  double best_key = kInf;
  bool best_contains = false;
  for (int i = 0; i < n; ++i) {
    if (dist[i] == kInf) continue;
    const double gap = (to - disks[i].center).norm();
    const bool contains = gap <= disks[i].radius;
    const double key = contains ? dist[i] + gap : gap - disks[i].radius;
    if ((contains && !best_contains) || (contains == best_contains && key < best_key)) {
      best = i;
      best_key = key;
      best_contains = contains;
    }
  }
  std::vector<int> chain;
  for (int i = best; i >= 0; i = prev[i]) chain.push_back(i);
  std::reverse(chain.begin(), chain.end());
  return chain;
}

nlohmann::json WorldModel::ToJson() const {
  DiskNetwork n;
  for (const auto& node : nodes_)
    if (!node.removed) {
      FreeDisk d;
      d.disk = node.disk;
      d.rho = node.disk.radius;
      n.Add(std::move(d));
    }
  return geometry::ToJson(n);
}

DiskRoute RouteThroughChain(const std::vector<Disk>& disks, const std::vector<int>& chain,
                            const Point& start, const Point& goal) {
  DiskRoute r;
  if (chain.empty()) return r;
  r.points.push_back(start);
  r.disk_of.push_back(0);
  for (std::size_t k = 0; k < chain.size(); ++k) {
    r.points.push_back(disks[chain[k]].center);
    r.disk_of.push_back(static_cast<int>(k));
  }
  const Disk& last = disks[chain.back()];
  if ((goal - last.center).norm() <= last.radius) {
    r.points.push_back(goal);
    r.disk_of.push_back(static_cast<int>(chain.size()) - 1);
    r.ends_at_goal = true;
  }
  return r;
}

}  // namespace mdle::geometry
