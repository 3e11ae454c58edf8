#pragma once
/// @file The obstacle points a robot's range sensors have returned, kept on a
/// grid, and the shortest way to the goal under the free-space assumption
/// (space no ray has seen is taken as free; Koenig and Likhachev's D* Lite
/// navigation and TangentBug both plan this way). The planner's strategy
/// "map" heads along that way inside its free disk; when no way exists the
/// goal is proven unreachable (HitMap::ProvenNoPath).
///
/// Knows nothing of the world: only the points passed to Add.

#include <cstdint>
#include <limits>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "geometry/types.h"

namespace mdle::planner {

using geometry::Point;

/// Sensed obstacle points on a grid of square cells, with the least
/// distance from every cell's centre to the points near it.
class HitMap {
 public:
  /// @param robot_radius the robot's radius r (m): its centre must keep r
  ///   from every obstacle point.
  /// @param clearance how far beyond r a way prefers to keep (m): the cost
  ///   of a cell rises as its clearance falls below r + clearance.
  /// @param cell the cell's side (m).
  HitMap(double robot_radius, double clearance, double cell);

  /// Adds an obstacle point (points within a hundredth of a cell of a kept
  /// one add nothing: dropping points only ever removes obstacles). Two
  /// points nearer than twice the radius close the segment between them to
  /// the way: the robot cannot pass between them.
  void Add(const Point& hit);
  /// Closes B(p, radius) to the way (not to the proof): a place the robot
  /// found it cannot pass although no two points close it.
  void Block(const Point& p, double radius);
  /// Makes sure the grid covers `p` with room around it.
  void Cover(const Point& p);

  /// A way for the robot's centre from `from` to the goal disk B(goal, tol).
  struct Way {
    bool found = false;
    std::vector<Point> points;  ///< from `from` to a point in the goal disk
    double length = 0;
  };
  /// The least-cost way through every cell whose centre keeps r less half a
  /// cell's diagonal from every point and link and that is not blocked; a
  /// cell's cost is its length times 1 + a penalty that grows as its
  /// clearance falls below r + clearance, and much more below r + `room`
  /// (a place the robot cannot move on in: taken only when nothing else
  /// goes through). A guide, not a proof.
  [[nodiscard]] Way Plan(const Point& from, const Point& goal, double tol, double room = 0.0);

  /// The shortest way (no clearance penalty) from `from` to B(goal, tol)
  /// through cells whose centre lies inside one of `disks` and keeps more
  /// than `keep` from every point and link, pulled straight over such cells:
  /// the route of a repeat run through the disks of earlier runs. Not found
  /// when none goes through. A guide: the hops along it are checked exactly.
  [[nodiscard]] Way WayInDisks(const Point& from, const Point& goal, double tol,
                               const std::vector<geometry::Disk>& disks, double keep);

  /// True only when no path of the robot's centre from `from` into B(goal,
  /// tol) keeps a distance of at least `r` (<= the radius given to the
  /// constructor) from every point added. The proof is a closed chain of
  /// points, each less than 2r from the next, that the segment [from, goal]
  /// crosses an odd number of times and that keeps clear of the goal disk:
  /// it winds around the goal and not the start, so every path crosses one
  /// of its links, and a centre on a link is nearer than r to one of its
  /// ends. Links whose crossing floating point cannot decide are left out
  /// (a proof is then missed, never made up). Sound for exact readings.
  [[nodiscard]] bool ProvenNoPath(const Point& from, const Point& goal, double tol, double r) const;

  /// The least distance from p to a point added (what the sensors returned,
  /// not the world), exactly, if it is below
  /// twice the radius; else twice the radius.
  [[nodiscard]] double NearestSeen(const Point& p) const;

  [[nodiscard]] std::size_t size() const { return hits_.size(); }

 private:
  struct Grid {
    double x0 = 0, y0 = 0;  // the lower-left corner
    int nx = 0, ny = 0;
  };
  [[nodiscard]] int Index(int i, int j) const { return j * g_.nx + i; }
  [[nodiscard]] Point Centre(int i, int j) const;
  [[nodiscard]] int CellOf(const Point& p) const;  // the cell holding p, clamped to the grid
  void Stamp(const Point& hit);
  void StampBlock(const Point& p, double radius);
  void StampLinks(int k);  // the segments from hit k to its near neighbours
  [[nodiscard]] std::uint64_t Bucket(const Point& p) const;
  /// Calls f(k) for every point k in the 3 x 3 buckets around p (all within
  /// 2 r_ of p among them) until f returns true; returns whether one did.
  template <class F>
  bool ForNear(const Point& p, F&& f) const;
  void Regrow(const Point& p);
  /// Least-cost search from `from` to the cells meeting B(goal, reach);
  /// `open(k)` says which cells may be entered.
  template <class Open, class Cost>
  Way Search(const Point& from, const Point& goal, double reach, Open open, Cost cost);

  double r_, clearance_, h_, band_;
  Grid g_;
  std::vector<double> dist_;  // least distance centre - point, capped at band_
  std::vector<Point> hits_;
  std::vector<std::pair<Point, double>> blocks_;
  std::vector<char> blocked_;
  std::unordered_set<std::uint64_t> keys_;
  std::unordered_map<std::uint64_t, std::vector<int>> buckets_;  // side 2 r_
  bool have_box_ = false;
  double bx0_ = 0, by0_ = 0, bx1_ = 0, by1_ = 0;  // what must be covered
  // Search scratch.
  std::vector<float> cost_;
  std::vector<int> parent_;
  std::vector<std::uint32_t> stamp_;
  std::uint32_t epoch_ = 0;
};

}  // namespace mdle::planner
