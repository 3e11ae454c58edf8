// The executor's Dormand–Prince (automata/integrator.h) against Boost.Odeint's
// runge_kutta_dopri5, an independent implementation of the same method, and
// against exact solutions: random smooth fields (linear systems with exact
// flows, stiff-ish linear systems, the unicycle, car and a declared trailer
// under random state feedback, van der Pol), random tolerances in
// [1e-12, 1e-6], horizons from 1e-9 s to 100 s, states from 1e-8 to 1e8.
#include "automata/integrator.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <boost/numeric/odeint.hpp>
#include <unsupported/Eigen/MatrixFunctions>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "automata/model.h"
#include "automata/plan_io.h"

namespace mdle::automata {
namespace {

namespace odeint = boost::numeric::odeint;
using State = std::vector<double>;
using Field = std::function<void(double, const double*, double*)>;

// A random initial-value problem; `exact` is set where the flow is known.
struct Problem {
  std::string label;
  int n = 0;
  Field field;
  std::function<void(double, double*)> exact;
  State x0;
  double horizon = 1, rtol = 1e-10, atol = 1e-12;
  Eigen::MatrixXd a;  // x' = a x, for the linear families
};

// How much the flow amplifies an error made along the way (a global error
// is local errors times this): max over s in [0, T] of ||exp(a s)||_inf for
// the linear families, sampled; 1 + T for the nonlinear ones (the position
// of a vehicle integrates its heading error over the horizon).
double Amplification(const Problem& p) {
  if (p.a.size() == 0) return 1 + p.horizon;
  double g = 1;
  for (int k = 1; k <= 64; ++k) {
    const Eigen::MatrixXd e = (p.a * (p.horizon * k / 64)).exp();
    g = std::max(g, e.cwiseAbs().rowwise().sum().maxCoeff());
  }
  return g;
}

double LogUniform(std::mt19937_64& rng, double lo, double hi) {
  return std::pow(10.0, std::uniform_real_distribution<double>(std::log10(lo), std::log10(hi))(rng));
}
double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

Eigen::MatrixXd RandomOrthogonal(std::mt19937_64& rng, int n) {
  std::normal_distribution<double> g;
  Eigen::MatrixXd m(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) m(i, j) = g(rng);
  return Eigen::HouseholderQR<Eigen::MatrixXd>(m).householderQ();
}

Field LinearField(const Eigen::MatrixXd& a) {
  return [a](double, const double* x, double* dx) {
    const int n = static_cast<int>(a.rows());
    for (int i = 0; i < n; ++i) {
      double s = 0;
      for (int j = 0; j < n; ++j) s += a(i, j) * x[j];
      dx[i] = s;
    }
  };
}

// x' = Q B Q^T x with B block diagonal of damped rotations [[l, w], [-w, l]]
// (and a 1x1 block l for odd n): a normal matrix whose flow is known in
// closed form. stiff: real eigenvalues spread over [-1000, -1].
Problem NormalLinear(std::mt19937_64& rng, bool stiff) {
  Problem p;
  p.n = std::uniform_int_distribution<int>(2, 4)(rng);
  p.label = stiff ? "stiff linear" : "normal linear";
  const int n = p.n;
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(n, n);
  std::vector<std::array<double, 3>> blocks;  // (lambda, omega, size) per block
  for (int i = 0; i < n;) {
    if (stiff || i + 1 == n || Uniform(rng, 0, 1) < 0.3) {
      const double l = stiff ? -LogUniform(rng, 1.0, 1000.0) : Uniform(rng, -1.0, 0.02);
      b(i, i) = l;
      blocks.push_back({l, 0.0, 1.0});
      i += 1;
    } else {
      const double l = Uniform(rng, -0.5, 0.02), w = Uniform(rng, 0.0, 3.0);
      b(i, i) = b(i + 1, i + 1) = l;
      b(i, i + 1) = w;
      b(i + 1, i) = -w;
      blocks.push_back({l, w, 2.0});
      i += 2;
    }
  }
  const Eigen::MatrixXd q = RandomOrthogonal(rng, n);
  p.a = q * b * q.transpose();
  p.field = LinearField(p.a);
  const double mag = LogUniform(rng, 1e-8, 1e8);
  Eigen::VectorXd x0(n);
  for (int i = 0; i < n; ++i) x0(i) = mag * Uniform(rng, -1.0, 1.0);
  p.x0.assign(x0.data(), x0.data() + n);
  const Eigen::VectorXd z0 = q.transpose() * x0;
  p.exact = [q, blocks, z0](double t, double* out) {
    Eigen::VectorXd z(z0.size());
    int k = 0;
    for (const auto& bl : blocks) {
      const double e = std::exp(bl[0] * t);
      if (bl[2] == 1) {
        z(k) = e * z0(k);
      } else {
        const double c = std::cos(bl[1] * t), s = std::sin(bl[1] * t);
        z(k) = e * (c * z0(k) + s * z0(k + 1));
        z(k + 1) = e * (-s * z0(k) + c * z0(k + 1));
      }
      k += static_cast<int>(bl[2]);
    }
    const Eigen::VectorXd x = q * z;
    for (int j = 0; j < x.size(); ++j) out[j] = x(j);
  };
  return p;
}

// x' = A x with a general (non-normal) random A; the flow by Eigen's matrix
// exponential.
Problem GeneralLinear(std::mt19937_64& rng) {
  Problem p;
  p.label = "general linear";
  p.n = std::uniform_int_distribution<int>(2, 4)(rng);
  std::normal_distribution<double> g(0.0, 0.4);
  Eigen::MatrixXd a(p.n, p.n);
  for (int i = 0; i < p.n; ++i)
    for (int j = 0; j < p.n; ++j) a(i, j) = g(rng);
  a -= 0.3 * Eigen::MatrixXd::Identity(p.n, p.n);
  p.a = a;
  p.field = LinearField(a);
  const double mag = LogUniform(rng, 1e-8, 1e8);
  Eigen::VectorXd x0(p.n);
  for (int i = 0; i < p.n; ++i) x0(i) = mag * Uniform(rng, -1.0, 1.0);
  p.x0.assign(x0.data(), x0.data() + p.n);
  p.exact = [a, x0](double t, double* out) {
    const Eigen::MatrixXd e = (a * t).exp();
    const Eigen::VectorXd x = e * x0;
    for (int j = 0; j < x.size(); ++j) out[j] = x(j);
  };
  return p;
}

// A model under random state feedback: the speed law v = v0 / (1 + c r^2)
// and a regulator of one state (index `reg`) towards a target, plus an
// open-loop time term (the executor's controls may read t).
Problem Feedback(std::mt19937_64& rng, std::shared_ptr<const Model> model, int reg, const std::string& label,
                 bool vector_field) {
  Problem p;
  p.label = label;
  p.n = model->num_states();
  const double v0 = Uniform(rng, -2.0, 2.0), c = LogUniform(rng, 1e-3, 1.0);
  const double k = Uniform(rng, 0.2, 3.0), target = Uniform(rng, -0.8, 0.8);
  const double amp = Uniform(rng, 0.0, 0.5), freq = Uniform(rng, 0.0, 4.0);
  const double pos = LogUniform(rng, 1e-6, 1e6);
  p.field = [model, reg, v0, c, k, target, amp, freq, vector_field](double t, const double* x, double* dx) {
    const int n = model->num_states();
    const double r2 = x[0] * x[0] + x[1] * x[1];
    const std::vector<double> u = {v0 / (1 + c * r2), -k * (x[reg] - target) + amp * std::sin(freq * t)};
    if (vector_field)
      EvaluateVectorField<double>(*model, std::span<const double>(x, n), std::span<const double>(u),
                                  std::span<double>(dx, n));
    else
      model->Derivative(std::span<const double>(x, n), u, std::span<double>(dx, n));
  };
  p.x0.assign(p.n, 0.0);
  p.x0[0] = pos * Uniform(rng, -1.0, 1.0);
  p.x0[1] = pos * Uniform(rng, -1.0, 1.0);
  for (int i = 2; i < p.n; ++i) p.x0[i] = Uniform(rng, -0.8, 0.8);
  return p;
}

constexpr const char* kTrailer =
    "model trailer(d = 1) {\n state x, y, theta, phi\n controls v, steer\n x' = v * cos(theta)\n"
    " y' = v * sin(theta)\n theta' = steer\n phi' = v / d * sin(theta - phi)\n}";

// Van der Pol, mu up to 5 (stiff-ish relaxation oscillations).
Problem VanDerPol(std::mt19937_64& rng) {
  Problem p;
  p.label = "van der Pol";
  p.n = 2;
  const double mu = LogUniform(rng, 0.1, 5.0);
  p.field = [mu](double, const double* x, double* dx) {
    dx[0] = x[1];
    dx[1] = mu * (1 - x[0] * x[0]) * x[1] - x[0];
  };
  p.x0 = {Uniform(rng, -2.5, 2.5), Uniform(rng, -2.5, 2.5)};
  return p;
}

// Problem `i` of a random sequence: every family, every tenth horizon 1e-9 s
// and every tenth 100 s (the stiff and nonlinear families capped shorter).
Problem RandomProblem(std::mt19937_64& rng, int i) {
  static const std::shared_ptr<const Model> unicycle = std::make_shared<Unicycle>();
  static const std::shared_ptr<const Model> car = std::make_shared<Car>(0.5);
  static const std::shared_ptr<const Model> trailer = ParseModelText(kTrailer, "trailer.mdle");
  Problem p;
  double cap = 100;
  switch (i % 7) {
    case 0: p = NormalLinear(rng, false); break;
    case 1: p = NormalLinear(rng, true), cap = 10; break;
    case 2: p = GeneralLinear(rng), cap = 10; break;
    case 3: p = Feedback(rng, unicycle, 2, "unicycle", false); break;
    case 4: p = Feedback(rng, car, 3, "car", false); break;
    case 5: p = Feedback(rng, trailer, 2, "trailer", true), cap = 50; break;
    default: p = VanDerPol(rng), cap = 20; break;
  }
  const int h = (i / 7) % 10;
  p.horizon = h == 0 ? 1e-9 : h == 1 ? cap : LogUniform(rng, 1e-9, cap);
  p.rtol = LogUniform(rng, 1e-12, 1e-6);
  p.atol = LogUniform(rng, 1e-12, 1e-6);
  char buf[160];
  std::snprintf(buf, sizeof buf, " (#%d, n %d, T %.6g, rtol %.3g, atol %.3g, |x0| %.3g)", i, p.n, p.horizon, p.rtol,
                p.atol, std::abs(p.x0[0]));
  p.label += buf;
  return p;
}

// Our integrator driven exactly as the executor's RunNumerical drives it:
// steps clipped to end at the horizon (SetTime), h *= clamp(0.9 err^-0.2,
// 0.2, 5). on_step(dp, tau, t1, last) after each accepted step.
struct OurRun {
  State end;
  State max_abs;            // per component, over x0 and every step end
  double max_eval_t = -1;   // latest time the field was evaluated at
  std::int64_t evals = 0, steps = 0;
  bool ok = true;
};

template <class OnStep>
OurRun DriveOurs(const Problem& p, OnStep&& on_step) {
  OurRun run;
  run.max_abs.assign(p.n, 0.0);
  for (int i = 0; i < p.n; ++i) run.max_abs[i] = std::abs(p.x0[i]);
  auto f = [&](double t, const double* x, double* dx) {
    ++run.evals;
    run.max_eval_t = std::max(run.max_eval_t, t);
    p.field(t, x, dx);
  };
  DormandPrince dp;
  dp.Resize(p.n);
  dp.Start(f, 0.0, p.x0.data());
  const double horizon = p.horizon;
  double h = dp.InitialStep(f, p.rtol, p.atol, horizon);
  for (;;) {
    const double tau = dp.t();
    bool last = false;
    if (tau + h >= horizon - 1e-3 * h) {
      h = horizon - tau;
      last = true;
    }
    const double err = dp.Attempt(f, h, p.rtol, p.atol);
    if (!(err <= 1.0)) {
      h *= std::isfinite(err) ? std::max(0.2, 0.9 * std::pow(err, -0.2)) : 0.2;
      if (h < 1e-14 * std::max(1.0, std::abs(tau))) {
        run.ok = false;
        return run;
      }
      continue;
    }
    dp.Accept();
    const double t1 = last ? horizon : tau + h;
    dp.SetTime(t1);
    ++run.steps;
    for (int i = 0; i < p.n; ++i) run.max_abs[i] = std::max(run.max_abs[i], std::abs(dp.y()[i]));
    on_step(dp, tau, t1, last);
    if (last || run.steps > 2'000'000) break;
    const double fac = err > 0 ? 0.9 * std::pow(err, -0.2) : 5.0;
    h *= std::clamp(fac, 0.2, 5.0);
  }
  run.end.assign(dp.y(), dp.y() + p.n);
  run.ok = run.ok && dp.t() == horizon;
  return run;
}

// Odeint's dense-output Dormand–Prince over [0, horizon] (integrate_adaptive).
State OdeintDense(const Problem& p, double rtol, double atol, double* max_eval_t) {
  State x = p.x0;
  auto sys = [&](const State& y, State& dy, double t) {
    *max_eval_t = std::max(*max_eval_t, t);
    p.field(t, y.data(), dy.data());
  };
  auto stepper = odeint::make_dense_output(atol, rtol, odeint::runge_kutta_dopri5<State>());
  odeint::integrate_adaptive(stepper, sys, x, 0.0, p.horizon, p.horizon / 100);
  return x;
}

// A tight reference where no exact flow is known: Odeint's controlled
// Runge–Kutta–Fehlberg 7(8), a different method.
State Reference(const Problem& p) {
  State x = p.x0;
  auto sys = [&](const State& y, State& dy, double t) { p.field(t, y.data(), dy.data()); };
  const double rtol = std::max(1e-15, p.rtol * 1e-4), atol = std::max(1e-18, p.atol * 1e-4);
  odeint::integrate_adaptive(odeint::make_controlled(atol, rtol, odeint::runge_kutta_fehlberg78<State>()), sys,
                             x, 0.0, p.horizon, p.horizon / 1000);
  return x;
}

// max_i |a_i - b_i| / (atol + rtol max|x_i|): the error in units of the tolerance.
double ErrorInTolerances(const State& a, const State& b, const State& max_abs, double rtol, double atol) {
  double e = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    e = std::max(e, std::abs(a[i] - b[i]) / (atol + rtol * max_abs[i]));
  return e;
}

constexpr int kProblems = 1400;

// Global errors stay within this many tolerances times the flow's
// amplification. The Dormand–Prince pair controls the local error of its
// 4th-order embedded solution per step and propagates the 5th-order one, so
// the global error is a small multiple of the tolerance, amplified by the flow
// (the worst figures are printed).
constexpr double kGlobalTolerances = 100;

// End states: ours and Odeint's against the exact flow (or the RKF78
// reference), and against each other; the dense output at random interior
// times against the exact flow; the clipped last step ends at the horizon.
TEST(DormandPrince, EndStatesMatchExactFlowAndOdeint) {
  std::mt19937_64 rng(20240515);
  double worst_ours = 0, worst_odeint = 0, worst_dense = 0;
  int past_horizon = 0, odeint_past = 0, exact_cases = 0;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < kProblems; ++i) {
    const Problem p = RandomProblem(rng, i);
    SCOPED_TRACE(p.label);
    double worst_step_dense = 0;
    State ex(p.n), dense(p.n);
    std::vector<State> dense_values;
    std::vector<double> dense_times;
    const OurRun run = DriveOurs(p, [&](const DormandPrince& dp, double tau, double t1, bool last) {
      if (last) {
        // The clipped step: Dense at the horizon is the step's end state.
        dp.Dense(t1, dense.data());
        for (int k = 0; k < p.n; ++k)
          EXPECT_NEAR(dense[k], dp.y()[k], 1e-13 * (std::abs(dp.y()[k]) + std::abs(dense[k])) + 1e-300);
        EXPECT_EQ(dp.t(), p.horizon);
        EXPECT_NEAR(dp.dense_t0() + dp.dense_h(), p.horizon, 2e-16 * p.horizon);
      }
      if (!p.exact || dense_times.size() > 400) return;
      for (int s = 0; s < 2; ++s) {
        const double t = tau + (t1 - tau) * unit(rng);
        dp.Dense(t, dense.data());
        dense_times.push_back(t);
        dense_values.push_back(dense);
      }
    });
    ASSERT_TRUE(run.ok) << "step size underflow";
    EXPECT_EQ(run.end.size(), static_cast<std::size_t>(p.n));
    // Field evaluations never past the horizon by more than one ulp: the
    // clipped step's stages read t + (T - t), which rounds to T or to the
    // double next above it when t < T / 2 (Sterbenz does not apply).
    EXPECT_LE(run.max_eval_t, std::nextafter(p.horizon, 2 * p.horizon));
    if (run.max_eval_t > p.horizon) ++past_horizon;

    State truth(p.n);
    if (p.exact) {
      ++exact_cases;
      p.exact(p.horizon, truth.data());
    } else {
      truth = Reference(p);
    }
    const double g = Amplification(p);
    const double e_ours = ErrorInTolerances(run.end, truth, run.max_abs, p.rtol, p.atol) / g;
    EXPECT_LE(e_ours, kGlobalTolerances) << "ours against the " << (p.exact ? "exact flow" : "RKF78 reference");
    worst_ours = std::max(worst_ours, e_ours);

    double odeint_max_t = -1;
    const State od = OdeintDense(p, p.rtol, p.atol, &odeint_max_t);
    const double e_odeint = ErrorInTolerances(od, truth, run.max_abs, p.rtol, p.atol) / g;
    // Odeint's integrate_adaptive clips its last step the same way (t + (T - t)).
    EXPECT_LE(odeint_max_t, std::nextafter(p.horizon, 2 * p.horizon));
    if (odeint_max_t > p.horizon) ++odeint_past;
    EXPECT_LE(e_odeint, kGlobalTolerances) << "Odeint against the " << (p.exact ? "exact flow" : "reference");
    worst_odeint = std::max(worst_odeint, e_odeint);
    EXPECT_LE(ErrorInTolerances(run.end, od, run.max_abs, p.rtol, p.atol) / g, 2 * kGlobalTolerances)
        << "ours against Odeint";

    for (std::size_t s = 0; s < dense_times.size(); ++s) {
      p.exact(dense_times[s], ex.data());
      const double e = ErrorInTolerances(dense_values[s], ex, run.max_abs, p.rtol, p.atol) / g;
      EXPECT_LE(e, kGlobalTolerances) << "dense output at t = " << dense_times[s];
      worst_step_dense = std::max(worst_step_dense, e);
    }
    worst_dense = std::max(worst_dense, worst_step_dense);
  }
  EXPECT_GE(exact_cases, kProblems * 3 / 7);
  std::printf("worst global error in tolerances: ours %.3g, Odeint %.3g, dense output %.3g; "
              "%d (ours) and %d (Odeint) of %d runs evaluated the field one ulp past the horizon\n",
              worst_ours, worst_odeint, worst_dense, past_horizon, odeint_past, kProblems);
}

// One step of ours against one step of Odeint's runge_kutta_dopri5 from the
// same state with the same h: the same tableau and continuous extension
// written independently, so the end state, the error estimate and the dense
// output agree to rounding.
TEST(DormandPrince, StepAgreesWithOdeintStep) {
  constexpr double kDenseTolerances = 5;
  std::mt19937_64 rng(7);
  int accepted = 0;
  double worst_apart = 0, worst_ours = 0, worst_odeint = 0, sum_ours = 0, sum_odeint = 0;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < 1400; ++i) {
    const Problem p = RandomProblem(rng, i);
    SCOPED_TRACE(p.label);
    const int n = p.n;
    const double t0 = Uniform(rng, 0.0, 5.0);
    const double h = LogUniform(rng, 1e-9, 1.0);
    // Rounding scales with the largest stage derivative (large when h is
    // far beyond the stability limit of a stiff system), recorded on both sides.
    double scale_k = 0;
    auto f = [&](double t, const double* x, double* dx) {
      p.field(t, x, dx);
      for (int k = 0; k < n; ++k) scale_k = std::max(scale_k, std::abs(dx[k]));
    };
    DormandPrince dp;
    dp.Resize(n);
    dp.Start(f, t0, p.x0.data());
    const double err = dp.Attempt(f, h, p.rtol, p.atol);

    odeint::runge_kutta_dopri5<State> rk;
    auto sys = [&](const State& y, State& dy, double t) {
      p.field(t, y.data(), dy.data());
      for (int k = 0; k < n; ++k) scale_k = std::max(scale_k, std::abs(dy[k]));
    };
    State x_old = p.x0, dx_old(n), x_new(n), dx_new(n), xerr(n);
    sys(x_old, dx_old, t0);
    rk.do_step(sys, x_old, dx_old, t0, x_new, dx_new, h, xerr);

    double odeint_err = 0;
    for (int k = 0; k < n; ++k) {
      const double bound = 1e-14 * (std::abs(x_old[k]) + std::abs(x_new[k]) + 50 * h * scale_k) + 1e-300;
      EXPECT_NEAR(dp.y_trial()[k], x_new[k], bound) << "component " << k;
      const double sc = p.atol + p.rtol * std::max(std::abs(x_old[k]), std::abs(x_new[k]));
      odeint_err += (xerr[k] / sc) * (xerr[k] / sc);
    }
    odeint_err = std::sqrt(odeint_err / n);
    // The error estimate: the same embedded difference, as ours' RMS norm.
    EXPECT_NEAR(err, odeint_err, 1e-9 * odeint_err + 1e-14 * h * scale_k / p.atol);

    dp.Accept();
    EXPECT_EQ(dp.t(), t0 + h);
    // The two continuous extensions are different 4th-order interpolants
    // (ours Hairer's contd5 coefficients, Odeint's Shampine's b_i(theta))
    // that coincide at theta = 0, 1/2 and 1: there they agree to rounding.
    State ours(n), theirs(n), truth(n);
    for (const double th : {0.0, 0.5, 1.0}) {
      const double t = th == 1.0 ? t0 + h : t0 + th * h;
      dp.Dense(t, ours.data());
      rk.calc_state(t, theirs, x_old, dx_old, t0, x_new, dx_new, t0 + h);
      for (int k = 0; k < n; ++k)
        EXPECT_NEAR(ours[k], theirs[k], 1e-14 * (std::abs(x_old[k]) + std::abs(x_new[k]) + 50 * h * scale_k) + 1e-300)
            << "dense output at theta " << th << ", component " << k;
    }
    // Elsewhere, on a step the controller accepts, both are within a few
    // tolerances of each other and (linear families) of the exact flow.
    if (!(err <= 1.0)) continue;
    ++accepted;
    for (int s = 0; s < 20; ++s) {
      const double t = t0 + h * unit(rng);
      dp.Dense(t, ours.data());
      rk.calc_state(t, theirs, x_old, dx_old, t0, x_new, dx_new, t0 + h);
      if (p.exact) p.exact(t - t0, truth.data());  // the linear families are autonomous
      for (int k = 0; k < n; ++k) {
        const double sc = p.atol + p.rtol * std::max(std::abs(x_old[k]), std::abs(x_new[k]));
        const double d = std::abs(ours[k] - theirs[k]) / sc;
        worst_apart = std::max(worst_apart, d);
        EXPECT_LE(d, kDenseTolerances) << "dense outputs apart at theta " << (t - t0) / h << ", component " << k;
        if (!p.exact) continue;
        const double eo = std::abs(ours[k] - truth[k]) / sc, et = std::abs(theirs[k] - truth[k]) / sc;
        EXPECT_LE(eo, kDenseTolerances);
        EXPECT_LE(et, kDenseTolerances);
        worst_ours = std::max(worst_ours, eo);
        worst_odeint = std::max(worst_odeint, et);
        sum_ours += eo;
        sum_odeint += et;
      }
    }
  }
  EXPECT_GE(accepted, 300);
  std::printf("%d accepted steps: dense outputs at most %.3g tolerances apart; interpolation error against "
              "the exact flow at most %.3g (ours), %.3g (Odeint) tolerances, mean ratio ours/Odeint %.3g\n",
              accepted, worst_apart, worst_ours, worst_odeint, sum_odeint > 0 ? sum_ours / sum_odeint : 0.0);
}

