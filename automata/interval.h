#pragma once
/// @file Outward-rounded interval arithmetic over double bounds (namespace
/// mdle::interval; mdle::verify re-exports it through verify/interval.h). The
/// executor encloses interrupt conditions with it, the verifier everything.
///
/// +, -, * and / round each bound in the right direction exactly: the
/// round-to-nearest result's error (TwoSum, fma) says which side of it the
/// real value lies, and the bound moves one ulp outward only when it must
/// (so exact results, 0 * x and x + 0 among them, stay points). Other
/// operations compute their bounds in round-to-nearest and move them one ulp
/// outward (NextDown/NextUp). Transcendental functions use glibc's libm,
/// whose sin, cos, tan, exp, log, atan2 and pow are accurate to within 1 ulp
/// on x86-64 (glibc's libm-test-ulps); we widen their results by kLibmUlps
/// ulps, four times that bound, and check the claim against MPFR in the tests.
/// Extrema of sin and cos inside an interval are found with slack, so an
/// extremum near an end point is always included (sound, and costs at most a
/// few 1e-24 of width). A NaN bound (0 * inf, inf - inf, log of a negative
/// number) becomes the whole line, so nothing undefined is ever claimed.

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "automata/expression.h"

namespace mdle::interval {

/// The next double above x (x itself for +inf and NaN).
inline double NextUp(double x) {
  if (!(x < std::numeric_limits<double>::infinity())) return x;
  if (x == 0.0) return std::numeric_limits<double>::denorm_min();
  const auto b = std::bit_cast<std::uint64_t>(x);
  return std::bit_cast<double>(x > 0 ? b + 1 : b - 1);
}
/// The next double below x.
inline double NextDown(double x) { return -NextUp(-x); }

/// a + b rounded down and up, exactly: the error of the round-to-nearest sum
/// (Knuth's TwoSum, exact barring overflow) says on which side the real sum
/// lies, so an exact sum is not widened at all.
inline double AddDown(double a, double b) {
  const double s = a + b;
  if (!std::isfinite(s)) return NextDown(s);
  const double bb = s - a;
  const double err = (a - (s - bb)) + (b - bb);
  return err < 0 ? NextDown(s) : s;
}
inline double AddUp(double a, double b) {
  const double s = a + b;
  if (!std::isfinite(s)) return NextUp(s);
  const double bb = s - a;
  const double err = (a - (s - bb)) + (b - bb);
  return err > 0 ? NextUp(s) : s;
}
/// a * b rounded down and up: fma gives the product's exact error while the
/// product is far from underflow; near it (and on overflow) one ulp outward.
double MulDown(double a, double b);
double MulUp(double a, double b);
/// a / b rounded down and up (the remainder a - q b by fma, exact for a
/// correctly rounded quotient away from underflow).
double DivDown(double a, double b);
double DivUp(double a, double b);

/// A closed interval [lo, hi] of reals, lo <= hi; infinite bounds allowed.
class Interval {
 public:
  static constexpr int kLibmUlps = 4;

  constexpr Interval() = default;
  /// The point v (exact: v is a double).
  constexpr Interval(double v) : lo_(v), hi_(v) {}  // NOLINT: implicit, like a number
  /// [lo, hi]; a NaN bound or lo > hi gives the whole line.
  Interval(double lo, double hi) : lo_(lo), hi_(hi) {
    if (!(lo_ <= hi_)) *this = Entire();
  }
  static Interval Entire() {
    Interval r;
    r.lo_ = -std::numeric_limits<double>::infinity();
    r.hi_ = std::numeric_limits<double>::infinity();
    return r;
  }
  /// [lo, hi] widened by one ulp each side (an enclosure of a rounded result).
  static Interval Around(double lo, double hi) { return Interval(NextDown(lo), NextUp(hi)); }
  /// Hull of a and b.
  static Interval Hull(const Interval& a, const Interval& b) {
    return Interval(std::min(a.lo_, b.lo_), std::max(a.hi_, b.hi_));
  }

