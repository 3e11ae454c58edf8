#pragma once
/// @file Obstacle-free disks (paper section 3.1) and the one reader and
/// writer of `mdle-disks/1` files (a DiskNetwork: disks and their
/// intersection graph).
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

/// Sound mode: the largest double radius <= rho_hint proven free (exact;
/// ExactFreeRadius). verified is false only if that radius is 0.
[[nodiscard]] FreeDisk VerifiedFreeDisk(const World& w, const Point& center, double rho_hint);
/// Checks a disk against the known world exactly; sets and returns `verified`.
bool Verify(FreeDisk& d, const World& w);

/// Disks with their intersection graph: what an `mdle-disks/1` file holds.
/// `links`: pairs (i, j), i < j, whose open disks overlap (tangent disks share
/// a single point, no passage). The world model the planner runs, with its
/// clean-up and shortest chain, is geometry/world_model.h.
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
  /// Recomputes the intersection graph.
  void RebuildLinks();
  /// Replaces the links (e.g. from a file); pairs are normalised to i < j.
  void SetLinks(std::vector<std::pair<int, int>> links);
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
