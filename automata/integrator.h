#pragma once
/// @file The one implementation of mdle's dynamics numerics: the planar arc
/// (the exact unicycle flow at constant controls, used by the models, the
/// optimiser and the planner), the adaptive Dormand–Prince integrator of the
/// executor, the fixed-step RK4 of the optimiser (a smooth function of the
/// duration, for derivatives) and of the automaton simulator, and the
/// crossing locator they share. Nothing else in mdle writes a flow, a step
/// or a root search of its own.

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <vector>

#include "automata/expression.h"
#include "automata/interval.h"

namespace mdle::automata {

/// The planar arc from (x, y, th) at speed v and turn rate w for time t, in
/// closed form: out = (x, y, th) at t. The straight line is the limit w -> 0,
/// taken by the series of sin(d)/d and (1 - cos d)/d when |w t| < 1e-4 (so
/// the arc is smooth in every argument, for derivatives). T is double or a
/// scalar with the usual operators (optimise::Dual).
template <typename T>
void ArcFlow(const T& x, const T& y, const T& th, const T& v, const T& w, const T& t, T* out) {
  using Tr = ScalarTraits<T>;
  const T dth = w * t;
  T sx, sy;  // the integral of (cos, sin)(th + w s) over [0, t], divided by t
  if (Tr::Abs(dth) < Tr::Constant(1e-4)) {
    const T d2 = dth * dth;
    const T sinc = Tr::Constant(1.0) - d2 / Tr::Constant(6.0) + d2 * d2 / Tr::Constant(120.0);
    const T cosc = dth / Tr::Constant(2.0) - dth * d2 / Tr::Constant(24.0) +
                   dth * d2 * d2 / Tr::Constant(720.0);
    sx = Tr::Cos(th) * sinc - Tr::Sin(th) * cosc;
    sy = Tr::Sin(th) * sinc + Tr::Cos(th) * cosc;
  } else {
    sx = (Tr::Sin(th + dth) - Tr::Sin(th)) / dth;
    sy = (Tr::Cos(th) - Tr::Cos(th + dth)) / dth;
  }
  out[0] = x + v * t * sx;
  out[1] = y + v * t * sy;
  out[2] = th + dth;
}

/// One classical RK4 step of size h from (t, x) into `out` for dx/dt =
/// field(t, x, dx). `work` holds 5 n scalars between calls (no allocation).
template <typename T, class Field>
void Rk4Step(Field& field, const T& t, std::span<const T> x, const T& h, std::span<T> out,
             std::vector<T>& work) {
  const std::size_t n = x.size();
  work.resize(5 * n, ScalarTraits<T>::Constant(0.0));
  std::span<T> k1(work.data(), n), k2(work.data() + n, n), k3(work.data() + 2 * n, n),
      k4(work.data() + 3 * n, n), tmp(work.data() + 4 * n, n);
  const T half = ScalarTraits<T>::Constant(0.5);
  field(t, x, k1);
  for (std::size_t i = 0; i < n; ++i) tmp[i] = x[i] + h * half * k1[i];
  field(t + h * half, std::span<const T>(tmp), k2);
  for (std::size_t i = 0; i < n; ++i) tmp[i] = x[i] + h * half * k2[i];
  field(t + h * half, std::span<const T>(tmp), k3);
  for (std::size_t i = 0; i < n; ++i) tmp[i] = x[i] + h * k3[i];
  field(t + h, std::span<const T>(tmp), k4);
  const T two = ScalarTraits<T>::Constant(2.0), six = ScalarTraits<T>::Constant(6.0);
  for (std::size_t i = 0; i < n; ++i)
    out[i] = x[i] + h / six * (k1[i] + two * k2[i] + two * k3[i] + k4[i]);
}

/// The first point in [lo, hi] where a rising margin reaches 0, given
/// m(lo) < 0 <= m(hi) (`fired` may say so earlier, for conditions that hold
/// without a sign change, such as `x == c`): Illinois regula falsi, falling
/// back to bisection, to `tol` in time. Returns the upper end of the final
/// bracket, a point where the condition has fired.
template <class Margin>
double LocateCrossing(double lo, double hi, double m_lo, double m_hi, double tol, Margin&& margin) {
  int side = 0;
  for (int it = 0; it < 200 && hi - lo > tol; ++it) {
    double mid = std::isfinite(m_lo) && std::isfinite(m_hi) && m_hi != m_lo
                     ? hi - m_hi * (hi - lo) / (m_hi - m_lo)
                     : 0.5 * (lo + hi);
    if (!(mid > lo && mid < hi)) mid = 0.5 * (lo + hi);
    if (!(mid > lo && mid < hi)) break;  // lo and hi adjacent doubles
    const double m_mid = margin(mid);
    if (m_mid >= 0.0) {
      hi = mid;
      m_hi = m_mid;
      if (side == -1) m_lo *= 0.5;
      side = -1;
    } else {
      lo = mid;
      m_lo = m_mid;
      if (side == 1) m_hi *= 0.5;
      side = 1;
    }
  }
  return hi;
}

/// Dormand–Prince 5(4) with Hairer's 4th-order continuous extension (dopri5,
/// "contd5"), the executor's integrator. Our own implementation rather than
/// Boost.Odeint's runge_kutta_dopri5 (docs/DECISIONS.md, integrator): each
/// step can be clipped to end exactly at the atom's horizon (controls are
/// never evaluated past beta T), and every buffer is allocated once per run.
/// The Dormand–Prince 5(4) tableau: DormandPrince::Attempt and
/// InvertDormandPrinceStep form their stages from these, so a step and its
/// inverse agree to rounding.
namespace dopri {
inline constexpr double a21 = 1.0 / 5;
inline constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
inline constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
inline constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561,
                        a54 = -212.0 / 729;
inline constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247,
                        a64 = 49.0 / 176, a65 = -5103.0 / 18656;
inline constexpr double a71 = 35.0 / 384, a73 = 500.0 / 1113, a74 = 125.0 / 192,
                        a75 = -2187.0 / 6784, a76 = 11.0 / 84;
}  // namespace dopri

/// The state y from which one Dormand–Prince step of size h, its stage
/// derivatives f(i, x, dxdt) for stages i = 0..5 (k1..k6, each with its own
/// fixed inputs, e.g. recorded controls), ends at z: solves
/// y + h sum_i b_i k_i(y) = z, with the stages formed exactly as
/// DormandPrince::Attempt forms them, by fixed-point iteration. Returns false
/// (y unspecified) when the iteration does not settle within `max_iter`.
/// Used to retrace a recorded step exactly: the result reproduces the step's
/// start to rounding, which no integration backwards does.
template <class F>
bool InvertDormandPrinceStep(F& f, int n, double h, const double* z, double* y, int max_iter = 100) {
  using namespace dopri;
  std::vector<double> k(6 * static_cast<std::size_t>(n)), w(n), next(n);
  double* k1 = k.data();
  double* k2 = k1 + n;
  double* k3 = k2 + n;
  double* k4 = k3 + n;
  double* k5 = k4 + n;
  double* k6 = k5 + n;
  std::copy(z, z + n, y);
  for (int it = 0; it < max_iter; ++it) {
    f(0, y, k1);
    for (int i = 0; i < n; ++i) w[i] = y[i] + h * a21 * k1[i];
    f(1, w.data(), k2);
    for (int i = 0; i < n; ++i) w[i] = y[i] + h * (a31 * k1[i] + a32 * k2[i]);
    f(2, w.data(), k3);
    for (int i = 0; i < n; ++i) w[i] = y[i] + h * (a41 * k1[i] + a42 * k2[i] + a43 * k3[i]);
    f(3, w.data(), k4);
    for (int i = 0; i < n; ++i) w[i] = y[i] + h * (a51 * k1[i] + a52 * k2[i] + a53 * k3[i] + a54 * k4[i]);
    f(4, w.data(), k5);
    for (int i = 0; i < n; ++i)
      w[i] = y[i] + h * (a61 * k1[i] + a62 * k2[i] + a63 * k3[i] + a64 * k4[i] + a65 * k5[i]);
    f(5, w.data(), k6);
    double change = 0, scale = 0;
    for (int i = 0; i < n; ++i) {
      next[i] = z[i] - h * (a71 * k1[i] + a73 * k3[i] + a74 * k4[i] + a75 * k5[i] + a76 * k6[i]);
      if (!std::isfinite(next[i])) return false;
      change = std::max(change, std::abs(next[i] - y[i]));
      scale = std::max(scale, std::abs(next[i]));
    }
    std::copy(next.begin(), next.end(), y);
    if (change <= 4 * std::numeric_limits<double>::epsilon() * std::max(1.0, scale)) return true;
  }
  return false;
}

class DormandPrince {
 public:
  void Resize(int n) {
    n_ = n;
    for (auto* v : {&y0_, &y1_, &tmp_, &k1_, &k2_, &k3_, &k4_, &k5_, &k6_, &k7_, &r1_, &r2_, &r3_,
                    &r4_, &r5_})
      v->assign(n, 0.0);
  }

