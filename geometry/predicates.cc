// Exact disk-union predicates. Chosen method (see predicates.h): coverage of
// a curve by closed disks decided at the curve's boundary crossings, whose
// coordinates live in Q(sqrt(D)); every sign is of the form u + v sqrt(D) and
// is decided without square roots. Each predicate is one template run first
// over CGAL::Interval_nt (filter; throws when a sign is uncertain) and, only
// then, over CGAL::Gmpq (exact).

#include "geometry/predicates.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "automata/error.h"
#include "geometry/grid.h"
#include "geometry/kernel.h"

namespace mdle::geometry {
namespace {

using kernel::I;
using kernel::Q;

// Sign of a number; for intervals, throws CGAL::Uncertain_conversion_exception
// when the interval contains 0 and is not [0, 0].
template <class NT>
int Sg(const NT& x) {
  if (x < NT(0)) return -1;
  if (x > NT(0)) return 1;
  return 0;
}

// u + v sqrt(D), D >= 0 fixed by the context.
template <class NT>
struct Ext {
  NT u, v;
};

template <class NT>
Ext<NT> operator+(const Ext<NT>& a, const Ext<NT>& b) { return {a.u + b.u, a.v + b.v}; }
template <class NT>
Ext<NT> operator-(const Ext<NT>& a, const Ext<NT>& b) { return {a.u - b.u, a.v - b.v}; }

// Product in Q(sqrt(D)).
template <class NT>
Ext<NT> Mul(const Ext<NT>& a, const Ext<NT>& b, const NT& D) {
  return {a.u * b.u + a.v * b.v * D, a.u * b.v + a.v * b.u};
}

// sign(u + v sqrt(D)) exactly (for exact NT): compare u^2 with v^2 D when the
// signs of u and v differ.
template <class NT>
int SignOf(const Ext<NT>& x, const NT& D) {
  const int sv = Sg(x.v) * Sg(D);
  // |v| sqrt(D) > |u| decides the sign as v's, even where u is too near 0
  // for intervals to give its sign (t = 1 exactly: a segment ending at a
  // disk's centre); where this cannot be told, the cases below decide.
  if (sv != 0 && CGAL::certainly(x.v * x.v * D - x.u * x.u > NT(0))) return sv;
  const int su = Sg(x.u);
  if (sv == 0) return su;
  if (su == 0 || su == sv) return sv;
  return su * Sg(x.u * x.u - x.v * x.v * D);
}

template <class NT>
struct P2 {
  Ext<NT> x, y;
};

template <class NT>
struct DiskT {
  NT cx, cy, r;
};

template <class NT>
DiskT<NT> Conv(const Disk& d) {
  return {NT(d.center.x()), NT(d.center.y()), NT(d.radius)};
}

// |P - c|^2 - r^2 in Q(sqrt(D)).
template <class NT>
Ext<NT> Power(const P2<NT>& p, const DiskT<NT>& d, const NT& D) {
  const Ext<NT> dx = p.x - Ext<NT>{d.cx, NT(0)};
  const Ext<NT> dy = p.y - Ext<NT>{d.cy, NT(0)};
  Ext<NT> s = Mul(dx, dx, D) + Mul(dy, dy, D);
  s.u = s.u - d.r * d.r;
  return s;
}

// Some disk contains a forward neighbourhood of P along the tangent t:
// P in the open disk, or on its circle with t pointing strictly inward.
template <class NT>
bool CoveredForward(const P2<NT>& p, const P2<NT>& t, const NT& D,
                    const std::vector<DiskT<NT>>& disks, const DiskT<NT>* skip) {
  for (const DiskT<NT>& d : disks) {
    if (&d == skip) continue;
    const int s = SignOf(Power(p, d, D), D);
    if (s < 0) return true;
    if (s == 0) {
      const Ext<NT> h = Mul(t.x, Ext<NT>{d.cx, NT(0)} - p.x, D) +
                        Mul(t.y, Ext<NT>{d.cy, NT(0)} - p.y, D);
      if (SignOf(h, D) > 0) return true;
    }
  }
  return false;
}

template <class NT>
bool PointCovered(const NT& px, const NT& py, const std::vector<DiskT<NT>>& disks) {
  for (const DiskT<NT>& d : disks) {
    const NT dx = px - d.cx, dy = py - d.cy;
    if (Sg(dx * dx + dy * dy - d.r * d.r) <= 0) return true;
  }
  return false;
}

template <class NT>
bool SegmentCovered(const Point& a, const Point& b, const std::vector<DiskT<NT>>& disks) {
  const NT ax(a.x()), ay(a.y()), ex = NT(b.x()) - ax, ey = NT(b.y()) - ay;
  if (!PointCovered(ax, ay, disks)) return false;
  if (a == b) return true;
  const NT A = ex * ex + ey * ey;
  const P2<NT> tangent{{ex, NT(0)}, {ey, NT(0)}};
  for (const DiskT<NT>& k : disks) {
    const NT fx = ax - k.cx, fy = ay - k.cy;
    const NT B = ex * fx + ey * fy;
    const NT C = fx * fx + fy * fy - k.r * k.r;
    const NT D = B * B - A * C;
    if (Sg(D) < 0) continue;
    {
      // t = (-B + sqrt(D)) / A, where the line leaves disk k (the other
      // root, where it enters, is covered forward by disk k itself)
      const Ext<NT> t{-B / A, NT(1) / A};
      if (SignOf(t, D) < 0) continue;
      if (SignOf(Ext<NT>{t.u - NT(1), t.v}, D) >= 0) continue;
      const P2<NT> p{{ax + t.u * ex, t.v * ex}, {ay + t.u * ey, t.v * ey}};
      if (!CoveredForward(p, tangent, D, disks, &k)) return false;
    }
  }
  return true;
}

// Position class of w relative to `from` measured counter-clockwise:
// 0 same direction, 1 left half-plane, 2 opposite, 3 right half-plane.
template <class NT>
int AngleClass(const NT& fx, const NT& fy, const Ext<NT>& wx, const Ext<NT>& wy, const NT& D) {
  const int cr = SignOf(Ext<NT>{fx * wy.u - fy * wx.u, fx * wy.v - fy * wx.v}, D);
  if (cr > 0) return 1;
  if (cr < 0) return 3;
  const int dt = SignOf(Ext<NT>{fx * wx.u + fy * wy.u, fx * wx.v + fy * wy.v}, D);
  return dt > 0 ? 0 : 2;
}

// w lies in the half-open ccw range [from, to).
template <class NT>
bool InRange(const NT& fx, const NT& fy, const NT& tx, const NT& ty, const Ext<NT>& wx,
             const Ext<NT>& wy, const NT& D) {
  const NT zero(0);
  const int cw = AngleClass(fx, fy, wx, wy, D);
  const int ct = AngleClass(fx, fy, Ext<NT>{tx, zero}, Ext<NT>{ty, zero}, zero);
  if (ct == 0) return false;
  if (cw != ct) return cw < ct;
  if (cw == 0 || cw == 2) return false;
  // same open half-plane: w before `to` iff cross(w, to) > 0
  return SignOf(Ext<NT>{wx.u * ty - wy.u * tx, wx.v * ty - wy.v * tx}, D) > 0;
}

template <class NT>
bool ArcCovered(const Arc& arc_in, const std::vector<DiskT<NT>>& disks) {
  Arc arc = arc_in;
  if (!arc.ccw) std::swap(arc.from, arc.to);
  const NT cx(arc.center.x()), cy(arc.center.y()), R(arc.radius);
  const NT zero(0);
  // Whole circle inside one disk.
  for (const DiskT<NT>& d : disks) {
    const NT dx = d.cx - cx, dy = d.cy - cy, gap = d.r - R;
    if (Sg(gap) >= 0 && Sg(dx * dx + dy * dy - gap * gap) <= 0) return true;
  }
  NT fx(arc.from.x()), fy(arc.from.y());
  const NT tx(arc.to.x()), ty(arc.to.y());
  if (arc.full) {
    fx = NT(1);
    fy = NT(0);
  }
  // Start point c + R from / |from|, in Q(sqrt(N)), N = |from|^2.
  const NT N = fx * fx + fy * fy;
  const P2<NT> start{{cx, R * fx / N}, {cy, R * fy / N}};
  bool start_in = false;
  for (const DiskT<NT>& d : disks) start_in = start_in || SignOf(Power(start, d, N), N) <= 0;
  if (!start_in) return false;
  for (const DiskT<NT>& k : disks) {
    const NT dx = k.cx - cx, dy = k.cy - cy;
    const NT L = dx * dx + dy * dy;
    if (Sg(L) == 0) continue;  // concentric: no crossing (full cover handled above)
    const NT a = (L + R * R - k.r * k.r) / NT(2);
    const NT D = R * R * L - a * a;
    if (Sg(D) < 0) continue;
    {
      // P - c = (a d + s sqrt(D) perp(d)) / L; moving ccw, the tangent at P
      // has t.(c_k - P) = -s sqrt(D): s = -1 enters disk k (covered by k
      // itself), s = +1 leaves it and must be covered by another disk
      const int s = 1;
      const Ext<NT> wx{a * dx / L, NT(-s) * dy / L};
      const Ext<NT> wy{a * dy / L, NT(s) * dx / L};
      if (!arc.full && !InRange(fx, fy, tx, ty, wx, wy, D)) continue;
      const P2<NT> p{{cx + wx.u, wx.v}, {cy + wy.u, wy.v}};
      const P2<NT> tangent{{zero - wy.u, zero - wy.v}, wx};  // ccw: perp(P - c)
      if (!CoveredForward(p, tangent, D, disks, &k)) return false;
    }
  }
  return true;
}

// Runs `f.template operator()<NT>()` over intervals, then exactly if undecided.
template <class F>
auto Filtered(F f) {
  {
    CGAL::Protect_FPU_rounding<true> guard;
    try {
      return f(I());
    } catch (const CGAL::Uncertain_conversion_exception&) {
    }
  }
  return f(Q());
}

template <class NT>
std::vector<DiskT<NT>> ConvAll(const std::vector<Disk>& all, const std::vector<int>& ids) {
  std::vector<DiskT<NT>> out;
  out.reserve(ids.size());
  for (int i : ids) out.push_back(Conv<NT>(all[i]));
  return out;
}

Box ArcBox(const Arc& arc) {
  const double R = arc.radius;
  Box b{arc.center.x() - R, arc.center.y() - R, arc.center.x() + R, arc.center.y() + R};
  if (!arc.full) {
    // End points plus every axis extreme the arc passes, padded for rounding.
    const Point s = arc.StartPoint(), e = arc.EndPoint();
    Box t{std::min(s.x(), e.x()), std::min(s.y(), e.y()), std::max(s.x(), e.x()),
          std::max(s.y(), e.y())};
    double a0 = std::atan2(arc.from.y(), arc.from.x());
    double a1 = std::atan2(arc.to.y(), arc.to.x());
    if (!arc.ccw) std::swap(a0, a1);
    double sweep = a1 - a0;
    while (sweep < 0) sweep += 2 * M_PI;
    for (int q = 0; q < 4; ++q) {
      double phi = q * M_PI / 2 - a0;
      while (phi < 0) phi += 2 * M_PI;
      while (phi >= 2 * M_PI) phi -= 2 * M_PI;
      if (phi <= sweep + 1e-9) {
        const Point x = arc.center + R * Point(std::cos(q * M_PI / 2), std::sin(q * M_PI / 2));
        t = {std::min(t.xmin, x.x()), std::min(t.ymin, x.y()), std::max(t.xmax, x.x()),
             std::max(t.ymax, x.y())};
      }
    }
    b = {std::max(b.xmin, t.xmin), std::max(b.ymin, t.ymin), std::min(b.xmax, t.xmax),
         std::min(b.ymax, t.ymax)};
  }
  const double pad = 1e-9 * (1.0 + std::abs(arc.center.x()) + std::abs(arc.center.y()) + R);
  return {b.xmin - pad, b.ymin - pad, b.xmax + pad, b.ymax + pad};
}

Box SegmentBox(const Point& a, const Point& b) {
  const double pad = 1e-9 * (1.0 + a.cwiseAbs().maxCoeff() + b.cwiseAbs().maxCoeff());
  return {std::min(a.x(), b.x()) - pad, std::min(a.y(), b.y()) - pad,
          std::max(a.x(), b.x()) + pad, std::max(a.y(), b.y()) + pad};
}

bool Finite(const Point& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }
bool Finite(const Disk& d) { return Finite(d.center) && std::isfinite(d.radius); }
bool Finite(const Box& b) {
  return std::isfinite(b.xmin) && std::isfinite(b.ymin) && std::isfinite(b.xmax) &&
         std::isfinite(b.ymax);
}

// A double in [lo, hi] near the middle, without overflow (lo + hi may
// overflow; 0.5 lo + 0.5 hi may round out of range when subnormal).
double Mid(double lo, double hi) { return std::clamp(0.5 * lo + 0.5 * hi, lo, hi); }

template <class NT>
bool CornersIn(const Box& b, const DiskT<NT>& d) {
  const std::vector<DiskT<NT>> one{d};
  for (double x : {b.xmin, b.xmax})
    for (double y : {b.ymin, b.ymax})
      if (!PointCovered(NT(x), NT(y), one)) return false;
  return true;
}

}  // namespace

Arc Arc::FromAngles(const Point& center, double radius, double start, double sweep,
                    double widen) {
  Arc a;
  a.center = center;
  a.radius = radius;
  if (std::abs(sweep) + 2 * widen >= 2 * M_PI) {
    a.full = true;
    return a;
  }
  const double sgn = sweep >= 0 ? 1.0 : -1.0;
  const double a0 = start - sgn * widen, a1 = start + sweep + sgn * widen;
  a.from = {std::cos(a0), std::sin(a0)};
  a.to = {std::cos(a1), std::sin(a1)};
  a.ccw = sweep >= 0;
  return a;
}

Point Arc::StartPoint() const {
  if (full) return center + Point(radius, 0);
  return center + radius * from.normalized();
}
Point Arc::EndPoint() const {
  if (full) return center + Point(radius, 0);
  return center + radius * to.normalized();
}

std::string_view to_string(BoxStatus s) {
  switch (s) {
    case BoxStatus::kInside: return "inside";
    case BoxStatus::kOutside: return "outside";
    case BoxStatus::kUnknown: return "unknown";
  }
  return "unknown";
}

// Non-finite operands prove nothing: every predicate below answers false
// (not contained, not intersecting) rather than reach Gmpq with NaN or inf.
bool PointInDisk(const Point& p, const Disk& d) {
  if (!Finite(p) || !Finite(d)) return false;
  return Filtered([&](auto nt) {
    using NT = decltype(nt);
    return PointCovered(NT(p.x()), NT(p.y()), std::vector<DiskT<NT>>{Conv<NT>(d)});
  });
}

bool DiskInDisk(const Disk& a, const Disk& b) {
  if (!Finite(a) || !Finite(b)) return false;
  return Filtered([&](auto nt) {
    using NT = decltype(nt);
    const NT dx = NT(a.center.x()) - NT(b.center.x()), dy = NT(a.center.y()) - NT(b.center.y());
    const NT gap = NT(b.radius) - NT(a.radius);
    return Sg(gap) >= 0 && Sg(dx * dx + dy * dy - gap * gap) <= 0;
  });
}

bool DisksIntersect(const Disk& a, const Disk& b) {
  if (!Finite(a) || !Finite(b)) return false;
  return Filtered([&](auto nt) {
    using NT = decltype(nt);
    const NT dx = NT(a.center.x()) - NT(b.center.x()), dy = NT(a.center.y()) - NT(b.center.y());
    const NT s = NT(a.radius) + NT(b.radius);
    return Sg(dx * dx + dy * dy - s * s) <= 0;
  });
}

bool DisksOverlap(const Disk& a, const Disk& b) {
  if (!Finite(a) || !Finite(b)) return false;
  return Filtered([&](auto nt) {
    using NT = decltype(nt);
    const NT dx = NT(a.center.x()) - NT(b.center.x()), dy = NT(a.center.y()) - NT(b.center.y());
    const NT s = NT(a.radius) + NT(b.radius);
    return Sg(dx * dx + dy * dy - s * s) < 0;
  });
}

DiskUnion::DiskUnion(std::vector<Disk> disks) : disks_(std::move(disks)) {
  if (disks_.empty()) return;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  bounds_ = {kInf, kInf, -kInf, -kInf};
  double sum_r = 0;
  for (size_t i = 0; i < disks_.size(); ++i) {
    const Disk& d = disks_[i];
    const SourceLocation at{"", 0, 0, "disks[" + std::to_string(i) + "]"};
    MDLE_THROW_UNLESS(std::isfinite(d.center.x()) && std::isfinite(d.center.y()),
                      at.Field("center"), "must be finite");
    MDLE_THROW_UNLESS(std::isfinite(d.radius) && d.radius > 0, at.Field("radius"),
                      "must be positive and finite");
    bounds_ = {std::min(bounds_.xmin, d.center.x() - d.radius),
               std::min(bounds_.ymin, d.center.y() - d.radius),
               std::max(bounds_.xmax, d.center.x() + d.radius),
               std::max(bounds_.ymax, d.center.y() + d.radius)};
    sum_r += d.radius;
  }
  const double n = static_cast<double>(disks_.size());
  cell_ = std::max({std::sqrt(bounds_.width() * bounds_.height() / n), sum_r / n,
                    std::max(bounds_.width(), bounds_.height()) / 1024.0});
  nx_ = internal::CellCount(bounds_.width() / cell_, 1024);
  ny_ = internal::CellCount(bounds_.height() / cell_, 1024);
  std::vector<std::vector<int>> cells(static_cast<size_t>(nx_) * ny_);
  auto cx = [&](double x) {
    return internal::ClampedCell((x - bounds_.xmin) / cell_, nx_);
  };
  auto cy = [&](double y) {
    return internal::ClampedCell((y - bounds_.ymin) / cell_, ny_);
  };
  for (size_t i = 0; i < disks_.size(); ++i) {
    const Disk& d = disks_[i];
    for (int y = cy(d.center.y() - d.radius); y <= cy(d.center.y() + d.radius); ++y)
      for (int x = cx(d.center.x() - d.radius); x <= cx(d.center.x() + d.radius); ++x)
        cells[static_cast<size_t>(y) * nx_ + x].push_back(static_cast<int>(i));
  }
  cell_start_.assign(cells.size() + 1, 0);
  for (size_t c = 0; c < cells.size(); ++c) {
    cell_start_[c + 1] = cell_start_[c] + static_cast<int>(cells[c].size());
    items_.insert(items_.end(), cells[c].begin(), cells[c].end());
  }
}

void DiskUnion::Candidates(const Box& box, std::vector<int>& out) const {
  out.clear();
  if (disks_.empty() || box.xmax < bounds_.xmin || box.xmin > bounds_.xmax ||
      box.ymax < bounds_.ymin || box.ymin > bounds_.ymax)
    return;
  auto cx = [&](double x) {
    return internal::ClampedCell((x - bounds_.xmin) / cell_, nx_);
  };
  auto cy = [&](double y) {
    return internal::ClampedCell((y - bounds_.ymin) / cell_, ny_);
  };
  const int x0 = cx(box.xmin), x1 = cx(box.xmax), y0 = cy(box.ymin), y1 = cy(box.ymax);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const int c = y * nx_ + x;
      for (int k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
        const Disk& d = disks_[items_[k]];
        if (d.center.x() + d.radius < box.xmin || d.center.x() - d.radius > box.xmax ||
            d.center.y() + d.radius < box.ymin || d.center.y() - d.radius > box.ymax)
          continue;
        out.push_back(items_[k]);
      }
    }
  if (x0 != x1 || y0 != y1) {
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  }
}