  [[nodiscard]] double lo() const { return lo_; }
  [[nodiscard]] double hi() const { return hi_; }
  /// Upper bound of the width, rounded up.
  [[nodiscard]] double width() const { return NextUp(hi_ - lo_); }
  /// A double inside the interval (the midpoint where finite).
  [[nodiscard]] double mid() const;
  [[nodiscard]] double mag() const { return std::max(std::abs(lo_), std::abs(hi_)); }
  [[nodiscard]] bool contains(double v) const { return lo_ <= v && v <= hi_; }
  [[nodiscard]] bool contains(const Interval& o) const { return lo_ <= o.lo_ && o.hi_ <= hi_; }
  [[nodiscard]] bool is_point() const { return lo_ == hi_; }
  [[nodiscard]] bool is_finite() const { return std::isfinite(lo_) && std::isfinite(hi_); }
  [[nodiscard]] bool is_entire() const {
    return lo_ == -std::numeric_limits<double>::infinity() &&
           hi_ == std::numeric_limits<double>::infinity();
  }
  /// Certainly > 0, certainly < 0, certainly == 0 (the point 0).
  [[nodiscard]] bool positive() const { return lo_ > 0; }
  [[nodiscard]] bool negative() const { return hi_ < 0; }
  [[nodiscard]] bool zero() const { return lo_ == 0 && hi_ == 0; }
  /// The intersection; empty (nullopt-like) as the whole line is not used:
  /// callers check `Intersects` first.
  [[nodiscard]] bool Intersects(const Interval& o) const { return lo_ <= o.hi_ && o.lo_ <= hi_; }
  [[nodiscard]] Interval Intersect(const Interval& o) const {
    return Interval(std::max(lo_, o.lo_), std::min(hi_, o.hi_));
  }
  /// Widened by `ulps` ulps each side.
  [[nodiscard]] Interval Widen(int ulps) const;

  friend Interval operator-(const Interval& a) { return Raw(-a.hi_, -a.lo_); }
  friend Interval operator+(const Interval& a, const Interval& b) {
    return Directed(AddDown(a.lo_, b.lo_), AddUp(a.hi_, b.hi_));
  }
  friend Interval operator-(const Interval& a, const Interval& b) {
    return Directed(AddDown(a.lo_, -b.hi_), AddUp(a.hi_, -b.lo_));
  }
  friend Interval operator*(const Interval& a, const Interval& b);
  friend Interval operator/(const Interval& a, const Interval& b);
  Interval& operator+=(const Interval& b) { return *this = *this + b; }
  Interval& operator-=(const Interval& b) { return *this = *this - b; }
  Interval& operator*=(const Interval& b) { return *this = *this * b; }

  /// Exact equality of the bounds (for tests), not a comparison of reals.
  [[nodiscard]] bool same(const Interval& o) const { return lo_ == o.lo_ && hi_ == o.hi_; }
  [[nodiscard]] std::string ToString() const;

 private:
  static Interval Raw(double lo, double hi) {
    Interval r;
    r.lo_ = lo;
    r.hi_ = hi;
    return r;
  }
  // Bounds already rounded outward; NaN -> entire.
  static Interval Directed(double lo, double hi) {
    if (std::isnan(lo) || std::isnan(hi)) return Entire();
    return Raw(lo, hi);
  }
  // Bounds computed in round-to-nearest, widened one ulp; NaN -> entire.
  static Interval Rounded(double lo, double hi) {
    if (std::isnan(lo) || std::isnan(hi)) return Entire();
    return Raw(NextDown(lo), NextUp(hi));
  }
  friend Interval Sqr(const Interval& a);
  friend Interval Sqrt(const Interval& a);

