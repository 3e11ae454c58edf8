#pragma once
/// @file Obstacle-free disks and the world model built from them (paper
/// sections 3.1, 3.2, 3.4): FreeDisk, the local world, and the global world
/// as a DiskNetwork with clean-up and its intersection graph; `mdle-disks/1`
/// files.
///
/// @par Paper
/// Manikonda, Krishnaprasad, Hendler 1995, section 3.1 (B_ofd(C, rho_ofd),
/// rho_ofd = min of the readings), footnote 4 (disks from readings can hold
/// obstacles in blind spots), section 3.4 (i) (a disk contained in another is
/// redundant).

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "geometry/predicates.h"
#include "geometry/sensors.h"
#include "geometry/world.h"

namespace mdle::geometry {

/// Where a disk's radius comes from.
enum class DiskOrigin {
  kReadings,  ///< paper mode: rho = min of the active readings (footnote 4: may miss obstacles)
  kVerified,  ///< radius proven obstacle-free against the known world, exact, rounded down
};
[[nodiscard]] std::string_view to_string(DiskOrigin o);

/// An obstacle-free disk B(C, rho) with the readings that produced it.
struct FreeDisk {
  Disk disk;
  std::vector<double> readings;  ///< eye, body (and tail) readings; may be empty
  double rho = 0.0;              ///< rho_ofd from the readings (or the hint)
  DiskOrigin origin = DiskOrigin::kReadings;
  bool verified = false;  ///< ExactDiskIsFree held against the known world
};

/// Paper mode: centre C, radius rho = scan.ofd, unverified.
[[nodiscard]] FreeDisk FreeDiskFromScan(const Point& center, const Scan& scan);
/// Sound mode: the largest double radius <= rho_hint proven free (exact;
/// ExactFreeRadius). verified is false only if that radius is 0.
[[nodiscard]] FreeDisk VerifiedFreeDisk(const World& w, const Point& center, double rho_hint);
/// Checks a disk against the known world exactly; sets and returns `verified`.
bool Verify(FreeDisk& d, const World& w);

/// The local world: intersecting disks in the order visited.
class LocalWorld {
 public:
  /// Appends a node. @return false (and appends nothing) if it does not
  /// intersect the previous node (closed disks).
  bool Add(FreeDisk d);
  [[nodiscard]] const std::vector<FreeDisk>& nodes() const { return nodes_; }
  [[nodiscard]] bool empty() const { return nodes_.empty(); }

 private:
  std::vector<FreeDisk> nodes_;
};

/// The global world: local worlds patched together. `links` is the
/// intersection graph: pairs (i, j), i < j, whose open disks overlap (tangent
/// disks share a single point, no passage).
class DiskNetwork {
 public:
  DiskNetwork() = default;
  explicit DiskNetwork(std::vector<FreeDisk> disks);
  /// The disks with the given links (as SetLinks), not recomputed.
  DiskNetwork(std::vector<FreeDisk> disks, std::vector<std::pair<int, int>> links);

  [[nodiscard]] const std::vector<FreeDisk>& disks() const { return disks_; }
  [[nodiscard]] const std::vector<std::pair<int, int>>& links() const { return links_; }
  [[nodiscard]] std::size_t size() const { return disks_.size(); }
  [[nodiscard]] std::vector<Disk> PlainDisks() const;
  [[nodiscard]] DiskUnion Union() const { return DiskUnion(PlainDisks()); }

  /// Appends a disk and its links. @return its index.
  int Add(FreeDisk d);
  /// Appends every node of a local world.
  void Patch(const LocalWorld& local);
  /// Section 3.4 (i): removes every disk contained in another (exactly;
  /// of equal disks the first is kept), keeps the order of the rest and
  /// rebuilds the links. @return the indices removed (old numbering).
  std::vector<int> CleanUp();
  /// Recomputes the intersection graph.
  void RebuildLinks();
  /// Replaces the links (e.g. from a file); pairs are normalised to i < j.
  void SetLinks(std::vector<std::pair<int, int>> links);
  /// Shortest path over the graph by centre-to-centre length (Dijkstra).
  [[nodiscard]] std::optional<std::vector<int>> ShortestPath(int from, int to) const;
  /// Index of a disk containing p (exact, closed), the deepest if several.
  [[nodiscard]] std::optional<int> DiskContaining(const Point& p) const;

 private:
  std::vector<FreeDisk> disks_;
  std::vector<std::pair<int, int>> links_;
};

/// `mdle-disks/1`: {"format","disks":[{"center":[x,y],"radius":r, optional
/// "origin","verified","rho","readings"}],"links":[[i,j],...]}; doubles are
/// printed shortest round-trip, so a file reloads bit for bit. Without
/// "links", the links are computed.
[[nodiscard]] nlohmann::json ToJson(const DiskNetwork& n);
/// @throws mdle::InputError with the field path (`disks[2].radius: must be positive`)
[[nodiscard]] DiskNetwork ParseDisks(const nlohmann::json& j, const std::string& file = "");
[[nodiscard]] DiskNetwork LoadDisks(const std::string& path);
/// Writes ToJson(n) (two-space indent) to `path`. @throws mdle::InputError if unwritable
void SaveDisks(const DiskNetwork& n, const std::string& path);

}  // namespace mdle::geometry