std::vector<int> DiskUnion::Candidates(const Box& box) const {
  std::vector<int> out;
  Candidates(box, out);
  std::sort(out.begin(), out.end());
  return out;
}

bool DiskUnion::Contains(const Point& p) const {
  if (!Finite(p)) return false;
  std::vector<int> ids;
  Candidates(Box{p.x(), p.y(), p.x(), p.y()}, ids);
  for (int i : ids)
    if (PointInDisk(p, disks_[i])) return true;
  return false;
}

bool DiskUnion::ContainsSegment(const Point& a, const Point& b) const {
  if (!Finite(a) || !Finite(b)) return false;
  std::vector<int> ids;
  Candidates(SegmentBox(a, b), ids);
  if (ids.empty()) return false;
  // Quick accept: both end points in one disk (disks are convex).
  {
    CGAL::Protect_FPU_rounding<true> guard;
    for (int i : ids) {
      const DiskT<I> d = Conv<I>(disks_[i]);
      auto in = [&](const Point& p) {
        const I dx = I(p.x()) - d.cx, dy = I(p.y()) - d.cy;
        return CGAL::certainly(dx * dx + dy * dy <= d.r * d.r);
      };
      if (in(a) && in(b)) return true;
    }
  }
  return Filtered([&](auto nt) {
    using NT = decltype(nt);
    return SegmentCovered(a, b, ConvAll<NT>(disks_, ids));
  });
}

