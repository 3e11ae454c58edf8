#pragma once
/// @file The world model of paper sections 3.2 and 3.4, the one the planner
/// runs: a network of obstacle-free disks, one node per partial plan. The
/// local world is the list of disks of one run in visiting order; the global
/// world patches the runs together, with the clean-up of redundant
/// (contained) disks, the shortest chain of overlapping disks and the route
/// through a chain. Written as `mdle-disks/1` by the one writer (disks.h).

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "geometry/types.h"

namespace mdle::geometry {

/// One node: the obstacle-free disk B(C, rho_ofd) where a partial plan was
/// generated, with what the sensors saw there.
struct DiskNode {
  Disk disk;                ///< centre C = the robot's position, radius rho_ofd
  std::vector<Point> hits;  ///< obstacle points the sensors returned
  int run = 0;              ///< the run (0-based) that added it
  int visits = 1;           ///< how often the robot came back into it (entries from outside)
  bool inside = true;       ///< the robot's last node lay in it
  bool removed = false;     ///< dropped by the clean-up (contained in another)
};

/// The disk network.
class WorldModel {
 public:
  /// Adds the node of a new partial plan; every live disk of the same run
  /// that the robot re-enters (its centre in it, the previous node's not)
  /// counts a visit. Returns its index.
  int Add(const Disk& disk, std::vector<Point> hits, int run);
  [[nodiscard]] const std::vector<DiskNode>& nodes() const { return nodes_; }
  [[nodiscard]] int size() const { return static_cast<int>(nodes_.size()); }
  /// Live (not removed) nodes.
  [[nodiscard]] int live() const;
  /// Most visits of a live disk of `run` containing p (0 if none).
  [[nodiscard]] int VisitsAt(const Point& p, int run) const;
  /// The local world of `run`: its node indices in visiting order.
  [[nodiscard]] std::vector<int> LocalWorld(int run) const;

  /// Clean-up, step (i) of section 3.4: removes every disk contained in
  /// another live disk (exact, geometry::DiskInDisk; of two equal disks the
  /// later goes). Returns how many were removed.
  int RemoveContained();

  /// The disks shrunk by `margin` (the region the robot's centre may use:
  /// rho - robot radius - margin), live ones with a positive radius, with
  /// their node indices.
  [[nodiscard]] std::vector<Disk> Shrunk(double margin, std::vector<int>* index = nullptr) const;

  /// The shortest chain of overlapping shrunk disks (Dijkstra on centre
  /// distances, links where the open disks overlap) from a disk containing
  /// `from` to a disk containing `to`, or to the disk nearest `to` if none
  /// contains it. Indices into `disks`; empty if `from` is in none.
  [[nodiscard]] static std::vector<int> ShortestChain(const std::vector<Disk>& disks,
                                                      const Point& from, const Point& to);

  /// `mdle-disks/1` of the live disks (geometry::ToJson(DiskNetwork): links
  /// between disks whose open disks overlap).
  [[nodiscard]] nlohmann::json ToJson() const;

 private:
  std::vector<DiskNode> nodes_;
};

/// The route through a chain of disks: the start, the centre of every disk
/// of the chain, the goal (when the last chain disk holds it; else the last
/// centre is the end).
struct DiskRoute {
  std::vector<Point> points;  ///< P_0 = start, P_1..P_m = C_chain[0..], maybe the goal
  std::vector<int> disk_of;   ///< per point: the chain position of a disk holding it
  bool ends_at_goal = false;
};
[[nodiscard]] DiskRoute RouteThroughChain(const std::vector<Disk>& disks,
                                          const std::vector<int>& chain, const Point& start,
                                          const Point& goal);

}  // namespace mdle::geometry
