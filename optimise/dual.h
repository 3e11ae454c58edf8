#pragma once
/// @file Forward-mode dual numbers with a fixed capacity of directions (no
/// heap), the scalar the optimiser evaluates the expression AST over for
/// exact gradients and Jacobians.

#include <array>
#include <cmath>
#include <limits>

#include "automata/expression.h"

namespace mdle::optimise {

/// v + sum_k d_k eps_k with eps_k eps_l = 0; `n` directions are live (the
/// rest are zero). Constants have n = 0.
struct Dual {
  static constexpr int kMaxDirections = 16;
  double v = 0.0;
  int n = 0;
  std::array<double, kMaxDirections> d{};

  Dual() = default;
  Dual(double value) : v(value) {}  // NOLINT: constants convert implicitly
  /// The variable `value` along direction `k` of `num` live directions.
  static Dual Variable(double value, int k, int num) {
    Dual r(value);
    r.n = num;
    r.d[k] = 1.0;
    return r;
  }
  [[nodiscard]] double value() const { return v; }
};

namespace dual_internal {
/// r = a * ca + b * cb on the derivative part.
inline Dual Combine(double value, const Dual& a, double ca, const Dual& b, double cb) {
  Dual r(value);
  r.n = a.n > b.n ? a.n : b.n;
  for (int k = 0; k < r.n; ++k) r.d[k] = a.d[k] * ca + b.d[k] * cb;
  return r;
}
inline Dual Chain(double value, const Dual& a, double da) {
  Dual r(value);
  r.n = a.n;
  for (int k = 0; k < r.n; ++k) r.d[k] = a.d[k] * da;
  return r;
}
}  // namespace dual_internal

inline Dual operator+(const Dual& a, const Dual& b) {
  return dual_internal::Combine(a.v + b.v, a, 1.0, b, 1.0);
}
inline Dual operator-(const Dual& a, const Dual& b) {
  return dual_internal::Combine(a.v - b.v, a, 1.0, b, -1.0);
}
inline Dual operator*(const Dual& a, const Dual& b) {
  return dual_internal::Combine(a.v * b.v, a, b.v, b, a.v);
}
inline Dual operator/(const Dual& a, const Dual& b) {
  const double q = a.v / b.v;
  return dual_internal::Combine(q, a, 1.0 / b.v, b, -q / b.v);
}
inline Dual operator-(const Dual& a) { return dual_internal::Chain(-a.v, a, -1.0); }
inline Dual& operator+=(Dual& a, const Dual& b) { return a = a + b; }
inline Dual& operator-=(Dual& a, const Dual& b) { return a = a - b; }
inline Dual& operator*=(Dual& a, const Dual& b) { return a = a * b; }
inline bool operator<(const Dual& a, const Dual& b) { return a.v < b.v; }
inline bool operator<=(const Dual& a, const Dual& b) { return a.v <= b.v; }
inline bool operator>(const Dual& a, const Dual& b) { return a.v > b.v; }
inline bool operator>=(const Dual& a, const Dual& b) { return a.v >= b.v; }
inline bool operator==(const Dual& a, const Dual& b) { return a.v == b.v; }

inline Dual sin(const Dual& a) { return dual_internal::Chain(std::sin(a.v), a, std::cos(a.v)); }
inline Dual cos(const Dual& a) { return dual_internal::Chain(std::cos(a.v), a, -std::sin(a.v)); }
inline Dual tan(const Dual& a) {
  const double t = std::tan(a.v);
  return dual_internal::Chain(t, a, 1.0 + t * t);
}
inline Dual exp(const Dual& a) {
  const double e = std::exp(a.v);
  return dual_internal::Chain(e, a, e);
}
inline Dual log(const Dual& a) { return dual_internal::Chain(std::log(a.v), a, 1.0 / a.v); }
inline Dual sqrt(const Dual& a) {
  const double s = std::sqrt(a.v);
  return dual_internal::Chain(s, a, s > 0.0 ? 0.5 / s : 0.0);
}
inline Dual abs(const Dual& a) {
  return dual_internal::Chain(std::abs(a.v), a, a.v > 0.0 ? 1.0 : (a.v < 0.0 ? -1.0 : 0.0));
}
inline Dual atan2(const Dual& y, const Dual& x) {
  const double r2 = x.v * x.v + y.v * y.v;
  if (r2 == 0.0) return Dual(0.0);
  return dual_internal::Combine(std::atan2(y.v, x.v), y, x.v / r2, x, -y.v / r2);
}
inline Dual pow(const Dual& a, const Dual& b) {
  const double p = std::pow(a.v, b.v);
  const double da = b.v == 0.0 ? 0.0 : b.v * std::pow(a.v, b.v - 1.0);
  // d/db a^b = a^b log a, only where a > 0 (a constant exponent needs none).
  bool b_moves = false;
  for (int k = 0; k < b.n; ++k) b_moves = b_moves || b.d[k] != 0.0;
  const double db = b_moves && a.v > 0.0 ? p * std::log(a.v) : 0.0;
  return dual_internal::Combine(p, a, da, b, db);
}

}  // namespace mdle::optimise

namespace mdle::automata {
/// Hypot over duals without the 0/0 of sqrt at the origin.
template <>
inline optimise::Dual ScalarTraits<optimise::Dual>::Hypot(const optimise::Dual& a,
                                                          const optimise::Dual& b) {
  return optimise::sqrt(a * a + b * b);
}
}  // namespace mdle::automata
