// One table of scaling problems with known answers that every backend runs
// (OMPL's sanityChecks() is the model). The optima are computed here, in
// closed form or by a dense one-dimensional search, sharing no code with
// optimise/. A backend may fail a row only by saying so with a status: an
// answer called optimal or locally optimal must have the closed-form Pi.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "automata/model.h"
#include "optimise/backend.h"
#include "optimise/optimise.h"
#include "tests/optimise/problems.h"

namespace {

using namespace mdle::optimise;
using mdle::optimise::testing::MakeAtom;
using mdle::optimise::testing::UnicycleProblem;

constexpr double kPi = std::numbers::pi;
constexpr double kLambda = 0.1;

ScalingProblem Unicycle(std::vector<int> word, Target target) {
  return UnicycleProblem(std::move(word), target, /*arc=*/true);
}

// Minimum of f over [a, b] by dense sampling, then golden-section refinement.
double MinOver(const std::function<double(double)>& f, double a, double b) {
  const int n = 20000;
  double best = a, fb = f(a);
  for (int i = 1; i <= n; ++i) {
    const double x = a + (b - a) * i / n;
    if (f(x) < fb) fb = f(x), best = x;
  }
  double lo = std::max(a, best - (b - a) / n), hi = std::min(b, best + (b - a) / n);
  for (int k = 0; k < 100; ++k) {
    const double m1 = lo + (hi - lo) * 0.381966, m2 = hi - (hi - lo) * 0.381966;
    (f(m1) < f(m2) ? hi : lo) = f(m1) < f(m2) ? m2 : m1;
  }
  return f(0.5 * (lo + hi));
}

struct Row {
  std::string name;
  ScalingProblem problem;
  std::optional<double> pi;  // the optimum; nullopt: no scaling reaches the target
  bool needs_answer = true;  // SLSQP and Ipopt must find it (COBYLA may say it cannot)
};

std::vector<Row> Table() {
  std::vector<Row> rows;
  const double a34 = std::atan2(4.0, 3.0);
  // turn-go to (3, 4): turn atan2(4, 3) at 1.5 rad/s, drive 5 m at 1 m/s
  // (turning the other way round and reversing takes (pi - 0.93) / 1.5 more).
  rows.push_back({"turn-go", Unicycle({0, 1}, {3, 4}), a34 / 1.5 + 5 + 2 * kLambda});
  // turn-go-turn to (3, 4, 0): the same there, then turn back.
  rows.push_back({"turn-go-turn", Unicycle({0, 1, 0}, {3, 4, 0.0}), 2 * a34 / 1.5 + 5 + 3 * kLambda});
  // go-turn-go to (2, 2): turning costs the same anywhere, so the first go
  // is dropped (beta = 0): a degenerate scaling at its bound.
  {
    const double t = std::min(
        kPi / 4 / 1.5 + std::sqrt(8.0) + 2 * kLambda,
        MinOver([](double x1) { return x1 + std::atan2(2.0, 2.0 - x1) / 1.5 + std::hypot(2.0 - x1, 2.0); },
                1e-9, 2.0) + 3 * kLambda);
    rows.push_back({"go-turn-go", Unicycle({1, 0, 1}, {2, 2}), t});
  }
  // arc-go to (3, 4): along the unit circle about (0, 1) through psi, then
  // the tangent to the target: |target - P(psi)| with P = (sin psi, 1 - cos psi)
  // and the heading psi pointing at it.
  {
    const double cx = 3, cy = 4 - 1;  // target about the centre
    const double d = std::hypot(cx, cy), L = std::sqrt(d * d - 1);
    // The tangent point's direction from the centre is the target's
    // direction less the angle whose cosine is 1 / d; psi = that + pi / 2.
    const double psi = std::atan2(cy, cx) - std::acos(1 / d) + kPi / 2;
    rows.push_back({"arc-go", Unicycle({2, 1}, {3, 4}), psi + L + 2 * kLambda});
  }
  // Straight ahead: the turn drops to beta = 0 (a scaling at its bound).
  rows.push_back({"straight-ahead", Unicycle({0, 1}, {3, 0}), 3.0 + kLambda});
  // The straight run needs beta exactly at beta_max = 5.
  {
    ScalingProblem p = Unicycle({0, 1}, {3, 4});
    p.beta_max = 5;
    rows.push_back({"at-reach", p, a34 / 1.5 + 5 + 2 * kLambda});
  }
  // The target is the start: nothing to do, Pi = 0 (proven: "optimal").
  rows.push_back({"target-is-start", Unicycle({0, 1}, {0, 0}), 0.0});
  // Beyond reach with beta_max 2: 5 m away, at most 2 m of straight.
  {
    ScalingProblem p = Unicycle({0, 1}, {3, 4});
    p.beta_max = 2;
    rows.push_back({"out-of-reach", p, std::nullopt});
  }
  // Disks that do not join start and target.
  {
    ScalingProblem p = Unicycle({0, 1}, {3, 4});
    p.disks = {{{0, 0}, 1.0}, {{3, 4}, 1.0}};
    rows.push_back({"disjoint-disks", p, std::nullopt});
  }
  // Three equalities, two variables: straight to (2, 0, 0) is reachable
  // (least squares finds the exact answer), to (2, 0, 1) is not.
  rows.push_back({"pose-by-one-atom", Unicycle({1}, {2, 0, 0.0}), 2.0 + kLambda});
  rows.push_back({"pose-by-one-atom-unreachable", Unicycle({1}, {2, 0, 1.0}), std::nullopt});
  return rows;
}

TEST(Conformance, EveryBackendOnTheTable) {
  for (const auto& backend : BackendNames()) {
    for (const Row& row : Table()) {
      OptimiseOptions o;
      o.backend = backend;
      o.starts = 4;  // the table's optima are found from few starts; the sanitizer build is slow
      const ScalingResult r = OptimiseScaling(row.problem, o);
      const std::string what = backend + " / " + row.name + ": " + to_string(r.status) + " " + r.message;
      if (!row.pi) {
        // No scaling reaches the target: never an answer.
        EXPECT_FALSE(r.answer) << what;
        EXPECT_TRUE(r.status == Status::kInfeasible || r.status == Status::kIterationLimit) << what;
        continue;
      }
      if (r.ok()) {
        // An answer called (locally) optimal has the optimum's Pi, reaches
        // the target, and carries a KKT residual mdle measured.
        EXPECT_NEAR(r.performance, *row.pi, 1e-6 * std::max(1.0, *row.pi)) << what;
        EXPECT_LE(r.kkt_residual, o.kkt_tolerance) << what;
        EXPECT_LE(r.miss, row.problem.target.tolerance) << what;
      } else {
        EXPECT_TRUE(backend == "nlopt-cobyla" || !row.needs_answer) << what;
        EXPECT_NE(r.status, Status::kBackendUnavailable) << what;
      }
      if (*row.pi == 0.0) EXPECT_EQ(r.status, Status::kOptimal) << what;
      // Words with a closed form are proven at their optimum; others are not.
      if (r.ok() && (row.name == "turn-go" || row.name == "turn-go-turn"))
        EXPECT_EQ(r.status, Status::kOptimal) << what;
      if (row.name == "go-turn-go" || row.name == "arc-go") EXPECT_NE(r.status, Status::kOptimal) << what;
      // Never better than the optimum (that would be a wrong model or check).
      if (r.answer) EXPECT_GE(r.performance, *row.pi - 1e-6 * std::max(1.0, *row.pi)) << what;
    }
  }
}

// Parallel parking by reverse arcs: the car (wheelbase 0.5, |v|, |steer
// rate| <= 1) from (0, 0, 0, 0) to (1, 0.5, 0) by [steer, drive] x 3. The
// symmetric S (steer to phi, arc, steer to -phi, arc back to heading 0,
// straighten) is one feasible answer, so the optimum is at most its time;
// every backend either beats or meets it with an answer at the target, or
// says with a status that it cannot.
TEST(Conformance, CarParallelParkingEveryBackend) {
  const double phi = std::atan(0.5 / 0.625), delta = 2 * std::atan(0.5);
  const double symmetric = phi + 2 * phi + 2 * 0.625 * delta;
  for (const auto& backend : BackendNames()) {
    const ScalingProblem p = mdle::optimise::testing::CarParallelParkProblem();
    OptimiseOptions o;
    o.backend = backend;
    o.time_limit_s = 10;
    const ScalingResult r = OptimiseScaling(p, o);
    if (!r.answer) {
      EXPECT_TRUE(r.status == Status::kIterationLimit || r.status == Status::kTimeLimit ||
                  r.status == Status::kInfeasible) << backend << ": " << to_string(r.status);
      continue;
    }
    EXPECT_LE(r.miss, p.target.tolerance) << backend;
    EXPECT_NEAR(std::remainder(r.final_state[2], 2 * kPi), 0.0, 1e-6) << backend;
    if (r.ok()) EXPECT_LE(r.duration, symmetric + 1e-6) << backend;
    EXPECT_NE(r.status, Status::kOptimal) << backend << ": no closed form for the car";
  }
}

// The plan as written is a start: the answer is never worse than it.
TEST(Conformance, NeverWorseThanThePlanAsWritten) {
  for (const auto& backend : BackendNames()) {
    // [turn, straight] scaled as written: turn 0.9273 / 1.5 s at alpha 1.5,
    // straight 5 s: exactly the optimum, which every backend must keep.
    ScalingProblem p = Unicycle({0, 1}, {3, 4});
    p.written_alpha = {1.5, 1.0};
    p.written_beta = {std::atan2(4.0, 3.0) / 1.5, 5.0};
    OptimiseOptions o;
    o.backend = backend;
    o.starts = 1;  // the plan as written only
    o.max_iterations = 1;
    const ScalingResult r = OptimiseScaling(p, o);
    ASSERT_TRUE(r.answer) << backend << ": " << r.message;
    EXPECT_LE(r.performance, std::atan2(4.0, 3.0) / 1.5 + 5 + 2 * kLambda + 1e-9) << backend;
  }
}

// Random targets for the unicycle's [turn, straight]: the closed form
// |bearing| / 1.5 + distance, over either sign of drive, is matched by the
// answer of SLSQP and Ipopt whenever they call it locally optimal; and no
// answer ever beats it.
TEST(Conformance, RandomTurnGoTargets) {
  std::mt19937 rng(14);
  std::uniform_real_distribution<double> u(-6, 6);
  for (const char* backend : {"nlopt", "ipopt"}) {
    int matched = 0;
    for (int k = 0; k < 12; ++k) {
      const double x = u(rng), y = u(rng);
      if (std::hypot(x, y) < 0.1) continue;
      const double b = std::atan2(y, x);
      const double rev = std::remainder(b - kPi, 2 * kPi);
      const double pi = std::min(std::abs(b), std::abs(rev)) / 1.5 + std::hypot(x, y) + 2 * kLambda;
      OptimiseOptions o;
      o.backend = backend;
      const ScalingResult r = OptimiseScaling(Unicycle({0, 1}, {x, y}), o);
      ASSERT_TRUE(r.answer) << backend << " to " << x << ", " << y << ": " << r.message;
      EXPECT_GE(r.performance, pi - 1e-6) << backend << " to " << x << ", " << y;
      if (r.ok() && std::abs(r.performance - pi) < 1e-6) {
        ++matched;
        EXPECT_EQ(r.status, Status::kOptimal) << backend << " to " << x << ", " << y;
      }
      // "optimal" only at the closed form.
      if (r.status == Status::kOptimal) EXPECT_NEAR(r.performance, pi, 1e-6);
    }
    EXPECT_GE(matched, 10) << backend;
  }
}

}  // namespace
