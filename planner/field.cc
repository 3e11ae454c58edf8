#include "planner/field.h"

#include <algorithm>
#include <cmath>

namespace mdle::planner {

Forces ForcesAt(const Point& p, std::span<const Charge> obstacles, const Point& goal,
                const FieldWeights& w) {
  Forces f;
  for (const Charge& c : obstacles) {
    const Point d = p - c.at;
    const double r2 = d.squaredNorm();
    if (r2 <= 1e-18) continue;  // a charge at the robot exerts no defined force
    f.repulsive += w.robot * c.q * d / (r2 * std::sqrt(r2));
  }
  const Point to_goal = goal - p;
  const double dist = to_goal.norm();
  if (dist > 1e-12) {
    // |fa| = q_r |q_g| min(d, d_sat): the goal charge grows with distance.
    f.attractive = w.robot * w.goal * std::min(dist, w.goal_saturation) * to_goal / dist;
  }
  return f;
}

double SpeedBound(const Forces& f, double v_max, double k) {
  const double g = (f.attractive.norm() + f.repulsive.norm()) / k;
  return std::min(v_max, g);
}

ControlPoint FindControlPoint(const Point& center, double radius,
                              std::span<const Charge> obstacles, const Point& goal,
                              const FieldWeights& w, ControlPointMode mode, int steps) {
  ControlPoint cp;
  const Point to_goal = goal - center;
  const Point goal_dir = to_goal.norm() > 1e-12 ? Point(to_goal.normalized()) : Point(1.0, 0.0);
  auto direction_at = [&](const Point& p) -> Point {
    const Point r = ForcesAt(p, obstacles, goal, w).resultant();
    const double n = r.norm();
    return n > 1e-12 ? Point(r / n) : goal_dir;
  };
  cp.direction = direction_at(center);
  if (to_goal.norm() <= radius) {
    cp.point = goal;
    cp.goal_inside = true;
    return cp;
  }
  if (mode == ControlPointMode::kRay) {
    cp.point = center + radius * cp.direction;
    return cp;
  }
  // Follow dp/ds = F(p) / |F(p)| (midpoint rule) until |p - C| reaches radius.
  const double h = radius / std::max(steps, 1);
  Point p = center;
  for (int i = 0; i < 4 * std::max(steps, 1); ++i) {
    const Point mid = p + 0.5 * h * direction_at(p);
    const Point next = p + h * direction_at(mid);
    if ((next - center).norm() >= radius) {
      // Cut the last step with the circle: |p + s (next - p) - C| = radius.
      const Point d = next - p, o = p - center;
      const double a = d.squaredNorm(), b = 2.0 * o.dot(d), c = o.squaredNorm() - radius * radius;
      const double s = (-b + std::sqrt(std::max(0.0, b * b - 4.0 * a * c))) / (2.0 * a);
      cp.point = p + std::clamp(s, 0.0, 1.0) * d;
      return cp;
    }
    p = next;
  }
  // The field line turned back inside the disk (near a local minimum): take
  // the direction from the centre to where it ended, or the resultant's.
  const Point q = p - center;
  const Point dir = q.norm() > 1e-9 ? Point(q.normalized()) : cp.direction;
  cp.point = center + radius * dir;
  return cp;
}

}  // namespace mdle::planner
