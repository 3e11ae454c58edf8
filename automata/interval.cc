#include "automata/interval.h"

#include <cstdio>

namespace mdle::interval {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double UpN(double x, int n) {
  for (int i = 0; i < n; ++i) x = NextUp(x);
  return x;
}
double DownN(double x, int n) {
  for (int i = 0; i < n; ++i) x = NextDown(x);
  return x;
}
// A libm result widened by kLibmUlps ulps each side.
Interval Libm(double lo, double hi) {
  if (std::isnan(lo) || std::isnan(hi)) return Interval::Entire();
  return Interval(DownN(lo, Interval::kLibmUlps), UpN(hi, Interval::kLibmUlps));
}

constexpr double kTwoPi = 6.283185307179586;
// Beyond this the phase of an argument is not trusted: give the whole range.
constexpr double kMaxPeriodicArg = 1e6;
// Slack in periods when deciding whether an extremum lies in [lo, hi]; an
// extremum is included whenever it may lie inside (sound).
constexpr double kPhaseSlack = 1e-9;

// Whether some phase + 2 k pi (k integer) may lie in [lo, hi].
bool MayContainPhase(double lo, double hi, double phase) {
  const double qlo = (lo - phase) / kTwoPi - kPhaseSlack;
  const double qhi = (hi - phase) / kTwoPi + kPhaseSlack;
  return std::floor(qhi) >= std::ceil(qlo);
}

Interval ClampUnit(Interval r) {
  return Interval(std::max(r.lo(), -1.0), std::min(r.hi(), 1.0));
}

}  // namespace

Interval Interval::Widen(int ulps) const { return Interval(DownN(lo_, ulps), UpN(hi_, ulps)); }

double Interval::mid() const {
  if (std::isfinite(lo_) && std::isfinite(hi_)) {
    const double m = 0.5 * lo_ + 0.5 * hi_;
    return std::clamp(m, lo_, hi_);
  }
  if (std::isfinite(lo_)) return lo_;
  if (std::isfinite(hi_)) return hi_;
  return 0.0;
}

std::string Interval::ToString() const {
  char buf[80];
  std::snprintf(buf, sizeof buf, "[%.17g, %.17g]", lo_, hi_);
  return buf;
}

namespace {

// Below this a product's or quotient's rounding error may not be a double
// (2^-968: 53 bits above the subnormal range, with room to spare).
constexpr double kExactFloor = 0x1p-968;

// The sign of the exact a * b - p (p = fl(a * b)): -1, 0, +1, or 2 when it
// cannot be told (near underflow, overflow).
int ProductErrorSign(double a, double b, double p) {
  if (p == 0.0) return (a == 0.0 || b == 0.0) ? 0 : 2;
  if (!std::isfinite(p) || std::abs(p) < kExactFloor) return 2;
  const double e = std::fma(a, b, -p);
  return e < 0 ? -1 : e > 0 ? 1 : 0;
}
// The sign of the exact a / b - q (q = fl(a / b)), or 2.
int QuotientErrorSign(double a, double b, double q) {
  if (a == 0.0 && std::isfinite(b) && b != 0.0) return 0;
  if (!std::isfinite(q) || !std::isfinite(b) || std::abs(q) < kExactFloor ||
      std::abs(a) < 0x1p-900)
    return 2;
  const double r = std::fma(-q, b, a);  // exact: a - q b
  if (r == 0.0) return 0;
  return (r > 0) == (b > 0) ? 1 : -1;
}

}  // namespace

double MulDown(double a, double b) {
  const double p = a * b;
  const int s = ProductErrorSign(a, b, p);
  return s == 0 || s == 1 ? p : NextDown(p);
}
double MulUp(double a, double b) {
  const double p = a * b;
  const int s = ProductErrorSign(a, b, p);
  return s == 0 || s == -1 ? p : NextUp(p);
}
double DivDown(double a, double b) {
  const double q = a / b;
  const int s = QuotientErrorSign(a, b, q);
  return s == 0 || s == 1 ? q : NextDown(q);
}
double DivUp(double a, double b) {
  const double q = a / b;
  const int s = QuotientErrorSign(a, b, q);
  return s == 0 || s == -1 ? q : NextUp(q);
}

