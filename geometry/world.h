#pragma once
/// @file Worlds (bounds as walls, polygon and circle obstacles), robots and
/// cases (`mdle-case/1`), with exact and fast queries against the world.
///
/// Exact queries (the `Exact*` functions) take doubles as exact rationals and
/// decide with CGAL: filtered predicates, and for distances an interval filter
/// over every operand (point, radius and the obstacle's own coordinates, so
/// no magnitude escapes its error bound) with a Gmpq fallback; fast queries (`Clearance`,
/// `RayCast`) are floating point over a uniform grid of obstacle edges and
/// circles, built once with the World.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "automata/error.h"
#include "geometry/robot.h"
#include "geometry/types.h"

namespace mdle::geometry {

/// An obstacle: a simple polygon (any orientation, stored as given) or a
/// closed disk. Obstacles are closed sets.
struct Obstacle {
  enum class Kind { kPolygon, kCircle };
  Kind kind = Kind::kPolygon;
  std::vector<Point> polygon;  ///< kPolygon: vertices, >= 3, not repeated
  Disk circle;                 ///< kCircle
  [[nodiscard]] Box BoundingBox() const;
  static Obstacle MakePolygon(std::vector<Point> vertices);
  static Obstacle MakeCircle(const Point& center, double radius);
};

class WorldIndex;  // the grid behind the fast queries (world_index.cc)

/// Bounds (walls) and obstacles. Immutable once built; cheap to copy.
class World {
 public:
  World();
  /// Validates (see ValidateWorld) and builds the index.
  /// @throws mdle::InputError naming `where` + the field (`obstacles[3].polygon`)
  World(const Box& bounds, std::vector<Obstacle> obstacles, const SourceLocation& where = {});

  [[nodiscard]] const Box& bounds() const;
  [[nodiscard]] const std::vector<Obstacle>& obstacles() const;
  [[nodiscard]] const WorldIndex& index() const { return *index_; }

