#include "optimise/optimise.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "automata/executor.h"
#include "automata/plan_io.h"
#include "optimise/backend.h"
#include "tests/optimise/problems.h"

namespace {

using mdle::automata::Alphabet;
using mdle::automata::Atom;
using mdle::automata::Expression;
using mdle::automata::Model;
using mdle::automata::PlanSlots;
using namespace mdle::optimise;
using mdle::optimise::testing::MakeAtom;
using mdle::optimise::testing::UnicycleProblem;

// Every backend passes the conformance check (known optima, an infeasible NLP).
TEST(Backend, Conformance) {
  for (const auto& name : BackendNames()) {
    auto backend = MakeBackend(name);
    EXPECT_EQ(backend->name(), name);
    EXPECT_TRUE(backend->is_available());
    const auto failures = CheckBackendConformance(*backend);
    EXPECT_TRUE(failures.empty()) << failures.front();
  }
}

// An unknown backend name is bad input.
TEST(Backend, UnknownNameIsInputError) {
  EXPECT_THROW(MakeBackend("gurobi"), mdle::InputError);
}

// Unicycle (0,0,0) -> (3,4), u_max (1, 1.5), [turn, straight]: T = atan2(4,3)/1.5 + 5.
TEST(OptimiseScaling, TurnThenStraightKnownOptimum) {
  const double expected = std::atan2(4.0, 3.0) / 1.5 + 5.0;
  for (const char* backend : {"ipopt", "nlopt"}) {
    OptimiseOptions o;
    o.backend = backend;
    const ScalingResult r = OptimiseScaling(UnicycleProblem({0, 1}, {3, 4}), o);
    ASSERT_TRUE(r.ok()) << to_string(r.status) << ": " << backend << ": " << r.message;
    EXPECT_EQ(r.status, Status::kOptimal) << backend << ": the closed form proves it";
    EXPECT_LE(r.kkt_residual, 1e-6) << backend;
    EXPECT_NEAR(r.duration, expected, 1e-6) << backend;
    EXPECT_NEAR(r.performance, expected + 0.2, 1e-6) << backend;
    EXPECT_EQ(r.length, 2);
    EXPECT_NEAR(r.final_state[0], 3.0, 1e-6);
    EXPECT_NEAR(r.final_state[1], 4.0, 1e-6);
    EXPECT_NEAR(std::abs(r.alpha[0]), 1.5, 1e-6);
    EXPECT_NEAR(r.alpha[1], 1.0, 1e-6);
  }
}

// Without the executor check the answer is the NLP model's own end state
// (regression: the final state was left empty and read out of bounds).
TEST(OptimiseScaling, WithoutValidationReportsTheModelsFinalState) {
  OptimiseOptions o;
  o.backend = "nlopt";
  o.validate = false;
  const ScalingResult r = OptimiseScaling(UnicycleProblem({0, 1}, {3, 4}), o);
  ASSERT_TRUE(r.ok()) << to_string(r.status) << ": " << r.message;
  ASSERT_EQ(r.final_state.size(), 3u);
  EXPECT_NEAR(r.final_state[0], 3.0, 1e-6);
  EXPECT_NEAR(r.final_state[1], 4.0, 1e-6);
  EXPECT_NEAR(r.duration, std::atan2(4.0, 3.0) / 1.5 + 5.0, 1e-6);
}

}  // namespace