std::optional<bool> DiskUnion::ContainsSegmentIfCertain(const Point& a, const Point& b) const {
  if (!Finite(a) || !Finite(b)) return false;
  std::vector<int> ids;
  Candidates(SegmentBox(a, b), ids);
  if (ids.empty()) return false;
  CGAL::Protect_FPU_rounding<true> guard;
  try {
    return SegmentCovered(a, b, ConvAll<I>(disks_, ids));
  } catch (const CGAL::Uncertain_conversion_exception&) {
    return std::nullopt;
  }
}

bool DiskUnion::ContainsArc(const Arc& arc) const {
  // An arc needs a finite centre, a positive finite radius and (unless full)
  // non-zero finite directions: N = |from|^2 divides below.
  if (!Finite(arc.center) || !std::isfinite(arc.radius) || !(arc.radius > 0)) return false;
  if (!arc.full && (!Finite(arc.from) || !Finite(arc.to) || arc.from == Point::Zero() ||
                    arc.to == Point::Zero()))
    return false;
  std::vector<int> ids;
  Candidates(ArcBox(arc), ids);
  if (ids.empty()) return false;
  // Quick accept: one disk covers the arc (decided by the interval filter).
  {
    CGAL::Protect_FPU_rounding<true> guard;
    const Point s = arc.StartPoint();
    // try the disks nearest the start point first
    std::vector<std::pair<double, int>> order;
    for (int i : ids) order.push_back({(disks_[i].center - s).norm() - disks_[i].radius, i});
    std::sort(order.begin(), order.end());
    for (size_t k = 0; k < order.size() && k < 3; ++k) {
      try {
        if (ArcCovered(arc, std::vector<DiskT<I>>{Conv<I>(disks_[order[k].second])})) return true;
      } catch (const CGAL::Uncertain_conversion_exception&) {
      }
    }
  }
  return Filtered([&](auto nt) {
    using NT = decltype(nt);
    return ArcCovered(arc, ConvAll<NT>(disks_, ids));
  });
}