 private:
  std::shared_ptr<const WorldIndex> index_;
};

/// An `mdle-case/1`: a world and a task.
struct Case {
  std::string format = "mdle-case/1";
  std::string name;
  World world;
  Robot robot;
  Pose start;
  Goal goal;
  nlohmann::json planner = nlohmann::json::object();  ///< kept verbatim
  double lambda = 0.1;                                ///< planner.lambda, seconds
  double max_time = 600.0;                            ///< planner.max_time, seconds
  std::optional<std::string> optimiser;               ///< planner.optimiser
  nlohmann::json extra = nlohmann::json::object();    ///< always empty: unknown keys are errors
  /// world.min_obstacle_width (m), 0 when not declared; see Task.
  double min_obstacle_width = 0.0;
};

/// The case without its world (what the planner is given).
[[nodiscard]] Task TaskOf(const Case& c);

/// Reads and validates a case file.
/// @throws mdle::InputError: malformed JSON (file:line:column) or any
/// validation failure (file: field path: message)
[[nodiscard]] Case LoadCase(const std::string& path);
/// Validates a parsed case; `file` goes into error locations.
/// @throws mdle::InputError
[[nodiscard]] Case ParseCase(const nlohmann::json& j, const std::string& file = "");
/// The case with every default written out; ParseCase(ToJson(c)) == c.
[[nodiscard]] nlohmann::json ToJson(const Case& c);
[[nodiscard]] nlohmann::json ToJson(const World& w);
[[nodiscard]] nlohmann::json ToJson(const Robot& r);
/// Parses a JSON text; a syntax error throws InputError at file:line:column.
[[nodiscard]] nlohmann::json ParseJsonText(const std::string& text, const std::string& file);
/// Reads a whole file. @throws mdle::InputError if it cannot be read
[[nodiscard]] std::string ReadTextFile(const std::string& path);

/// Checks bounds (x1 > x0, y1 > y0, finite) and every obstacle (polygon: >= 3
/// vertices, finite, no repeated vertex, non-zero area, simple; circle:
/// finite centre, positive finite radius).
/// @throws mdle::InputError at `where` + `bounds` / `obstacles[i].polygon` / ...
void ValidateWorld(const Box& bounds, const std::vector<Obstacle>& obstacles,
                   const SourceLocation& where);
/// Why a polygon is not simple ("self-intersecting at vertex 2", "repeated
/// vertex 3", "zero area"), or nullopt when it is. Exact.
[[nodiscard]] std::optional<std::string> PolygonDefect(const std::vector<Point>& vertices);

// ---- exact queries (CGAL; doubles as exact rationals) ----

/// Index of the first closed obstacle containing p, or nullopt.
[[nodiscard]] std::optional<int> ExactObstacleAt(const World& w, const Point& p);
/// p lies strictly inside the bounds.
[[nodiscard]] bool ExactInsideBounds(const World& w, const Point& p);
/// The closed segment [a, b] meets an obstacle or a wall.
[[nodiscard]] bool ExactSegmentHitsObstacle(const World& w, const Point& a, const Point& b);
/// sign(clearance(p) - r) in {-1, 0, 1}, clearance = distance from p to the
/// nearest obstacle or wall (0 inside an obstacle or outside the walls).
/// A NaN r gives -1 (never "free"); a non-finite p is outside the walls.
[[nodiscard]] int ExactCompareClearance(const World& w, const Point& p, double r);
/// The open disk B(center, radius) meets no obstacle and lies inside the walls.
[[nodiscard]] bool ExactDiskIsFree(const World& w, const Point& center, double radius);
/// The largest double r <= hint with ExactDiskIsFree(w, center, r); 0 if
/// center is not in free space.
[[nodiscard]] double ExactFreeRadius(const World& w, const Point& center, double hint);

// ---- fast floating-point queries (grid index) ----

/// Distance from p to the nearest obstacle or wall; 0 inside an obstacle or
/// outside the walls.
[[nodiscard]] double Clearance(const World& w, const Point& p);

/// What a ray met.
struct RayHit {
  double distance = 0.0;  ///< along the unit direction; max_range when nothing was hit
  bool hit = false;       ///< something within max_range
  int obstacle = -1;      ///< index of the obstacle hit; -1 for a wall or nothing
  Point point = Point::Zero();  ///< origin + distance * direction
};
/// First obstacle or wall point along origin + t d, 0 <= t <= max_range
/// (d normalised here). An origin inside an obstacle or outside the walls
/// gives distance 0.
[[nodiscard]] RayHit RayCast(const World& w, const Point& origin, const Point& direction,
                             double max_range);
/// The same by testing every obstacle: the benchmark's baseline.
[[nodiscard]] RayHit RayCastBruteForce(const World& w, const Point& origin,
                                       const Point& direction, double max_range);


// ---- world.min_obstacle_width ----

/// Why obstacle `o` does not honour the width w ("vertex 2 (1.5, 2) lies
/// 0.41 m from the centre of every disk of diameter 0.3 inside it, ..."), or
/// nullopt when it does: every point p of o lies on a segment [q, p] inside o
/// with |p - q| <= w where the closed disk B(q, w/2) lies inside o. Circles:
/// radius >= w/2, exactly. Polygons, in floating point with a margin of 1e-9
/// of the obstacle's size against the obstacle: K = the centres q of disks
/// B(q, w/2) within the half-planes of all edges (so inside the polygon's
/// kernel); the polygon honours w when K is non-empty and every vertex lies
/// within w of K (exact for convex polygons). A non-convex polygon that fails
/// this is cut at a reflex vertex along an edge's extension and each piece
/// must honour w on its own: sufficient, not necessary, so a few valid
/// non-convex shapes are rejected. (The bounds walls honour any width.)
[[nodiscard]] std::optional<std::string> WidthDefect(const Obstacle& o, double w);
/// Checks every obstacle of w against min_obstacle_width (> 0).
/// @throws mdle::InputError at `where` + `obstacles[i]`: "narrower than
/// world.min_obstacle_width 0.3: ..." (the WidthDefect)
void ValidateMinObstacleWidth(const World& w, double min_obstacle_width, const SourceLocation& where);

}  // namespace mdle::geometry