namespace {

// With a final heading theta = 0 a third atom turns back: T = 2 atan2(4,3)/1.5 + 5.
TEST(OptimiseScaling, FinalHeadingNeedsAThirdAtom) {
  const double expected = 2 * std::atan2(4.0, 3.0) / 1.5 + 5.0;
  Target t{3, 4, 0.0};
  const ScalingResult r = OptimiseScaling(UnicycleProblem({0, 1, 0}, t), {});
  ASSERT_TRUE(r.ok()) << to_string(r.status) << ": " << r.message;
  EXPECT_NEAR(r.duration, expected, 1e-6);
  EXPECT_EQ(r.length, 3);
  EXPECT_NEAR(std::remainder(r.final_state[2], 2 * M_PI), 0.0, 1e-6);
}

// Ipopt and NLopt SLSQP reach the same optimum (1e-4) from several starting guesses.
TEST(OptimiseScaling, BackendsAgreeFromSeveralGuesses) {
  const double expected = 2 * std::atan2(4.0, 3.0) / 1.5 + 5.0;
  const std::vector<std::vector<double>> guesses = {
      {1.0, 0.5, -1.0, 1.0, 3.0, 1.0}, {0.5, 0.9, -0.5, 2.0, 6.0, 0.2},
      {1.4, 0.6, -1.4, 0.5, 4.0, 0.5}, {0.8, 0.8, -0.8, 0.6, 5.5, 0.6}};
  for (const char* backend : {"ipopt", "nlopt"})
    for (const auto& g : guesses) {
      OptimiseOptions o;
      o.backend = backend;
      o.initial_guesses = {g};
      o.starts = 1;  // the given guess only
      o.try_dropping_atoms = false;
      const ScalingResult r = OptimiseScaling(UnicycleProblem({0, 1, 0}, {3, 4, 0.0}), o);
      ASSERT_TRUE(r.ok()) << to_string(r.status) << ": " << backend << ": " << r.message;
      EXPECT_NEAR(r.duration, expected, 1e-4) << backend << " from guess " << g[0] << "," << g[1];
    }
}

// COBYLA (no derivatives) reaches the same optimum on the two-atom problem.
TEST(OptimiseScaling, CobylaReachesTheOptimum) {
  OptimiseOptions o;
  o.backend = "nlopt-cobyla";
  const ScalingResult r = OptimiseScaling(UnicycleProblem({0, 1}, {3, 4}), o);
  ASSERT_TRUE(r.ok()) << to_string(r.status) << ": " << r.message;
  EXPECT_NEAR(r.duration, std::atan2(4.0, 3.0) / 1.5 + 5.0, 1e-4);
}

// beta_max too small: the target is outside the reachable set, infeasible, no answer.
TEST(OptimiseScaling, BetaMaxTooSmallIsInfeasible) {
  ScalingProblem p = UnicycleProblem({0, 1}, {3, 4});
  p.beta_max = 2.0;  // at most 2 m of straight line
  const ScalingResult r = OptimiseScaling(p, {});
  EXPECT_EQ(r.status, Status::kInfeasible);
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(r.behaviour.items.empty());
  EXPECT_NE(r.message.find("beyond reach"), std::string::npos) << r.message;
}

// A target the word can reach in distance but not in shape: infeasible from the NLP.
TEST(OptimiseScaling, StraightOnlyCannotReachOffAxis) {
  const ScalingResult r = OptimiseScaling(UnicycleProblem({1}, {3, 4}), {});
  EXPECT_EQ(r.status, Status::kInfeasible) << r.message;
  EXPECT_TRUE(r.behaviour.items.empty());
}

// Disks with no way through from the start to the target: infeasible.
TEST(OptimiseScaling, DisjointDisksAreInfeasible) {
  ScalingProblem p = UnicycleProblem({0, 1}, {3, 4});
  p.disks = {{{0, 0}, 1.0}, {{3, 4}, 1.0}};
  const ScalingResult r = OptimiseScaling(p, {});
  EXPECT_EQ(r.status, Status::kInfeasible);
  EXPECT_NE(r.message.find("no way through"), std::string::npos) << r.message;
}

// A union that contains the free optimum changes nothing.
TEST(OptimiseScaling, DisksHoldingTheFreeOptimumChangeNothing) {
  ScalingProblem p = UnicycleProblem({0, 1}, {3, 4});
  p.disks = {{{1.5, 2.0}, 2.6}};
  const ScalingResult r = OptimiseScaling(p, {});
  ASSERT_TRUE(r.ok()) << to_string(r.status) << ": " << r.message;
  EXPECT_NEAR(r.duration, std::atan2(4.0, 3.0) / 1.5 + 5.0, 1e-6);
}

// The union forces a detour: the straight line (0,0)-(4,0) leaves it, the
// answer is longer than 4 s and each executed sample stays inside.
TEST(OptimiseScaling, DiskUnionForcesADetour) {
  ScalingProblem p = UnicycleProblem({0, 1, 0, 1, 0, 1}, {4, 0});
  p.lambda = 0.0;
  p.disks = {{{0, 0}, 1.2}, {{2, 1.6}, 1.5}, {{4, 0}, 1.2}};
  for (const char* backend : {"ipopt", "nlopt"}) {
    OptimiseOptions o;
    o.backend = backend;
    const ScalingResult r = OptimiseScaling(p, o);
    ASSERT_TRUE(r.ok()) << to_string(r.status) << ": " << backend << ": " << r.message;
    std::cerr << backend << " detour T = " << r.duration << " in " << r.solve_ms << " ms\n";
    EXPECT_GT(r.duration, 4.0 + 0.1);
    mdle::automata::Program prog;
    prog.model = p.model;
    prog.start = p.start;
    prog.alphabet = p.alphabet;
    prog.plan.behaviours.push_back(r.behaviour);
    mdle::automata::ExecuteOptions eo;
    eo.sample_dt = 0.001;
    const auto e = mdle::automata::Execute(prog, eo);
    double ymax = 0.0;
    for (const auto& s : e.trajectory) {
      bool inside = false;
      for (const auto& d : p.disks)
        inside = inside || std::hypot(s.x[0] - d.center.x(), s.x[1] - d.center.y()) <= d.radius + 1e-7;
      EXPECT_TRUE(inside) << "t = " << s.t;
      ymax = std::max(ymax, s.x[1]);
    }
    EXPECT_GT(ymax, 0.1);  // (2, 0.1) is on the middle disk's rim: the path climbs into it
    EXPECT_NEAR(e.final_state[0], 4.0, 1e-6);
    EXPECT_NEAR(e.final_state[1], 0.0, 1e-6);
  }
}

}  // namespace