  double lo_ = 0.0, hi_ = 0.0;
};

Interval Sqr(const Interval& a);
Interval Sqrt(const Interval& a);
Interval Abs(const Interval& a);
Interval Min(const Interval& a, const Interval& b);
Interval Max(const Interval& a, const Interval& b);
Interval Sin(const Interval& a);
Interval Cos(const Interval& a);
Interval Tan(const Interval& a);
Interval Atan2(const Interval& y, const Interval& x);
Interval Exp(const Interval& a);
Interval Log(const Interval& a);
Interval Pow(const Interval& a, const Interval& b);
Interval Hypot(const Interval& a, const Interval& b);
/// pi, outward.
Interval Pi();

/// A box: one interval per state component.
using IBox = std::vector<Interval>;
/// Hull of two boxes of the same size.
IBox Hull(const IBox& a, const IBox& b);
/// a contains b componentwise.
bool Contains(const IBox& a, const IBox& b);

/// Three-valued truth of an interval read as a condition: 0 not in a: true;
/// a == [0, 0]: false; otherwise undecided.
enum class Truth { kFalse, kTrue, kMaybe };
Truth TruthOf(const Interval& a);
inline Interval FromTruth(Truth t) {
  return t == Truth::kTrue ? Interval(1.0) : t == Truth::kFalse ? Interval(0.0) : Interval(0.0, 1.0);
}

}  // namespace mdle::interval

namespace mdle::automata {

/// The same expression AST over intervals: comparisons give [0,0], [1,1] or
/// [0,1] (undecided), Margin an interval.
template <>
struct ScalarTraits<interval::Interval> {
  using I = interval::Interval;
  static I Constant(double v) { return I(v); }
  static I Bool(bool b) { return I(b ? 1.0 : 0.0); }
  static I Less(const I& a, const I& b) {
    if (a.hi() < b.lo()) return I(1.0);
    if (a.lo() >= b.hi()) return I(0.0);
    return I(0.0, 1.0);
  }
  static I LessEqual(const I& a, const I& b) {
    if (a.hi() <= b.lo()) return I(1.0);
    if (a.lo() > b.hi()) return I(0.0);
    return I(0.0, 1.0);
  }
  static I Equal(const I& a, const I& b) {
    if (a.is_point() && b.is_point() && a.lo() == b.lo()) return I(1.0);
    if (!a.Intersects(b)) return I(0.0);
    return I(0.0, 1.0);
  }
  static I NotEqual(const I& a, const I& b) { return Not(Equal(a, b)); }
  static I And(const I& a, const I& b) {
    const auto ta = interval::TruthOf(a), tb = interval::TruthOf(b);
    if (ta == interval::Truth::kFalse || tb == interval::Truth::kFalse) return I(0.0);
    if (ta == interval::Truth::kTrue && tb == interval::Truth::kTrue) return I(1.0);
    return I(0.0, 1.0);
  }
  static I Or(const I& a, const I& b) {
    const auto ta = interval::TruthOf(a), tb = interval::TruthOf(b);
    if (ta == interval::Truth::kTrue || tb == interval::Truth::kTrue) return I(1.0);
    if (ta == interval::Truth::kFalse && tb == interval::Truth::kFalse) return I(0.0);
    return I(0.0, 1.0);
  }
  static I Not(const I& a) {
    const auto t = interval::TruthOf(a);
    return t == interval::Truth::kTrue ? I(0.0) : t == interval::Truth::kFalse ? I(1.0) : I(0.0, 1.0);
  }
  static I Min(const I& a, const I& b) { return interval::Min(a, b); }
  static I Max(const I& a, const I& b) { return interval::Max(a, b); }
  static I Sin(const I& a) { return interval::Sin(a); }
  static I Cos(const I& a) { return interval::Cos(a); }
  static I Tan(const I& a) { return interval::Tan(a); }
  static I Atan2(const I& y, const I& x) { return interval::Atan2(y, x); }
  static I Sqrt(const I& a) { return interval::Sqrt(a); }
  static I Abs(const I& a) { return interval::Abs(a); }
  static I Hypot(const I& a, const I& b) { return interval::Hypot(a, b); }
  static I Exp(const I& a) { return interval::Exp(a); }
  static I Log(const I& a) { return interval::Log(a); }
  static I Pow(const I& a, const I& b) { return interval::Pow(a, b); }
};

}  // namespace mdle::automata