Interval operator*(const Interval& a, const Interval& b) {
  if (a.is_point() && b.is_point())
    return Interval::Directed(MulDown(a.lo_, b.lo_), MulUp(a.lo_, b.lo_));
  // 0 times anything finite is exactly 0.
  if ((a.zero() && b.is_finite()) || (b.zero() && a.is_finite())) return Interval(0.0);
  const double p[4][2] = {{a.lo_, b.lo_}, {a.lo_, b.hi_}, {a.hi_, b.lo_}, {a.hi_, b.hi_}};
  // The rounded products order the exact ones (rounding is monotone), so
  // the directed bounds need only the products tied for least and greatest:
  // the same result as min / max of MulDown / MulUp over all four, with one
  // or two error-free products instead of eight.
  double v[4];
  for (int k = 0; k < 4; ++k) {
    v[k] = p[k][0] * p[k][1];
    if (std::isnan(v[k])) return Interval::Entire();
  }
  const double vmin = std::min(std::min(v[0], v[1]), std::min(v[2], v[3]));
  const double vmax = std::max(std::max(v[0], v[1]), std::max(v[2], v[3]));
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int k = 0; k < 4; ++k) {
    if (v[k] == vmin) lo = std::min(lo, MulDown(p[k][0], p[k][1]));
    if (v[k] == vmax) hi = std::max(hi, MulUp(p[k][0], p[k][1]));
  }
  return Interval::Directed(lo, hi);
}

Interval operator/(const Interval& a, const Interval& b) {
  if (b.lo_ <= 0 && b.hi_ >= 0) return Interval::Entire();
  const double p[4][2] = {{a.lo_, b.lo_}, {a.lo_, b.hi_}, {a.hi_, b.lo_}, {a.hi_, b.hi_}};
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& [x, y] : p) {
    const double v = x / y;
    if (std::isnan(v)) return Interval::Entire();
    lo = std::min(lo, DivDown(x, y));
    hi = std::max(hi, DivUp(x, y));
  }
  return Interval::Directed(lo, hi);
}

Interval Sqr(const Interval& a) {
  const double mag = a.mag();
  const double mig = (a.lo_ <= 0 && a.hi_ >= 0) ? 0.0 : std::min(std::abs(a.lo_), std::abs(a.hi_));
  const Interval r = Interval::Rounded(mig * mig, mag * mag);
  return Interval(std::max(r.lo(), 0.0), r.hi());
}

Interval Sqrt(const Interval& a) {
  if (a.hi_ < 0 || std::isnan(a.hi_)) return Interval::Entire();
  const double lo = a.lo_ <= 0 ? 0.0 : NextDown(std::sqrt(a.lo_));  // sqrt is correctly rounded
  return Interval(std::max(lo, 0.0), NextUp(std::sqrt(a.hi_)));
}

Interval Abs(const Interval& a) {
  if (a.lo() >= 0) return a;
  if (a.hi() <= 0) return -a;
  return Interval(0.0, a.mag());
}

Interval Min(const Interval& a, const Interval& b) {
  return Interval(std::min(a.lo(), b.lo()), std::min(a.hi(), b.hi()));
}
Interval Max(const Interval& a, const Interval& b) {
  return Interval(std::max(a.lo(), b.lo()), std::max(a.hi(), b.hi()));
}

Interval Sin(const Interval& a) {
  if (!a.is_finite() || a.mag() > kMaxPeriodicArg || a.hi() - a.lo() >= kTwoPi)
    return Interval(-1.0, 1.0);
  const double s0 = std::sin(a.lo()), s1 = std::sin(a.hi());
  Interval r = Libm(std::min(s0, s1), std::max(s0, s1));
  double lo = r.lo(), hi = r.hi();
  if (MayContainPhase(a.lo(), a.hi(), 0.25 * kTwoPi)) hi = 1.0;   // sin = 1 at pi/2
  if (MayContainPhase(a.lo(), a.hi(), -0.25 * kTwoPi)) lo = -1.0; // sin = -1 at -pi/2
  return ClampUnit(Interval(lo, hi));
}