// DenseEnclose encloses Dense (and the real interpolating polynomial, in
// long double) at 1000 points of each step checked: over the whole step,
// over each of 1000 consecutive check intervals, and at the point itself.
TEST(DormandPrince, DenseEncloseContainsDense) {
  std::mt19937_64 rng(99);
  std::int64_t checked_steps = 0;
  for (int i = 0; i < 350; ++i) {
    const Problem p = RandomProblem(rng, i);
    SCOPED_TRACE(p.label);
    const int n = p.n;
    std::vector<interval::Interval> whole(n), part(n), point(n);
    State x(n), coef(5 * n);
    int steps = 0;
    const OurRun run = DriveOurs(p, [&](const DormandPrince& dp, double tau, double t1, bool last) {
      if (++steps > 12 && !last) return;
      ++checked_steps;
      dp.DenseEnclose(tau, t1, whole.data());
      dp.DenseCoefficients(coef.data());
      constexpr int kPoints = 1000;
      double prev = tau;
      int failures = 0;
      for (int s = 0; s <= kPoints && failures < 5; ++s) {
        const double t = s == kPoints ? t1 : tau + (t1 - tau) * s / kPoints;
        dp.Dense(t, x.data());
        if (s > 0) dp.DenseEnclose(prev, t, part.data());
        dp.DenseEnclose(t, t, point.data());
        const long double th = static_cast<long double>(dp.dense_h()) > 0
                                   ? (static_cast<long double>(t) - dp.dense_t0()) / dp.dense_h()
                                   : 1.0L;
        for (int k = 0; k < n; ++k) {
          const long double r1 = coef[k], r2 = coef[n + k], r3 = coef[2 * n + k], r4 = coef[3 * n + k],
                            r5 = coef[4 * n + k];
          const long double real = r1 + th * (r2 + (1 - th) * (r3 + th * (r4 + (1 - th) * r5)));
          const bool ok = whole[k].lo() <= x[k] && x[k] <= whole[k].hi() &&
                          (s == 0 || (part[k].lo() <= x[k] && x[k] <= part[k].hi())) &&
                          point[k].lo() <= x[k] && x[k] <= point[k].hi() && point[k].lo() <= real &&
                          real <= point[k].hi() && whole[k].lo() <= real && real <= whole[k].hi();
          if (!ok) {
            ++failures;
            ADD_FAILURE() << "step [" << tau << ", " << t1 << "] t " << t << " component " << k << ": Dense "
                          << x[k] << ", real " << static_cast<double>(real) << ", step box [" << whole[k].lo()
                          << ", " << whole[k].hi() << "], check box [" << part[k].lo() << ", " << part[k].hi()
                          << "], point box [" << point[k].lo() << ", " << point[k].hi() << "]";
          }
        }
        prev = t;
      }
      // The point enclosure is tight: a few ulps of the terms, never the whole step's box.
      for (int k = 0; k < n; ++k) {
        const double scale = std::abs(coef[k]) + std::abs(coef[n + k]) + std::abs(coef[2 * n + k]) +
                             std::abs(coef[3 * n + k]) + std::abs(coef[4 * n + k]);
        EXPECT_LE(point[k].hi() - point[k].lo(), 1e-14 * scale + 1e-300);
      }
    });
    ASSERT_TRUE(run.ok);
  }
  EXPECT_GE(checked_steps, 350);
}

}  // namespace
// The inverse of a step: a Dormand-Prince step of a car (4 states, its
// stage controls drawn at random per stage, as a sensor-feedback atom's are)
// taken forward by DormandPrince::Attempt and then inverted lands on the
// step's start to rounding, on 2,000 random steps. The field is written here
// (the bicycle kinematics), not taken from the model library.
TEST(DormandPrince, InvertedStepReturnsToItsStart) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  constexpr double L = 0.5;
  double worst = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    std::array<std::array<double, 2>, 7> u{};
    for (auto& s : u) s = {U(rng), 0.6 * U(rng)};
    const double h = 0.01 + 0.4 * (0.5 + 0.5 * U(rng));
    State y0{5 * U(rng), 5 * U(rng), 3 * U(rng), 0.6 * U(rng)};
    auto car = [&](const std::array<double, 2>& c, const double* x, double* d) {
      d[0] = c[0] * std::cos(x[2]);
      d[1] = c[0] * std::sin(x[2]);
      d[2] = c[0] * std::tan(x[3]) / L;
      d[3] = c[1];
    };
    // Forward: Attempt calls the field for k1 (Start), k2..k6, then k7.
    int call = 0;
    auto forward = [&](double, const double* x, double* d) { car(u[std::min(call++, 6)], x, d); };
    DormandPrince dp;
    dp.Resize(4);
    dp.Start(forward, 0.0, y0.data());
    (void)dp.Attempt(forward, h, 1e-13, 1e-15);
    const State z(dp.y_trial(), dp.y_trial() + 4);
    auto stage = [&](int i, const double* x, double* d) { car(u[i], x, d); };
    State y(4);
    ASSERT_TRUE(InvertDormandPrinceStep(stage, 4, h, z.data(), y.data()));
    for (int i = 0; i < 4; ++i) worst = std::max(worst, std::abs(y[i] - y0[i]) / std::max(1.0, std::abs(y0[i])));
  }
  // Rounding of the step and of its inversion (a few hundred ulps at most).
  EXPECT_LT(worst, 1e-13);
}

}  // namespace mdle::automata
