#pragma once
/// @file SVG pictures of worlds, disks, trajectories and sensor rays, for the
/// CLI (`mdle sense --svg`, `mdle exec --svg`) and the planner and certifier.
///
/// Usage: `SvgPicture pic(world.bounds()); pic.SetTitle("...");
/// pic.AddWorld(world); pic.AddDisks(disks); pic.AddTrajectory(points, "plan");
/// pic.AddMarker(start, MarkerKind::kStart, "start"); pic.Save("out.svg");`
/// Layers are drawn bottom to top whatever the call order: disks, boxes and
/// polygons, obstacles and walls, trajectories, rays, markers; then the
/// legend (one entry per distinct label), the scale bar and the title. World
/// coordinates (y up) map to the picture with a uniform scale and a margin.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "geometry/sensors.h"
#include "geometry/types.h"
#include "geometry/world.h"

namespace mdle::geometry {

enum class MarkerKind { kStart, kGoal, kPoint, kCross };

class SvgPicture {
 public:
  /// @param view the world region shown (usually world.bounds())
  /// @param width_px the picture's width in pixels; the height follows the aspect ratio
  explicit SvgPicture(const Box& view, double width_px = 720);

  void SetTitle(const std::string& title) { title_ = title; }
  /// Walls (the bounds) and obstacles filled grey.
  void AddWorld(const World& w);
  /// Light translucent disks with outlines; `colour` is any SVG colour.
  void AddDisks(const std::vector<Disk>& disks, const std::string& label = "free disks",
                const std::string& colour = "#7fb3e0");
  /// Segments between linked disk centres (the intersection graph).
  void AddLinks(const std::vector<Disk>& disks, const std::vector<std::pair<int, int>>& links,
                const std::string& label = "links", const std::string& colour = "#9aa9b8");
  /// A polyline; an empty colour picks the next of a palette.
  void AddTrajectory(const std::vector<Point>& points, const std::string& label,
                     const std::string& colour = "", double width_px = 2.0, bool dashed = false);
  /// The scan's rays from the pose: hits solid with a dot, misses dotted.
  void AddRays(const Scan& scan, const Pose& pose, const std::string& label = "sensor rays");
  /// The robot's footprint and heading.
  void AddRobot(const Pose& pose, double radius, const std::string& label = "robot");
  /// Outlined boxes (e.g. the certifier's enclosures).
  void AddBoxes(const std::vector<Box>& boxes, const std::string& label,
                const std::string& colour = "#e08a3c");
  /// An outlined closed polygon.
  void AddPolygon(const std::vector<Point>& polygon, const std::string& label,
                  const std::string& colour = "#b05fc4");
  /// A marker: start (green disc, optional heading arrow), goal (red ring of
  /// radius `size`, world units), point (dot), cross (a witness).
  void AddMarker(const Point& p, MarkerKind kind, const std::string& label,
                 std::optional<double> heading = std::nullopt, double size = 0.0,
                 const std::string& colour = "");
  /// Free text at a world point.
  void AddText(const Point& p, const std::string& text, double size_px = 12);

  [[nodiscard]] std::string ToString() const;
  /// @throws mdle::InputError if the file cannot be written
  void Save(const std::string& path) const;

 private:
  enum Layer { kDisks, kAreas, kObstacles, kPaths, kRays, kMarkers, kText, kLayers };
  struct LegendEntry {
    std::string label, colour, kind;  // kind: "fill", "line", "dot", "dash"
  };
  [[nodiscard]] double X(double x) const;
  [[nodiscard]] double Y(double y) const;
  [[nodiscard]] double L(double len) const { return len * scale_; }
  void Legend(const std::string& label, const std::string& colour, const std::string& kind);

  Box view_;
  double scale_ = 1, margin_ = 40, width_ = 0, height_ = 0;
  std::string title_;
  std::string layers_[kLayers];
  std::vector<LegendEntry> legend_;
  int palette_next_ = 0;
};

}  // namespace mdle::geometry
