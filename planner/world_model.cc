#include "planner/world_model.h"

#include <algorithm>
#include <limits>
#include <queue>

#include "geometry/predicates.h"

namespace mdle::planner {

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
      if (!geometry::DiskInDisk(nodes_[i].disk, nodes_[j].disk)) continue;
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
  while (!queue.empty()) {
    auto [d, i] = queue.top();
    queue.pop();
    if (d > dist[i]) continue;
    for (int j = 0; j < n; ++j) {
      if (j == i || !geometry::DisksOverlap(disks[i], disks[j])) continue;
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

nlohmann::ordered_json DisksToJson(const std::vector<Disk>& disks) {
  nlohmann::ordered_json j;
  j["format"] = "mdle-disks/1";
  j["disks"] = nlohmann::ordered_json::array();
  for (const auto& d : disks)
    j["disks"].push_back({{"center", {d.center.x(), d.center.y()}}, {"radius", d.radius}});
  j["links"] = nlohmann::ordered_json::array();
  for (std::size_t a = 0; a < disks.size(); ++a)
    for (std::size_t b = a + 1; b < disks.size(); ++b)
      if (geometry::DisksIntersect(disks[a], disks[b])) j["links"].push_back({a, b});
  return j;
}

nlohmann::ordered_json WorldModel::ToJson() const {
  std::vector<Disk> live_disks;
  for (const auto& n : nodes_)
    if (!n.removed) live_disks.push_back(n.disk);
  return DisksToJson(live_disks);
}

}  // namespace mdle::planner