bool DiskUnion::BoxOutside(const Box& box) const {
  if (!Finite(box)) return false;  // unproven
  std::vector<int> ids;
  Candidates(box, ids);
  for (int i : ids) {
    const Disk& d = disks_[i];
    const Point q(std::clamp(d.center.x(), box.xmin, box.xmax),
                  std::clamp(d.center.y(), box.ymin, box.ymax));  // nearest box point, exact
    if (PointInDisk(q, d)) return false;
  }
  return true;
}

BoxVerdict DiskUnion::ContainsBox(const Box& box, int max_depth) const {
  if (!Finite(box)) return {BoxStatus::kUnknown, std::nullopt};
  std::vector<int> ids;
  Candidates(box, ids);
  for (int i : ids) {
    const bool in = Filtered([&](auto nt) {
      using NT = decltype(nt);
      return CornersIn(box, Conv<NT>(disks_[i]));
    });
    if (in) return {BoxStatus::kInside, std::nullopt};
  }
  // The split point lies in the box (a witness must), also at 1e308.
  const Point mid(Mid(box.xmin, box.xmax), Mid(box.ymin, box.ymax));
  for (const Point& p : {mid, Point(box.xmin, box.ymin), Point(box.xmax, box.ymin),
                         Point(box.xmin, box.ymax), Point(box.xmax, box.ymax)}) {
    bool in = false;
    for (int i : ids) in = in || PointInDisk(p, disks_[i]);
    if (!in) return {BoxStatus::kOutside, p};
  }
  if (max_depth <= 0 || box.width() <= 0 || box.height() <= 0)
    return {BoxStatus::kUnknown, std::nullopt};
  const Box quads[4] = {{box.xmin, box.ymin, mid.x(), mid.y()},
                        {mid.x(), box.ymin, box.xmax, mid.y()},
                        {box.xmin, mid.y(), mid.x(), box.ymax},
                        {mid.x(), mid.y(), box.xmax, box.ymax}};
  bool unknown = false;
  for (const Box& q : quads) {
    const BoxVerdict v = ContainsBox(q, max_depth - 1);
    if (v.status == BoxStatus::kOutside) return v;
    unknown = unknown || v.status == BoxStatus::kUnknown;
  }
  return {unknown ? BoxStatus::kUnknown : BoxStatus::kInside, std::nullopt};
}