  /// Sets y0 and k1 = f(t, y0).
  template <class F>
  void Start(F& f, double t, const double* y) {
    std::copy(y, y + n_, y0_.begin());
    t0_ = t;
    f(t, y0_.data(), k1_.data());
  }

  /// Hairer's starting step estimate.
  template <class F>
  double InitialStep(F& f, double rtol, double atol, double hmax) {
    double d0 = 0, d1 = 0;
    for (int i = 0; i < n_; ++i) {
      const double sc = atol + rtol * std::abs(y0_[i]);
      d0 += (y0_[i] / sc) * (y0_[i] / sc);
      d1 += (k1_[i] / sc) * (k1_[i] / sc);
    }
    d0 = std::sqrt(d0 / n_);
    d1 = std::sqrt(d1 / n_);
    double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    h0 = std::min(h0, hmax);
    for (int i = 0; i < n_; ++i) tmp_[i] = y0_[i] + h0 * k1_[i];
    f(t0_ + h0, tmp_.data(), k2_.data());
    double d2 = 0;
    for (int i = 0; i < n_; ++i) {
      const double sc = atol + rtol * std::abs(y0_[i]);
      const double d = (k2_[i] - k1_[i]) / sc;
      d2 += d * d;
    }
    d2 = std::sqrt(d2 / n_) / h0;
    const double dm = std::max(d1, d2);
    const double h1 = dm <= 1e-15 ? std::max(1e-6, h0 * 1e-3) : std::pow(0.01 / dm, 0.2);
    double h = std::min(100 * h0, h1);
    if (!std::isfinite(h) || h <= 0) h = 1e-6;
    return std::min(h, hmax);
  }