namespace {

// An interrupt inside the horizon is part of the model: `drive` stops at x = 2
// whatever its beta, so T = 2 + (pi/2)/1.5 + 1 to (2, 1, pi/2), as the executor runs it.
TEST(OptimiseScaling, InterruptsArePartOfTheModel) {
  ScalingProblem p = UnicycleProblem({2, 0, 1}, {2, 1, M_PI / 2});
  p.alphabet.Add(MakeAtom(*p.model, "drive", {"1", "0"}, 10.0, "x > 2"));
  OptimiseOptions o;
  o.backend = "nlopt";
  const ScalingResult r = OptimiseScaling(p, o);
  ASSERT_TRUE(r.ok()) << to_string(r.status) << ": " << r.message;
  EXPECT_NEAR(r.duration, 2.0 + M_PI / 3.0 + 1.0, 1e-6);
  EXPECT_NEAR(r.alpha[0], 1.0, 1e-6);
  EXPECT_GE(r.beta[0] * 10.0, 2.0);  // the timer is not what ends it
}

// A non-constant control (heading feedback) goes through RK4 over duals: from
// heading 0 it drives straight, so (2, 0) takes exactly 2 s at alpha = 1.
TEST(OptimiseScaling, FeedbackControlIntegrated) {
  ScalingProblem p = UnicycleProblem({2}, {2, 0});
  p.alphabet.Add(MakeAtom(*p.model, "hold", {"1", "-2 * theta"}));
  OptimiseOptions o;  // Ipopt: y(T) = 0 has a zero gradient here (no LICQ), SLSQP stalls on it
  const ScalingResult r = OptimiseScaling(p, o);
  ASSERT_TRUE(r.ok()) << to_string(r.status) << ": " << r.message;
  EXPECT_NEAR(r.duration, 2.0, 1e-6);
  EXPECT_NEAR(r.alpha[0], 1.0, 1e-6);
}

// The car's parallel park: a pose displaced sideways (1, 0.5) at the same
// heading; the symmetric S (steer 0.675, arc, steer -1.35, arc) takes 3.18 s,
// so the optimum is at most that, and the executor lands on the pose.
TEST(OptimiseScaling, CarParallelPark) {
  const ScalingProblem p = mdle::optimise::testing::CarParallelParkProblem();
  OptimiseOptions o;
  o.backend = "nlopt";
  o.starts = 6;
  const ScalingResult r = OptimiseScaling(p, o);
  ASSERT_TRUE(r.ok()) << to_string(r.status) << ": " << r.message;
  const double phi = std::atan(0.5 / 0.625), delta = 2 * std::atan(0.5);
  const double symmetric = phi + 2 * phi + 2 * 0.625 * delta;
  EXPECT_LE(r.duration, symmetric + 1e-6);
  EXPECT_NEAR(r.final_state[0], 1.0, 1e-6);
  EXPECT_NEAR(r.final_state[1], 0.5, 1e-6);
  EXPECT_NEAR(std::remainder(r.final_state[2], 2 * M_PI), 0.0, 1e-6);
}

// Word choice (eq. 8): the search finds [turn, straight] from the alphabet alone.
TEST(OptimiseScaling, WordSearchFindsTheBestWord) {
  ScalingProblem p = UnicycleProblem({}, {3, 4});
  OptimiseOptions o;
  o.backend = "nlopt";
  o.search_words = 3;
  const ScalingResult r = OptimiseScaling(p, o);
  ASSERT_TRUE(r.ok()) << to_string(r.status) << ": " << r.message;
  EXPECT_EQ(r.word, (std::vector<int>{0, 1}));
  EXPECT_NEAR(r.performance, std::atan2(4.0, 3.0) / 1.5 + 5.0 + 0.2, 1e-6);
  EXPECT_GT(r.words_tried, 1);
}

// An atom the optimum does not need is dropped and does not count in |pi|.
TEST(OptimiseScaling, UnneededAtomIsDropped) {
  ScalingProblem p = UnicycleProblem({0, 1, 0, 1}, {3, 4});
  OptimiseOptions o;
  o.backend = "nlopt";
  const ScalingResult r = OptimiseScaling(p, o);
  ASSERT_TRUE(r.ok()) << to_string(r.status) << ": " << r.message;
  EXPECT_EQ(r.length, 2);
  EXPECT_EQ(r.behaviour.items.size(), 2u);
  EXPECT_NEAR(r.performance, std::atan2(4.0, 3.0) / 1.5 + 5.0 + 0.2, 1e-6);
}

// A box of starts: the answer is for the centre, the corners' miss is reported.
TEST(OptimiseScaling, StartBoxCornersReported) {
  ScalingProblem p = UnicycleProblem({0, 1}, {3, 4});
  p.start_box = {0.01, 0.0, 0.0};
  OptimiseOptions o;
  o.backend = "nlopt";
  const ScalingResult r = OptimiseScaling(p, o);
  ASSERT_TRUE(r.ok()) << to_string(r.status) << ": " << r.message;
  ASSERT_TRUE(r.box_max_miss.has_value());
  EXPECT_NEAR(*r.box_max_miss, 0.01, 1e-6);  // a shift in x carries through to the end
}

// The planner's call picks word and scaling to a control point.
TEST(OptimiseScaling, ReachTargetForThePlanner) {
  ScalingProblem p = UnicycleProblem({}, {3, 4});
  OptimiseOptions o;
  o.backend = "nlopt";
  const ScalingResult r = ReachTarget(p.model, p.alphabet, {0, 0, 0}, {3, 4}, {1, 1.5}, 0.1,
                                      0.5, {}, 2, o);
  ASSERT_TRUE(r.ok()) << to_string(r.status) << ": " << r.message;
  EXPECT_NEAR(r.duration, std::atan2(4.0, 3.0) / 1.5 + 10.0, 1e-6);  // speed bound 0.5 m/s
}

}  // namespace