bool PointInUnion(const Point& p, const DiskUnion& u) { return u.Contains(p); }
bool SegmentInUnion(const Point& a, const Point& b, const DiskUnion& u) {
  return u.ContainsSegment(a, b);
}
bool ArcInUnion(const Arc& arc, const DiskUnion& u) { return u.ContainsArc(arc); }
BoxVerdict BoxInUnion(const Box& box, const DiskUnion& u, int max_depth) {
  return u.ContainsBox(box, max_depth);
}
bool BoxOutsideAllDisks(const Box& box, const DiskUnion& u) { return u.BoxOutside(box); }

namespace {
DiskUnion Make(std::span<const Disk> d) { return DiskUnion(std::vector<Disk>(d.begin(), d.end())); }
}  // namespace

bool PointInUnion(const Point& p, std::span<const Disk> d) { return Make(d).Contains(p); }
bool SegmentInUnion(const Point& a, const Point& b, std::span<const Disk> d) {
  return Make(d).ContainsSegment(a, b);
}
bool ArcInUnion(const Arc& arc, std::span<const Disk> d) { return Make(d).ContainsArc(arc); }
BoxVerdict BoxInUnion(const Box& box, std::span<const Disk> d, int max_depth) {
  return Make(d).ContainsBox(box, max_depth);
}
bool BoxOutsideAllDisks(const Box& box, std::span<const Disk> d) { return Make(d).BoxOutside(box); }

namespace inexact {
bool SegmentInUnion(const Point& a, const Point& b, std::span<const Disk> disks) {
  std::vector<DiskT<double>> ds;
  for (const Disk& d : disks) ds.push_back(Conv<double>(d));
  return SegmentCovered(a, b, ds);
}
bool ArcInUnion(const Arc& arc, std::span<const Disk> disks) {
  std::vector<DiskT<double>> ds;
  for (const Disk& d : disks) ds.push_back(Conv<double>(d));
  return ArcCovered(arc, ds);
}
}  // namespace inexact

}  // namespace mdle::geometry