  /// Attempts a step of size h; returns the error norm (<= 1: acceptable).
  /// `t_end`, when given, is the time the step ends at (a step clipped to a
  /// horizon T: t0 + (T - t0) can round one ulp past T, and the field is
  /// never evaluated there).
  template <class F>
  double Attempt(F& f, double h, double rtol, double atol,
                 double t_end = std::numeric_limits<double>::quiet_NaN()) {
    using namespace dopri;
    constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920,
                     e5 = -17253.0 / 339200, e6 = 22.0 / 525, e7 = -1.0 / 40;
    const double t = t0_;
    const double t1 = std::isnan(t_end) ? t + h : t_end;
    const int n = n_;
    double* y = y0_.data();
    double* w = tmp_.data();
    for (int i = 0; i < n; ++i) w[i] = y[i] + h * a21 * k1_[i];
    f(t + h / 5, w, k2_.data());
    for (int i = 0; i < n; ++i) w[i] = y[i] + h * (a31 * k1_[i] + a32 * k2_[i]);
    f(t + 3 * h / 10, w, k3_.data());
    for (int i = 0; i < n; ++i) w[i] = y[i] + h * (a41 * k1_[i] + a42 * k2_[i] + a43 * k3_[i]);
    f(t + 4 * h / 5, w, k4_.data());
    for (int i = 0; i < n; ++i)
      w[i] = y[i] + h * (a51 * k1_[i] + a52 * k2_[i] + a53 * k3_[i] + a54 * k4_[i]);
    f(t + 8 * h / 9, w, k5_.data());
    for (int i = 0; i < n; ++i)
      w[i] = y[i] + h * (a61 * k1_[i] + a62 * k2_[i] + a63 * k3_[i] + a64 * k4_[i] + a65 * k5_[i]);
    f(t1, w, k6_.data());
    for (int i = 0; i < n; ++i)
      y1_[i] = y[i] + h * (a71 * k1_[i] + a73 * k3_[i] + a74 * k4_[i] + a75 * k5_[i] + a76 * k6_[i]);
    f(t1, y1_.data(), k7_.data());
    double err = 0;
    for (int i = 0; i < n; ++i) {
      const double ei = h * (e1 * k1_[i] + e3 * k3_[i] + e4 * k4_[i] + e5 * k5_[i] + e6 * k6_[i] +
                             e7 * k7_[i]);
      const double sc = atol + rtol * std::max(std::abs(y[i]), std::abs(y1_[i]));
      err += (ei / sc) * (ei / sc);
    }
    h_ = h;
    return std::sqrt(err / n);
  }

