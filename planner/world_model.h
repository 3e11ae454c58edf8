#pragma once
/// @file The world model of paper section 3.2: a network of obstacle-free
/// disks, one node per partial plan. The local world is the list of disks of
/// one run in visiting order; the global world patches the runs together,
/// with the clean-up of redundant (contained) disks.

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "geometry/types.h"

namespace mdle::planner {

using geometry::Disk;
using geometry::Point;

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

  /// `mdle-disks/1` of the live disks with links between intersecting ones.
  [[nodiscard]] nlohmann::ordered_json ToJson() const;

 private:
  std::vector<DiskNode> nodes_;
};

/// `mdle-disks/1` of any disks, with links between intersecting ones.
nlohmann::ordered_json DisksToJson(const std::vector<Disk>& disks);

}  // namespace mdle::planner
