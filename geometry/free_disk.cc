#include "geometry/free_disk.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace mdle::geometry {
namespace {

constexpr double kPi = std::numbers::pi;

// Largest s with |m + s u| < r, for |m| < r (m = c - centre).
double RayInDisk(const Point& m, const Point& u, double r) {
  const double b = m.dot(u);
  const double disc = b * b - m.squaredNorm() + r * r;
  return std::max(0.0, -b + std::sqrt(std::max(0.0, disc)));
}

}  // namespace

double PaperFreeRadius(const Scan& scan, double r_max) {
  double rho = r_max;
  for (const RayReading& r : scan.rays) rho = std::min(rho, r.range);
  return rho;
}

double SectorInDisk(const Point& c, double a, double b, const Disk& d) {
  const Point m = c - d.center;
  if (!(m.norm() < d.radius)) return 0.0;
  // For a fixed rho the sector's farthest point from d's centre is on the
  // arc: at an end, or in the direction of m when that lies in [a, b].
  double rho = std::min(RayInDisk(m, Point(std::cos(a), std::sin(a)), d.radius),
                        RayInDisk(m, Point(std::cos(b), std::sin(b)), d.radius));
  const double phi = std::atan2(m.y(), m.x());
  double k = std::remainder(phi - a, 2 * kPi);
  if (k < 0) k += 2 * kPi;
  if (k <= b - a) rho = std::min(rho, RayInDisk(m, Point(std::cos(phi), std::sin(phi)), d.radius));
  // Rounding: keep one part in 1e9 of the disk's scale away from its boundary.
  return std::max(0.0, rho - 1e-9 * (d.radius + m.norm()));
}

double SoundFreeRadius(const Scan& scan, const Point& c, double r_max, double w,
                       const std::vector<Disk>& memory) {
  struct Ray {
    double angle, range;
  };
  std::vector<Ray> rays;
  for (const RayReading& r : scan.rays) {
    double a = std::remainder(r.angle, 2 * kPi);
    if (a < 0) a += 2 * kPi;
    rays.push_back({a, std::min(r.range, r_max)});
  }
  std::sort(rays.begin(), rays.end(), [](const Ray& x, const Ray& y) { return x.angle < y.angle; });
  auto memory_bound = [&](double a, double b) {
    // Pieces of at most pi/2, each inside some memory disk.
    double bound = r_max;
    const int pieces = std::max(1, static_cast<int>(std::ceil((b - a) / (kPi / 2))));
    for (int k = 0; k < pieces; ++k) {
      const double lo = a + (b - a) * k / pieces, hi = a + (b - a) * (k + 1) / pieces;
      double best = 0;
      for (const Disk& d : memory) best = std::max(best, SectorInDisk(c, lo, hi, d));
      bound = std::min(bound, best);
    }
    return bound;
  };
  if (rays.empty()) return std::min(r_max, memory_bound(0, 2 * kPi));
  double rho = r_max;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const Ray& lo = rays[i];
    const Ray& hi = rays[(i + 1) % rays.size()];
    double gap = hi.angle - lo.angle;
    if (i + 1 == rays.size()) gap += 2 * kPi;
    double wedge = 0;
    if (gap < kPi && w > 0) {
      const double s = std::sin(0.5 * gap);
      const double q = s > 0 ? 0.5 * w / s : r_max + w;
      wedge = std::min({q, lo.range, hi.range}) - w;
      wedge = std::max(0.0, wedge * (1 - 1e-12));
    }
    if (gap <= 0) continue;  // two rays along one direction: no wedge between them
    const double here = std::max(wedge, memory_bound(lo.angle, lo.angle + gap));
    rho = std::min(rho, here);
  }
  return std::max(0.0, rho);
}

}  // namespace mdle::geometry