namespace {

// Declared models (issue 15): both backends scale a trailer plan and a
// second-order unicycle plan onto targets; the executor confirms each result.
TEST(Optimise, DeclaredModelsReachTheirTargets) {
  struct Row {
    const char* plan;
    double x, y;
    bool ipopt;  // Ipopt takes 7 and 15 s on the other two (docs/PERFORMANCE.md)
  };
  for (const Row& row : {Row{"trailer_align.mdle", 4, 3, false}, Row{"unicycle2_cruise.mdle", 2, 0, true},
                         Row{"dubins_turn.mdle", 2, 4, false}}) {
    const auto program = mdle::automata::LoadProgram(std::string(MDLE_CASES_DIR) + "/plans/" + row.plan);
    for (const char* backend : {"ipopt", "nlopt"}) {
      if (!row.ipopt && std::string(backend) == "ipopt") continue;
      SCOPED_TRACE(std::string(row.plan) + " " + backend);
      Target t;
      t.x = row.x, t.y = row.y, t.tolerance = 1e-5;
      OptimiseOptions o;
      o.backend = backend;
      const ScalingResult r = OptimiseScaling(ProblemFromProgram(program, t), o);
      ASSERT_TRUE(r.ok()) << to_string(r.status) << ": " << r.message;
      const auto run = mdle::automata::Execute(ScaledProgram(program, r));
      EXPECT_NEAR(run.final_state[0], row.x, 1e-4);
      EXPECT_NEAR(run.final_state[1], row.y, 1e-4);
      EXPECT_NEAR(run.performance, r.performance, 1e-6);
    }
  }
}

}  // namespace
