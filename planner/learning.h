#pragma once
/// @file World-model update ("learning", paper section 3.4): on a repeat task
/// the plan is shortened over the disks explored before: (i) drop disks
/// contained in others, (ii) replace two partial plans C_i -> C_{i+1} ->
/// C_{i+2} by one staying in B_i U B_{i+1}, (iii) look further ahead,
/// C_i -> C_{i+j+k}, inside the union of the disks in between.
///
/// @par Reference
/// Manikonda, Krishnaprasad, Hendler (1995), section 3.4, observations (i)-(iii).

#include <functional>
#include <vector>

#include "geometry/predicates.h"
#include "geometry/types.h"

namespace mdle::planner {

using geometry::Disk;
using geometry::Point;

/// The route through a chain of disks before shortening: the start, the
/// centre of every disk of the chain, the goal (when some chain disk holds
/// it; else the last centre is the end).
struct DiskRoute {
  std::vector<Point> points;  ///< P_0 = start, P_1..P_m = C_chain[0..], maybe the goal
  std::vector<int> disk_of;   ///< per point: the chain position of a disk holding it
  bool ends_at_goal = false;
};
[[nodiscard]] DiskRoute RouteThroughChain(const std::vector<Disk>& disks,
                                          const std::vector<int>& chain, const Point& start,
                                          const Point& goal);

/// The shortened route: indices of the points kept, and which steps did it.
struct Shortening {
  std::vector<int> kept;    ///< indices into the route's points, first and last included
  int pairs_merged = 0;     ///< (ii): hops P_i -> P_{i+2}
  int looked_ahead = 0;     ///< (iii): hops P_i -> P_{i+j}, j >= 3
  double length = 0.0;      ///< polyline length of the kept points
  double original_length = 0.0;  ///< polyline length of all points
};

/// Greedy furthest-reachable shortening: from each kept point, the furthest
/// later point `feasible(i, j)` accepts. feasible(i, i + 1) is assumed.
[[nodiscard]] Shortening ShortenGreedy(const std::vector<Point>& points,
                                       const std::function<bool(int, int)>& feasible);

/// The straight-line version of (ii)-(iii): P_i -> P_j is kept when the
/// segment lies in the union of the chain's disks from the disk holding P_i
/// to the disk holding P_j (exact: geometry::DiskUnion::ContainsSegment).
[[nodiscard]] Shortening ShortenRoute(const std::vector<Disk>& disks,
                                      const std::vector<int>& chain, const DiskRoute& route);

/// Step (i) on a list of disks: the indices of those not contained in
/// another (exact geometry::DiskInDisk; of equal disks the first stays).
[[nodiscard]] std::vector<int> UncontainedDisks(const std::vector<Disk>& disks);

}  // namespace mdle::planner
