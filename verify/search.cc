#include "verify/search.h"

#include <algorithm>
#include <limits>

namespace mdle::verify::internal {

IBox InitialBox(const InitialSet& set) {
  IBox b(set.center.size());
  for (std::size_t i = 0; i < b.size(); ++i) {
    const double h = i < set.half_widths.size() ? set.half_widths[i] : 0.0;
    if (h == 0.0) {
      b[i] = Interval(set.center[i]);
    } else {
      b[i] = Interval(NextDown(set.center[i] - h), NextUp(set.center[i] + h));
    }
  }
  return b;
}

geometry::Box XYBox(const IBox& b) {
  return geometry::Box{b[0].lo(), b[1].lo(), b[0].hi(), b[1].hi()};
}

double MarginLower(const geometry::Box& b, const geometry::Disk& d) {
  const Interval cx(d.center.x()), cy(d.center.y());
  const Interval ex = Max(Abs(Interval(b.xmin) - cx), Abs(Interval(b.xmax) - cx));
  const Interval ey = Max(Abs(Interval(b.ymin) - cy), Abs(Interval(b.ymax) - cy));
  const Interval m = Interval(d.radius) - Sqrt(Sqr(ex) + Sqr(ey));
  return m.lo();
}

bool BoxInDisk(const geometry::Box& b, const geometry::Disk& d) {
  if (!(std::isfinite(b.xmin) && std::isfinite(b.xmax) && std::isfinite(b.ymin) &&
        std::isfinite(b.ymax)))
    return false;
  if (MarginLower(b, d) > 0) return true;
  // The disk is convex: the box is in it iff its four corners are (exact).
  return geometry::PointInDisk({b.xmin, b.ymin}, d) && geometry::PointInDisk({b.xmax, b.ymin}, d) &&
         geometry::PointInDisk({b.xmin, b.ymax}, d) && geometry::PointInDisk({b.xmax, b.ymax}, d);
}

bool BoxOutsideUnion(const geometry::Box& b, const geometry::DiskUnion& u) {
  if (!(std::isfinite(b.xmin) && std::isfinite(b.xmax) && std::isfinite(b.ymin) &&
        std::isfinite(b.ymax)))
    return false;
  for (int i : u.Candidates(b)) {
    const auto& d = u.disks()[i];
    // Distance from the centre to the box's nearest point, outward.
    auto gap = [](double lo, double hi, double c) {
      if (c < lo) return Interval(lo) - Interval(c);
      if (c > hi) return Interval(c) - Interval(hi);
      return Interval(0.0);
    };
    const Interval gx = gap(b.xmin, b.xmax, d.center.x());
    const Interval gy = gap(b.ymin, b.ymax, d.center.y());
    if (!((Sqr(gx) + Sqr(gy)).lo() > Sqr(Interval(d.radius)).hi())) return false;
  }
  return true;
}

std::vector<double> Lows(const IBox& b) {
  std::vector<double> r(b.size());
  for (std::size_t i = 0; i < b.size(); ++i) r[i] = b[i].lo();
  return r;
}
std::vector<double> Highs(const IBox& b) {
  std::vector<double> r(b.size());
  for (std::size_t i = 0; i < b.size(); ++i) r[i] = b[i].hi();
  return r;
}
IBox FromBounds(const std::vector<double>& lo, const std::vector<double>& hi) {
  IBox b(lo.size());
  for (std::size_t i = 0; i < lo.size(); ++i) b[i] = Interval(lo[i], hi[i]);
  return b;
}

}  // namespace mdle::verify::internal
