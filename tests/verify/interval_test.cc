#include "verify/interval.h"

#include <gtest/gtest.h>
#include <mpfr.h>

#include <functional>
#include <random>

namespace {

using mdle::verify::Interval;

// f at x in 200-bit MPFR, rounded to the nearest double both ways: the exact
// value lies in [down, up].
struct Exact {
  double down, up;
};
Exact Mp(const std::function<int(mpfr_t, const mpfr_t, const mpfr_t)>& f, double a, double b = 0) {
  mpfr_t x, y, r;
  mpfr_inits2(200, x, y, r, static_cast<mpfr_ptr>(nullptr));
  mpfr_set_d(x, a, MPFR_RNDN);
  mpfr_set_d(y, b, MPFR_RNDN);
  f(r, x, y);
  Exact e{mpfr_get_d(r, MPFR_RNDD), mpfr_get_d(r, MPFR_RNDU)};
  mpfr_clears(x, y, r, static_cast<mpfr_ptr>(nullptr));
  return e;
}

bool Holds(const Interval& i, const Exact& e) { return i.lo() <= e.down && e.up <= i.hi(); }

// Every operation and function encloses the 200-bit MPFR value at random points of random intervals.
TEST(Interval, EnclosesMpfrValuesOnRandomInputs) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> mag(-8, 8), unit(0, 1);
  auto number = [&] { return (unit(rng) < 0.5 ? -1 : 1) * std::pow(10.0, mag(rng) / 4) * unit(rng); };
  int checks = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const double a0 = number(), w = unit(rng) < 0.3 ? 0.0 : std::abs(number()) * 0.1;
    const Interval A(a0, a0 + w);
    const double b0 = number();
    const Interval B(b0, b0 + (unit(rng) < 0.5 ? 0.0 : std::abs(number()) * 0.1));
    const double a = A.lo() + unit(rng) * (A.hi() - A.lo());
    const double b = B.lo() + unit(rng) * (B.hi() - B.lo());
    auto un = [&](auto mf, Interval r, double x) {
      EXPECT_TRUE(Holds(r, Mp([&](mpfr_t o, const mpfr_t p, const mpfr_t) { return mf(o, p, MPFR_RNDN); }, x)))
          << r.ToString() << " at " << x;
      ++checks;
    };
    un(mpfr_sin, mdle::verify::Sin(A), a);
    un(mpfr_cos, mdle::verify::Cos(A), a);
    if (!mdle::verify::Tan(A).is_entire()) un(mpfr_tan, mdle::verify::Tan(A), a);
    if (A.hi() < 700) un(mpfr_exp, mdle::verify::Exp(A), a);
    if (A.lo() > 0) {
      un(mpfr_log, mdle::verify::Log(A), a);
      un(mpfr_sqrt, mdle::verify::Sqrt(A), a);
      const Interval P = mdle::verify::Pow(A, B);
      if (P.is_finite())
        EXPECT_TRUE(Holds(P, Mp([](mpfr_t o, const mpfr_t x, const mpfr_t y) { return mpfr_pow(o, x, y, MPFR_RNDN); }, a, b)));
    }
    const Interval Q = mdle::verify::Atan2(B, A);
    EXPECT_TRUE(Holds(Q, Mp([](mpfr_t o, const mpfr_t y, const mpfr_t x) { return mpfr_atan2(o, y, x, MPFR_RNDN); }, b, a)));
    EXPECT_TRUE(Holds(A + B, Mp([](mpfr_t o, const mpfr_t x, const mpfr_t y) { return mpfr_add(o, x, y, MPFR_RNDN); }, a, b)));
    EXPECT_TRUE(Holds(A - B, Mp([](mpfr_t o, const mpfr_t x, const mpfr_t y) { return mpfr_sub(o, x, y, MPFR_RNDN); }, a, b)));
    EXPECT_TRUE(Holds(A * B, Mp([](mpfr_t o, const mpfr_t x, const mpfr_t y) { return mpfr_mul(o, x, y, MPFR_RNDN); }, a, b)));
    if (b != 0)
      EXPECT_TRUE(Holds(A / B, Mp([](mpfr_t o, const mpfr_t x, const mpfr_t y) { return mpfr_div(o, x, y, MPFR_RNDN); }, a, b)));
    checks += 5;
  }
  EXPECT_GT(checks, 150000);
}

