#pragma once
/// @file A lower bound on the length of any collision-free path of a case's
/// robot (a disk of radius r) from the start to the goal disk.
///
/// Euclidean part: the exact shortest path in a free space F' that contains
/// the true free space F = {p : clearance(p) >= r}. F' is the complement of a
/// union of convex pieces, each inside an obstacle grown by r (the
/// configuration-space obstacle): the obstacle's triangles, a 2r-wide
/// rectangle along each polygon edge, a regular polygon *inscribed* in the
/// circle of radius r at each polygon vertex, and a regular polygon inscribed
/// in each grown circle; walls move in by r. Since F' ⊇ F, every path in F is
/// a path in F', so the shortest path in F' (a visibility graph over the
/// pieces' vertices, searched with A*) is no longer than the shortest in F.
/// Pieces are shrunk by a tiny epsilon before blocking a segment, which only
/// enlarges F'. Circumscribed polygons would shrink F' below F and break the
/// bound; they are never used.

#include <vector>

#include "geometry/types.h"
#include "geometry/world.h"

namespace mdle::peers {

/// A convex polygon, counter-clockwise.
struct ConvexPiece {
  std::vector<geometry::Point> vertices;
  geometry::Box box;
};

/// The lower bound and how it was found.
struct LowerBound {
  double euclidean = 0.0;     ///< shortest path in F' to the goal disk
  double reeds_shepp = 0.0;   ///< car only: obstacle-free Reeds-Shepp length to the goal disk
  double value = 0.0;         ///< max of the two
  bool goal_reachable = true; ///< false: no path in F' (so none in F)
  std::vector<geometry::Point> path;  ///< the F' shortest path to the goal centre
  int graph_nodes = 0;
};

/// The convex pieces of F's complement described in the file comment.
/// @param vertex_sides sides of the polygon inscribed at each polygon vertex
/// @param circle_sides sides of the polygon inscribed in each grown circle
[[nodiscard]] std::vector<ConvexPiece> InflatedPieces(const geometry::World& world,
                                                      double robot_radius, int vertex_sides = 24,
                                                      int circle_sides = 96);

/// Shortest path from `start` to `goal` avoiding the pieces' interiors and
/// staying in the box `free_box`; +inf when there is none. `path` receives
/// the vertices when not null.
[[nodiscard]] double ShortestPathAmongPieces(const std::vector<ConvexPiece>& pieces,
                                             const geometry::Box& free_box,
                                             const geometry::Point& start,
                                             const geometry::Point& goal,
                                             std::vector<geometry::Point>* path = nullptr,
                                             int* nodes = nullptr);

/// Squared-free distance from p to a convex piece (0 inside).
[[nodiscard]] double DistanceToPiece(const ConvexPiece& piece, const geometry::Point& p);

/// The case's lower bound (Euclidean, and for the car the Reeds-Shepp term).
[[nodiscard]] LowerBound ComputeLowerBound(const geometry::Case& c);

/// Car only: a lower bound on the obstacle-free Reeds-Shepp length from the
/// start pose to any pose whose position lies in the goal disk, turning radius
/// rho. Sampled over the goal circle and headings, less the largest
/// Reeds-Shepp distance from a pose to its nearest sample (see PEERS.md).
[[nodiscard]] double ReedsSheppFreeBound(const geometry::Pose& start, const geometry::Goal& goal,
                                         double rho);

}  // namespace mdle::peers