Interval Cos(const Interval& a) {
  if (!a.is_finite() || a.mag() > kMaxPeriodicArg || a.hi() - a.lo() >= kTwoPi)
    return Interval(-1.0, 1.0);
  const double c0 = std::cos(a.lo()), c1 = std::cos(a.hi());
  Interval r = Libm(std::min(c0, c1), std::max(c0, c1));
  double lo = r.lo(), hi = r.hi();
  if (MayContainPhase(a.lo(), a.hi(), 0.0)) hi = 1.0;            // cos = 1 at 0
  if (MayContainPhase(a.lo(), a.hi(), 0.5 * kTwoPi)) lo = -1.0;  // cos = -1 at pi
  return ClampUnit(Interval(lo, hi));
}

Interval Tan(const Interval& a) {
  if (!a.is_finite() || a.mag() > kMaxPeriodicArg || a.hi() - a.lo() >= 0.5 * kTwoPi)
    return Interval::Entire();
  // Poles at pi/2 + k pi: phases pi/2 and -pi/2 modulo 2 pi.
  if (MayContainPhase(a.lo(), a.hi(), 0.25 * kTwoPi) ||
      MayContainPhase(a.lo(), a.hi(), -0.25 * kTwoPi))
    return Interval::Entire();
  return Libm(std::tan(a.lo()), std::tan(a.hi()));  // increasing between poles
}

Interval Pi() { return Interval(M_PI, NextUp(M_PI)); }  // M_PI < pi < next double

Interval Atan2(const Interval& y, const Interval& x) {
  const Interval whole(-NextUp(M_PI), NextUp(M_PI));
  if (!x.is_finite() || !y.is_finite()) return whole;
  if (x.lo() <= 0 && y.lo() <= 0 && y.hi() >= 0) return whole;  // origin or the cut y = 0, x < 0
  // A box off the cut: the angle is continuous on it and its extrema over a
  // convex polygon not containing the origin are at vertices.
  const double c[4] = {std::atan2(y.lo(), x.lo()), std::atan2(y.lo(), x.hi()),
                       std::atan2(y.hi(), x.lo()), std::atan2(y.hi(), x.hi())};
  const Interval r = Libm(*std::min_element(c, c + 4), *std::max_element(c, c + 4));
  return Interval(std::max(r.lo(), whole.lo()), std::min(r.hi(), whole.hi()));
}

Interval Exp(const Interval& a) {
  if (std::isnan(a.lo()) || std::isnan(a.hi())) return Interval::Entire();
  const Interval r = Libm(std::exp(a.lo()), std::exp(a.hi()));
  return Interval(std::max(r.lo(), 0.0), r.hi());
}

Interval Log(const Interval& a) {
  if (!(a.hi() > 0)) return Interval::Entire();
  const double lo = a.lo() <= 0 ? -kInf : std::log(a.lo());
  return Libm(lo, std::log(a.hi()));
}

Interval Pow(const Interval& a, const Interval& b) {
  if (b.is_point() && std::abs(b.lo()) <= 1e6 && b.lo() == std::floor(b.lo())) {
    const double n = b.lo();
    if (n == 0) return Interval(1.0);
    if (n < 0) return Interval(1.0) / Pow(a, Interval(-n));
    if (n == 1) return a;
    if (n == 2) return Sqr(a);
    const bool odd = std::fmod(n, 2.0) != 0.0;
    if (odd) return Libm(std::pow(a.lo(), n), std::pow(a.hi(), n));  // increasing
    const double mig = (a.lo() <= 0 && a.hi() >= 0) ? 0.0 : std::min(std::abs(a.lo()), std::abs(a.hi()));
    const Interval r = Libm(std::pow(mig, n), std::pow(a.mag(), n));
    return Interval(std::max(r.lo(), 0.0), r.hi());
  }
  if (a.lo() >= 0 && (a.lo() > 0 || b.lo() > 0)) return Exp(b * Log(a));
  return Interval::Entire();
}

Interval Hypot(const Interval& a, const Interval& b) { return Sqrt(Sqr(a) + Sqr(b)); }

IBox Hull(const IBox& a, const IBox& b) {
  IBox r(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) r[i] = Interval::Hull(a[i], b[i]);
  return r;
}

bool Contains(const IBox& a, const IBox& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!a[i].contains(b[i])) return false;
  return true;
}

Truth TruthOf(const Interval& a) {
  if (a.zero()) return Truth::kFalse;
  if (a.lo() > 0 || a.hi() < 0) return Truth::kTrue;
  return Truth::kMaybe;
}

}  // namespace mdle::interval