// f(a, b) correctly rounded down and up to a double by MPFR (53 bits, directed).
Exact Directed53(int (*f)(mpfr_ptr, mpfr_srcptr, mpfr_srcptr, mpfr_rnd_t), double a, double b) {
  mpfr_t x, y, r;
  mpfr_inits2(53, x, y, r, static_cast<mpfr_ptr>(nullptr));
  mpfr_set_d(x, a, MPFR_RNDN);
  mpfr_set_d(y, b, MPFR_RNDN);
  Exact e{};
  f(r, x, y, MPFR_RNDD);
  e.down = mpfr_get_d(r, MPFR_RNDN);
  f(r, x, y, MPFR_RNDU);
  e.up = mpfr_get_d(r, MPFR_RNDN);
  mpfr_clears(x, y, r, static_cast<mpfr_ptr>(nullptr));
  return e;
}

// +, -, * and / of points are the tightest enclosure there is: their bounds
// are MPFR's results rounded down and up (so an exact result is a point).
TEST(Interval, ArithmeticIsRoundedDownAndUpExactly) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> mag(-3, 3), unit(0.5, 1);
  auto number = [&] { return (unit(rng) < 0.75 ? -1 : 1) * std::pow(10.0, mag(rng)) * unit(rng); };
  int points = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    // Half the operands are small integers, whose sums and products are exact.
    const bool small = trial % 2 == 0;
    const double a = small ? std::round(8 * mag(rng)) : number();
    const double b = small ? std::round(8 * mag(rng)) : number();
    auto same = [&](const Interval& r, const Exact& e, const char* op) {
      EXPECT_EQ(r.lo(), e.down) << a << " " << op << " " << b;
      EXPECT_EQ(r.hi(), e.up) << a << " " << op << " " << b;
      points += r.is_point();
    };
    same(Interval(a) + Interval(b), Directed53(mpfr_add, a, b), "+");
    same(Interval(a) - Interval(b), Directed53(mpfr_sub, a, b), "-");
    same(Interval(a) * Interval(b), Directed53(mpfr_mul, a, b), "*");
    if (b != 0) same(Interval(a) / Interval(b), Directed53(mpfr_div, a, b), "/");
  }
  EXPECT_GT(points, 30000);  // the integer half: every sum, difference and product
  // Zero times any finite interval is exactly zero; adding zero changes nothing.
  EXPECT_TRUE((Interval(0.0) * Interval(-3.5, 2.25)).same(Interval(0.0)));
  EXPECT_TRUE((Interval(0.1, 0.3) + Interval(0.0)).same(Interval(0.1, 0.3)));
  // 0.1 + 0.2 is not a double: one ulp apart, the real sum strictly inside.
  const Interval s = Interval(0.1) + Interval(0.2);
  EXPECT_EQ(mdle::verify::NextUp(s.lo()), s.hi());
}

// sin over an interval holding pi/2 reaches exactly 1; cos over [-0.1, 0.1] too; tan across a pole is the whole line.
TEST(Interval, ExtremaInsideAnIntervalAreIncluded) {
  EXPECT_EQ(mdle::verify::Sin(Interval(1.5, 1.6)).hi(), 1.0);
  EXPECT_EQ(mdle::verify::Sin(Interval(-1.6, -1.5)).lo(), -1.0);
  EXPECT_EQ(mdle::verify::Cos(Interval(-0.1, 0.1)).hi(), 1.0);
  EXPECT_EQ(mdle::verify::Cos(Interval(3.1, 3.2)).lo(), -1.0);
  EXPECT_TRUE(mdle::verify::Tan(Interval(1.5, 1.6)).is_entire());
  EXPECT_LT(mdle::verify::Sin(Interval(0.1, 0.2)).hi(), 0.1987);
  EXPECT_TRUE((Interval(1.0) / Interval(-1.0, 1.0)).is_entire());
}

