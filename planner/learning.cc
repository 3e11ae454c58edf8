#include "planner/learning.h"

#include <algorithm>

namespace mdle::planner {

namespace {

double PolylineLength(const std::vector<Point>& p, const std::vector<int>& idx) {
  double len = 0;
  for (std::size_t k = 1; k < idx.size(); ++k) len += (p[idx[k]] - p[idx[k - 1]]).norm();
  return len;
}

}  // namespace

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

Shortening ShortenGreedy(const std::vector<Point>& points,
                         const std::function<bool(int, int)>& feasible) {
  Shortening s;
  const int n = static_cast<int>(points.size());
  std::vector<int> all(n);
  for (int i = 0; i < n; ++i) all[i] = i;
  s.original_length = PolylineLength(points, all);
  if (n == 0) return s;
  int i = 0;
  s.kept.push_back(0);
  while (i < n - 1) {
    int j = n - 1;
    while (j > i + 1 && !feasible(i, j)) --j;
    if (j == i + 2) ++s.pairs_merged;
    if (j >= i + 3) ++s.looked_ahead;
    s.kept.push_back(j);
    i = j;
  }
  s.length = PolylineLength(points, s.kept);
  return s;
}

Shortening ShortenRoute(const std::vector<Disk>& disks, const std::vector<int>& chain,
                        const DiskRoute& route) {
  auto feasible = [&](int i, int j) {
    const int a = std::min(route.disk_of[i], route.disk_of[j]);
    const int b = std::max(route.disk_of[i], route.disk_of[j]);
    std::vector<Disk> span;
    for (int k = a; k <= b; ++k) span.push_back(disks[chain[k]]);
    const geometry::DiskUnion u(std::move(span));
    return u.ContainsSegment(route.points[i], route.points[j]);
  };
  return ShortenGreedy(route.points, feasible);
}

std::vector<int> UncontainedDisks(const std::vector<Disk>& disks) {
  std::vector<int> out;
  const int n = static_cast<int>(disks.size());
  for (int i = 0; i < n; ++i) {
    bool contained = false;
    for (int j = 0; j < n && !contained; ++j) {
      if (i == j || !geometry::DiskInDisk(disks[i], disks[j])) continue;
      contained = !(disks[i] == disks[j]) || j < i;
    }
    if (!contained) out.push_back(i);
  }
  return out;
}

}  // namespace mdle::planner
