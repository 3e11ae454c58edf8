#pragma once
/// @file Exact predicates on closed disks and their unions, for the certifier.
///
/// Inputs are doubles taken as exact rationals. Every predicate first runs a
/// cheap floating-point filter (interval arithmetic, CGAL::Interval_nt); only
/// when the filter cannot decide does it redo the computation exactly over
/// CGAL::Gmpq.
///
/// Method (an exact alternative to General_polygon_set_2): a curve C (segment
/// or circular arc) lies in a finite union of closed disks iff its start point
/// is in some disk and, at every point P where C crosses a disk's boundary
/// before C's end, some disk contains a forward neighbourhood of P along C (P
/// in the open disk, or P on its circle with C entering it). The crossing
/// points have coordinates in Q(sqrt(D)) for a rational D, so every sign we
/// need is the sign of u + v sqrt(D), u, v rational: decided exactly without
/// approximating a square root. No union boundary is ever constructed.
///
/// All disks are closed: a point on a circle is in its disk, tangent disks
/// intersect, a curve touching the union's boundary from inside is inside.
///
/// Non-finite inputs (NaN, inf; a zero arc direction) prove nothing: the
/// predicates answer false and ContainsBox kUnknown.

#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "geometry/types.h"

namespace mdle::geometry {

/// A circular arc on the circle (center, radius): the points
/// center + radius * w / |w| for the directions w swept from `from` to `to`,
/// counter-clockwise when `ccw` (clockwise otherwise), less than a full turn;
/// `from` and `to` are direction vectors of any non-zero length (rational, so
/// the arc's end points need not be rational). `full` makes it the whole
/// circle (from/to ignored). An arc with `from` and `to` in the same direction
/// is the single point.
struct Arc {
  Point center = Point::Zero();
  double radius = 0.0;
  Point from = Point(1.0, 0.0);
  Point to = Point(1.0, 0.0);
  bool ccw = true;
  bool full = false;

  /// Outward-rounded enclosure of the arc starting at angle `start` (radians)
  /// and sweeping the signed angle `sweep`: the returned directions lie
  /// `widen` radians outside the true ends, so the returned arc contains the
  /// true one although cos/sin are rounded (|sweep| + 2 widen >= 2 pi gives
  /// the full circle).
  /// @pre radius > 0, widen >= 1e-15
  static Arc FromAngles(const Point& center, double radius, double start, double sweep,
                        double widen = 1e-12);
  /// Approximate end points, for drawing.
  [[nodiscard]] Point StartPoint() const;
  [[nodiscard]] Point EndPoint() const;
};

/// Point in closed disk: |p - c|^2 <= r^2, exactly.
[[nodiscard]] bool PointInDisk(const Point& p, const Disk& d);
/// a is contained in b (closed): r_a <= r_b and |c_a - c_b| <= r_b - r_a, exactly.
[[nodiscard]] bool DiskInDisk(const Disk& a, const Disk& b);
/// The closed disks share a point (tangent disks do): |c_a - c_b| <= r_a + r_b.
[[nodiscard]] bool DisksIntersect(const Disk& a, const Disk& b);
/// The open disks share a point: |c_a - c_b| < r_a + r_b.
[[nodiscard]] bool DisksOverlap(const Disk& a, const Disk& b);

/// Outcome of a box-in-union test.
enum class BoxStatus {
  kInside,   ///< proven: the whole box is in the union
  kOutside,  ///< proven: `witness` is in the box and outside every disk
  kUnknown,  ///< undecided at the subdivision depth bound
};
[[nodiscard]] std::string_view to_string(BoxStatus s);

struct BoxVerdict {
  BoxStatus status = BoxStatus::kUnknown;
  std::optional<Point> witness;  ///< set iff kOutside
  [[nodiscard]] bool ok() const { return status == BoxStatus::kInside; }
};

/// A union of closed disks with a uniform-grid index for candidate lookup,
/// built once and queried many times (all queries are const and thread-safe).
class DiskUnion {
 public:
  DiskUnion() = default;
  /// @throws mdle::InputError if a radius is not positive and finite or a
  /// centre is not finite
  explicit DiskUnion(std::vector<Disk> disks);

  [[nodiscard]] const std::vector<Disk>& disks() const { return disks_; }
  [[nodiscard]] bool empty() const { return disks_.empty(); }
  /// Bounding box of the union (all zero when empty).
  [[nodiscard]] const Box& bounds() const { return bounds_; }

  /// Indices of the disks whose bounding boxes meet `box` (a superset of the
  /// disks meeting it), ascending.
  [[nodiscard]] std::vector<int> Candidates(const Box& box) const;

  [[nodiscard]] bool Contains(const Point& p) const;
  [[nodiscard]] bool ContainsSegment(const Point& a, const Point& b) const;
  /// ContainsSegment decided by interval arithmetic alone: the exact answer,
  /// or nothing where intervals cannot tell (near tangencies), without the
  /// exact rational fallback, which can cost milliseconds on many disks.
  [[nodiscard]] std::optional<bool> ContainsSegmentIfCertain(const Point& a, const Point& b) const;
  [[nodiscard]] bool ContainsArc(const Arc& arc) const;
  /// Subdivides until each sub-box sits in one disk (depth <= max_depth).
  [[nodiscard]] BoxVerdict ContainsBox(const Box& box, int max_depth = 10) const;
  /// No point of the closed box is in any disk.
  [[nodiscard]] bool BoxOutside(const Box& box) const;

 private:
  void Candidates(const Box& box, std::vector<int>& out) const;

  std::vector<Disk> disks_;
  Box bounds_;
  double cell_ = 1.0;
  int nx_ = 0, ny_ = 0;
  std::vector<int> cell_start_;  // CSR layout: cell c holds items_[cell_start_[c] .. cell_start_[c+1])
  std::vector<int> items_;
};

/// Free-function forms. The span overloads build a DiskUnion each call: use a
/// DiskUnion for repeated queries.
[[nodiscard]] bool PointInUnion(const Point& p, const DiskUnion& u);
[[nodiscard]] bool SegmentInUnion(const Point& a, const Point& b, const DiskUnion& u);
[[nodiscard]] bool ArcInUnion(const Arc& arc, const DiskUnion& u);
[[nodiscard]] BoxVerdict BoxInUnion(const Box& box, const DiskUnion& u, int max_depth = 10);
[[nodiscard]] bool BoxOutsideAllDisks(const Box& box, const DiskUnion& u);
[[nodiscard]] bool PointInUnion(const Point& p, std::span<const Disk> disks);
[[nodiscard]] bool SegmentInUnion(const Point& a, const Point& b, std::span<const Disk> disks);
[[nodiscard]] bool ArcInUnion(const Arc& arc, std::span<const Disk> disks);
[[nodiscard]] BoxVerdict BoxInUnion(const Box& box, std::span<const Disk> disks,
                                    int max_depth = 10);
[[nodiscard]] bool BoxOutsideAllDisks(const Box& box, std::span<const Disk> disks);

/// Plain floating-point versions of the union tests (no filter, no exact
/// fallback): the baseline the benchmark compares against and a prefilter.
/// Not for proofs: disks that coincide to rounding can make them say a
/// segment is covered where it leaves the union by far (a regression test
/// shows one).
namespace inexact {
[[nodiscard]] bool SegmentInUnion(const Point& a, const Point& b, std::span<const Disk> disks);
[[nodiscard]] bool ArcInUnion(const Arc& arc, std::span<const Disk> disks);
}  // namespace inexact

}  // namespace mdle::geometry
