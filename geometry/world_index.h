#pragma once
/// @file Internal: the uniform grid behind World's fast queries. Owns a copy
/// of the world's data so a World is a cheap shared handle.

#include <vector>

#include "geometry/world.h"

namespace mdle::geometry {

class WorldIndex {
 public:
  WorldIndex(const Box& bounds, std::vector<Obstacle> obstacles);

  [[nodiscard]] const Box& bounds() const { return bounds_; }
  [[nodiscard]] const std::vector<Obstacle>& obstacles() const { return obstacles_; }
  [[nodiscard]] RayHit Cast(const Point& o, const Point& dir, double max_range) const;
  [[nodiscard]] RayHit CastBruteForce(const Point& o, const Point& dir, double max_range) const;
  [[nodiscard]] double Clearance(const Point& p) const;
  /// Floating-point point-in-obstacle (closed for circles).
  [[nodiscard]] bool InsideObstacle(const Point& p, int* which) const;

 private:
  struct Item {
    int obstacle;
    bool circle;
    Point a, b;  // edge end points, or the circle's centre in a
    double r;
  };
  int CellX(double x) const;
  int CellY(double y) const;
  double ItemHit(const Item& item, const Point& o, const Point& d) const;

  Box bounds_;
  std::vector<Obstacle> obstacles_;
  std::vector<Box> boxes_;
  std::vector<Item> items_;
  double cell_ = 1.0;
  int nx_ = 1, ny_ = 1;
  std::vector<int> cell_start_, cell_items_;  // CSR: edges and circles per cell
  std::vector<int> poly_start_, cell_polys_;  // CSR: polygons whose box meets the cell
};

}  // namespace mdle::geometry