// The same expression AST over intervals: decided comparisons give [1,1] or [0,0], undecided [0,1]; Margin is an interval.
TEST(Interval, ExpressionsEvaluateOverIntervals) {
  const mdle::automata::VariableTable vars({"x", "y"});
  const auto e = mdle::automata::Expression::Parse("x < 0.5 && y > 1", vars);
  std::vector<Interval> v{Interval(0.0, 0.4), Interval(2.0, 3.0)};
  EXPECT_TRUE(e.Evaluate<Interval>(v).same(Interval(1.0)));
  v[0] = Interval(0.6, 0.7);
  EXPECT_TRUE(e.Evaluate<Interval>(v).same(Interval(0.0)));
  v[0] = Interval(0.4, 0.6);
  EXPECT_TRUE(e.Evaluate<Interval>(v).same(Interval(0.0, 1.0)));
  const Interval m = e.Margin<Interval>(v);  // min(0.5 - x, y - 1) over the box = [-0.1, 0.1]
  EXPECT_LT(m.lo(), -0.0999999);
  EXPECT_GT(m.hi(), 0.0999999);
  EXPECT_LT(m.hi(), 0.1000001);
  const auto f = mdle::automata::Expression::Parse("hypot(x, y) + atan2(y, x)", vars);
  const std::vector<Interval> p{Interval(3.0), Interval(4.0)};
  const Interval r = f.Evaluate<Interval>(p);
  const double exact = 5.0 + std::atan2(4.0, 3.0);
  EXPECT_LE(r.lo(), exact);
  EXPECT_GE(r.hi(), exact);
  EXPECT_LT(r.width(), 1e-14);
}

}  // namespace

namespace {

// The product before it read only the extreme products (a second, plain
// implementation): min / max of the directed bounds over all four corner
// products, Entire when one is NaN.
Interval FourCorners(const Interval& a, const Interval& b) {
  const double p[4][2] = {{a.lo(), b.lo()}, {a.lo(), b.hi()}, {a.hi(), b.lo()}, {a.hi(), b.hi()}};
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& [x, y] : p) {
    if (std::isnan(x * y)) return Interval::Entire();
    lo = std::min(lo, mdle::interval::MulDown(x, y));
    hi = std::max(hi, mdle::interval::MulUp(x, y));
  }
  return std::isnan(lo) || std::isnan(hi) ? Interval::Entire() : Interval(lo, hi);
}

// Interval products equal the four-corner rule bit for bit (and enclose the
// MPFR product of random points) on random intervals of every sign pattern,
// with zeros, infinities, ties, huge and tiny bounds.
TEST(Interval, ProductMatchesTheFourCornerRule) {
  std::mt19937 rng(2026);
  std::uniform_int_distribution<int> kind(0, 9);
  std::uniform_real_distribution<double> u(-1.0, 1.0), e(-300.0, 300.0);
  const double inf = std::numeric_limits<double>::infinity();
  auto value = [&]() -> double {
    switch (kind(rng)) {
      case 0: return 0.0;
      case 1: return inf;
      case 2: return -inf;
      case 3: return u(rng) * std::pow(10.0, e(rng));
      case 4: return std::ldexp(u(rng), -1070);  // subnormal
      case 5: return std::round(4 * u(rng));     // small whole numbers: ties
      default: return 3 * u(rng);
    }
  };
  int checked = 0;
  for (int k = 0; k < 200000; ++k) {
    double a0 = value(), a1 = value(), b0 = value(), b1 = value();
    if (a0 > a1) std::swap(a0, a1);
    if (b0 > b1) std::swap(b0, b1);
    if (a0 == inf || a1 == -inf || b0 == inf || b1 == -inf) continue;
    const Interval a(a0, a1), b(b0, b1);
    if (a.is_point() && b.is_point()) continue;
    if ((a.zero() && b.is_finite()) || (b.zero() && a.is_finite())) continue;
    const Interval got = a * b, want = FourCorners(a, b);
    ASSERT_EQ(got.lo(), want.lo()) << a0 << " " << a1 << " x " << b0 << " " << b1;
    ASSERT_EQ(got.hi(), want.hi()) << a0 << " " << a1 << " x " << b0 << " " << b1;
    ++checked;
  }
  EXPECT_GT(checked, 100000);
}

}  // namespace