  /// Accepts the last attempt: prepares the dense output over [t0, t0 + h].
  void Accept() {
    constexpr double d1 = -12715105075.0 / 11282082432.0, d3 = 87487479700.0 / 32700410799.0,
                     d4 = -10690763975.0 / 1880347072.0, d5 = 701980252875.0 / 199316789632.0,
                     d6 = -1453857185.0 / 822651844.0, d7 = 69997945.0 / 29380423.0;
    const double h = h_;
    for (int i = 0; i < n_; ++i) {
      const double dy = y1_[i] - y0_[i];
      const double bspl = h * k1_[i] - dy;
      r1_[i] = y0_[i];
      r2_[i] = dy;
      r3_[i] = bspl;
      r4_[i] = dy - h * k7_[i] - bspl;
      r5_[i] = h * (d1 * k1_[i] + d3 * k3_[i] + d4 * k4_[i] + d5 * k5_[i] + d6 * k6_[i] +
                    d7 * k7_[i]);
    }
    dense_t0_ = t0_;
    dense_h_ = h;
    std::swap(y0_, y1_);
    std::swap(k1_, k7_);  // FSAL
    t0_ += h;
  }

  /// The last accepted step's dense-output coefficients (5 n: r1..r5) and its span.
  void DenseCoefficients(double* r) const {
    std::copy(r1_.begin(), r1_.begin() + n_, r);
    std::copy(r2_.begin(), r2_.begin() + n_, r + n_);
    std::copy(r3_.begin(), r3_.begin() + n_, r + 2 * n_);
    std::copy(r4_.begin(), r4_.begin() + n_, r + 3 * n_);
    std::copy(r5_.begin(), r5_.begin() + n_, r + 4 * n_);
  }
  [[nodiscard]] double dense_t0() const { return dense_t0_; }
  [[nodiscard]] double dense_h() const { return dense_h_; }

  /// The dense output at t in [dense_t0, dense_t0 + h] of the last accepted step.
  void Dense(double t, double* out) const {
    const double th = dense_h_ > 0 ? (t - dense_t0_) / dense_h_ : 1.0;
    const double th1 = 1.0 - th;
    for (int i = 0; i < n_; ++i)
      out[i] = r1_[i] + th * (r2_[i] + th1 * (r3_[i] + th * (r4_[i] + th1 * r5_[i])));
  }

  /// An enclosure of the dense output (the real polynomial, and its double
  /// evaluation by Dense) over the times [a, b] of the last accepted step:
  /// Horner's scheme in interval arithmetic with theta an interval, widened by
  /// a bound on the rounding of Dense.
  void DenseEnclose(double a, double b, interval::Interval* out) const {
    using interval::Interval;
    Interval th(0.0, 1.0);
    if (dense_h_ > 0) {
      const Interval h(dense_h_), t0(dense_t0_);
      th = Interval::Hull((Interval(a) - t0) / h, (Interval(b) - t0) / h);
    }
    const Interval th1 = Interval(1.0) - th;
    for (int i = 0; i < n_; ++i) {
      const Interval p = Interval(r1_[i]) +
                         th * (Interval(r2_[i]) +
                               th1 * (Interval(r3_[i]) +
                                      th * (Interval(r4_[i]) + th1 * Interval(r5_[i]))));
      // Dense's own rounding: a few ulps of the terms (|theta| <= 1 inside the step).
      const double scale = std::abs(r1_[i]) + std::abs(r2_[i]) + std::abs(r3_[i]) +
                           std::abs(r4_[i]) + std::abs(r5_[i]);
      const double eps = 1e-15 * scale + std::numeric_limits<double>::denorm_min();
      out[i] = Interval(interval::AddDown(p.lo(), -eps), interval::AddUp(p.hi(), eps));
    }
  }

  [[nodiscard]] const double* y() const { return y0_.data(); }        ///< state at t0
  [[nodiscard]] const double* y_trial() const { return y1_.data(); }  ///< end of the attempt
  [[nodiscard]] const double* k1() const { return k1_.data(); }
  [[nodiscard]] double t() const { return t0_; }
  /// Overrides the end time of the last accepted step (clipped to a horizon).
  void SetTime(double t) { t0_ = t; }

 private:
  int n_ = 0;
  double t0_ = 0, h_ = 0, dense_t0_ = 0, dense_h_ = 0;
  std::vector<double> y0_, y1_, tmp_, k1_, k2_, k3_, k4_, k5_, k6_, k7_, r1_, r2_, r3_, r4_, r5_;
};

}  // namespace mdle::automata
