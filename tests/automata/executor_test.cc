#include "automata/executor.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <string>

namespace mdle::automata {
namespace {

// Builds programs directly in C++ (no parser needed).
struct Builder {
  explicit Builder(std::shared_ptr<const Model> m, std::vector<double> start) {
    program.model = std::move(m);
    program.start = std::move(start);
    program.lambda = 0.1;
  }
  int AddAtom(const std::string& name, const std::vector<std::string>& u, const std::string& interrupt,
              double T) {
    const PlanSlots slots(*program.model);
    Atom a;
    a.name = name;
    for (const auto& text : u) a.u.push_back(Expression::Parse(text, slots.table));
    if (!interrupt.empty()) a.interrupt = Expression::Parse(interrupt, slots.table);
    a.T = T;
    return program.alphabet.Add(std::move(a));
  }
  Expression Condition(const std::string& text) const {
    return Expression::Parse(text, PlanSlots(*program.model).table);
  }
  Program program;
};

BehaviourItem Item(int atom, double alpha = 1.0, double beta = 1.0) {
  BehaviourItem item;
  item.atom.atom = atom;
  item.atom.alpha = alpha;
  item.atom.beta = beta;
  return item;
}

BehaviourItem Nested(Behaviour b) {
  BehaviourItem item;
  item.behaviour = std::make_shared<Behaviour>(std::move(b));
  return item;
}

Behaviour Word(std::vector<BehaviourItem> items) {
  Behaviour b;
  b.items = std::move(items);
  return b;
}

std::shared_ptr<const Model> Uni() { return std::make_shared<Unicycle>(); }
std::shared_ptr<const Model> CarModel(double L = 0.5) { return std::make_shared<Car>(L); }

// Exact unicycle arc from (x, y, th) with (v, w) for t seconds.
std::array<double, 3> ArcPose(double x, double y, double th, double v, double w, double t) {
  if (w == 0) return {x + v * t * std::cos(th), y + v * t * std::sin(th), th};
  return {x + v / w * (std::sin(th + w * t) - std::sin(th)),
          y - v / w * (std::cos(th + w * t) - std::cos(th)), th + w * t};
}

// Closed-form unicycle arcs: each scaled atom (alpha U, beta T) ends at the analytic pose.
TEST(Executor, UnicycleConstantControlsMatchAnalyticPoses) {
  Builder b(Uni(), {0.5, -1.0, 0.3});
  const int arc = b.AddAtom("arc", {"1", "0.5"}, "", 2.0);
  const int line = b.AddAtom("line", {"0.8", "0"}, "", 1.0);
  b.program.plan.behaviours.push_back(Word({Item(arc, 1.5, 0.7), Item(line, -1.0, 2.5), Item(arc, -0.4, 1.0)}));
  const ExecutionResult r = Execute(b.program);
  auto p = ArcPose(0.5, -1.0, 0.3, 1.5, 0.75, 1.4);
  p = ArcPose(p[0], p[1], p[2], -0.8, 0.0, 2.5);
  p = ArcPose(p[0], p[1], p[2], -0.4, -0.2, 2.0);
  ASSERT_EQ(r.atoms.size(), 3u);
  EXPECT_NEAR(r.final_state[0], p[0], 1e-9);
  EXPECT_NEAR(r.final_state[1], p[1], 1e-9);
  EXPECT_NEAR(r.final_state[2], p[2], 1e-9);
  EXPECT_NEAR(r.duration, 1.4 + 2.5 + 2.0, 1e-12);
  for (const auto& a : r.atoms) EXPECT_EQ(a.ended_by, EndedBy::kTimer);
}

// The same plan forced through the numerical integrator (controls read t) agrees to 1e-9.
TEST(Executor, NumericalIntegratorAgreesWithClosedForm) {
  Builder b(Uni(), {0.5, -1.0, 0.3});
  const int arc = b.AddAtom("arc", {"1 + 0 * t", "0.5 + 0 * t"}, "", 2.0);
  b.program.plan.behaviours.push_back(Word({Item(arc, 1.5, 3.0)}));
  const ExecutionResult r = Execute(b.program);
  const auto p = ArcPose(0.5, -1.0, 0.3, 1.5, 0.75, 6.0);
  EXPECT_NEAR(r.final_state[0], p[0], 1e-9);
  EXPECT_NEAR(r.final_state[1], p[1], 1e-9);
  EXPECT_NEAR(r.final_state[2], p[2], 1e-9);
}

// The car at a fixed steering angle follows the arc of radius L / tan(phi);
// with a turning wheel, theta and phi follow their closed forms.
TEST(Executor, CarPosesMatchClosedForms) {
  const double L = 0.4, phi0 = 0.3;
  Builder b(CarModel(L), {1.0, 2.0, -0.5, phi0});
  const int fwd = b.AddAtom("fwd", {"1", "0"}, "", 1.0);
  b.program.plan.behaviours.push_back(Word({Item(fwd, 0.9, 2.0)}));
  ExecutionResult r = Execute(b.program);
  const auto p = ArcPose(1.0, 2.0, -0.5, 0.9, 0.9 * std::tan(phi0) / L, 2.0);
  EXPECT_NEAR(r.final_state[0], p[0], 1e-9);
  EXPECT_NEAR(r.final_state[1], p[1], 1e-9);
  EXPECT_NEAR(r.final_state[2], p[2], 1e-9);
  EXPECT_DOUBLE_EQ(r.final_state[3], phi0);

  // Turning wheel: phi = phi0 + s t, theta = theta0 + v/(L s) ln(cos phi0 / cos phi).
  Builder c(CarModel(L), {0.0, 0.0, 0.2, phi0});
  const int steer = c.AddAtom("steer", {"0.7", "0.25"}, "", 1.6);
  c.program.plan.behaviours.push_back(Word({Item(steer)}));
  r = Execute(c.program);
  const double phi = phi0 + 0.25 * 1.6;
  EXPECT_NEAR(r.final_state[3], phi, 1e-9);
  EXPECT_NEAR(r.final_state[2], 0.2 + 0.7 / (L * 0.25) * std::log(std::cos(phi0) / std::cos(phi)), 1e-9);
}

// A straight line x' = v until x > 2 stops at t = (2 - x0) / v, closed form and numerical.
TEST(Executor, StraightLineInterruptAtAnalyticTime) {
  for (const char* v : {"0.8", "0.8 + 0 * t"}) {
    Builder b(Uni(), {0.25, 0.0, 0.0});
    const int go = b.AddAtom("go", {v, "0"}, "x > 2", 10.0);
    b.program.plan.behaviours.push_back(Word({Item(go)}));
    const ExecutionResult r = Execute(b.program);
    ASSERT_EQ(r.atoms.size(), 1u);
    EXPECT_EQ(r.atoms[0].ended_by, EndedBy::kInterrupt) << v;
    EXPECT_NEAR(r.atoms[0].duration, 1.75 / 0.8, 1e-9) << v;
    EXPECT_NEAR(r.final_state[0], 2.0, 1e-9) << v;
    EXPECT_GE(r.final_state[0], 2.0) << v;  // ends at the first time the condition holds
  }
}

// Turning in place until theta > 1 stops at t = (1 - theta0) / (alpha omega).
TEST(Executor, ArcInterruptAtAnalyticTime) {
  for (const char* w : {"0.3", "0.3 + 0 * x"}) {
    Builder b(Uni(), {0.0, 0.0, 0.1});
    const int turn = b.AddAtom("turn", {"0.5", w}, "theta > 1", 20.0);
    b.program.plan.behaviours.push_back(Word({Item(turn, 1.2, 1.0)}));
    const ExecutionResult r = Execute(b.program);
    const double t = 0.9 / 0.36;
    EXPECT_EQ(r.atoms[0].ended_by, EndedBy::kInterrupt);
    EXPECT_NEAR(r.atoms[0].duration, t, 1e-9) << w;
    const auto p = ArcPose(0.0, 0.0, 0.1, 0.6, 0.36, t);
    EXPECT_NEAR(r.final_state[0], p[0], 1e-9);
    EXPECT_NEAR(r.final_state[1], p[1], 1e-9);
  }
}

// Feedback laws: omega = -theta decays as theta0 e^-t (theta < 0.25 at ln 4);
// v = -x decays as x0 e^-t (x < 1 at ln 3).
TEST(Executor, FeedbackInterruptAtAnalyticTime) {
  Builder b(Uni(), {3.0, 0.0, 1.0});
  const int settle = b.AddAtom("settle", {"0", "-theta"}, "theta < 0.25", 10.0);
  const int home = b.AddAtom("home", {"-x", "0"}, "x < 1", 10.0);
  b.program.plan.behaviours.push_back(Word({Item(settle), Item(home)}));
  // theta after the first atom is 0.25; the second atom drives along that heading.
  const ExecutionResult r = Execute(b.program);
  ASSERT_EQ(r.atoms.size(), 2u);
  EXPECT_NEAR(r.atoms[0].duration, std::log(4.0), 1e-9);
  EXPECT_NEAR(r.final_state[2], 0.25, 1e-9);
  // x' = -x cos(0.25): x = 3 e^{-cos(0.25) t}.
  EXPECT_NEAR(r.atoms[1].duration, std::log(3.0) / std::cos(0.25), 1e-9);
  EXPECT_EQ(r.atoms[1].ended_by, EndedBy::kInterrupt);
}

// Time-dependent interrupts read the atom's own t; an oscillating control locates sin crossings.
TEST(Executor, TimeDependentControlAndInterrupt) {
  Builder b(Uni(), {0.0, 0.0, 0.0});
  // theta' = cos(t): theta = sin(t) > 0.5 first at t = pi/6.
  const int wave = b.AddAtom("wave", {"0", "cos(t)"}, "theta > 0.5", 10.0);
  const int wait = b.AddAtom("wait", {"0", "0"}, "t >= 0.75", 10.0);
  b.program.plan.behaviours.push_back(Word({Item(wave), Item(wait)}));
  const ExecutionResult r = Execute(b.program);
  EXPECT_NEAR(r.atoms[0].duration, std::numbers::pi / 6, 1e-9);
  EXPECT_NEAR(r.atoms[1].duration, 0.75, 1e-9);
  EXPECT_NEAR(r.duration, std::numbers::pi / 6 + 0.75, 1e-9);
}

// Skip rule: an atom whose interrupt holds at its start runs zero time and is not in |pi|.
TEST(Executor, SkipRule) {
  Builder b(Uni(), {2.0, 0.0, 0.0});
  const int go = b.AddAtom("go", {"1", "0"}, "x > 1", 5.0);
  const int turn = b.AddAtom("turn", {"0", "1"}, "", 0.5);
  b.program.lambda = 0.25;
  b.program.plan.behaviours.push_back(Word({Item(go), Item(turn), Item(go)}));
  const ExecutionResult r = Execute(b.program);
  ASSERT_EQ(r.atoms.size(), 3u);
  EXPECT_EQ(r.atoms[0].ended_by, EndedBy::kSkipped);
  EXPECT_EQ(r.atoms[0].duration, 0.0);
  EXPECT_EQ(r.atoms[2].ended_by, EndedBy::kSkipped);
  EXPECT_EQ(r.skipped, 2);
  EXPECT_EQ(r.length, 1);
  EXPECT_DOUBLE_EQ(r.duration, 0.5);
  EXPECT_DOUBLE_EQ(r.performance, 0.5 + 0.25 * 1);
  EXPECT_DOUBLE_EQ(r.final_state[0], 2.0);
}

// Pi = T(pi) + lambda |pi| over what executed (an interrupted atom counts with T-hat).
TEST(Executor, PerformanceFigures) {
  Builder b(Uni(), {0.0, 0.0, 0.0});
  b.program.lambda = 0.5;
  const int go = b.AddAtom("go", {"1", "0"}, "x > 1.5", 4.0);
  const int turn = b.AddAtom("turn", {"0", "1"}, "", 1.0);
  b.program.plan.behaviours.push_back(Word({Item(go), Item(turn, 1.0, 0.5)}));
  b.program.plan.behaviours.push_back(Word({Item(go, 2.0, 1.0)}));  // skipped: x > 1.5 already
  const ExecutionResult r = Execute(b.program);
  EXPECT_EQ(r.length, 2);
  EXPECT_EQ(r.skipped, 1);
  EXPECT_NEAR(r.duration, 2.0, 1e-9);
  EXPECT_NEAR(r.performance, 2.0 + 0.5 * 2, 1e-9);
  EXPECT_EQ(r.atoms[2].behaviour, 1);
}

// A behaviour's interrupt ends it as a whole, the running atom included (kBehaviour);
// the plan goes on with the next behaviour.
TEST(Executor, BehaviourInterruptPreempts) {
  Builder b(Uni(), {0.0, 0.0, 0.0});
  const int go = b.AddAtom("go", {"1", "0"}, "", 2.0);
  const int turn = b.AddAtom("turn", {"0", "1"}, "", 0.5);
  Behaviour first = Word({Item(go), Item(go), Item(go)});
  first.interrupt = b.Condition("x > 3");
  b.program.plan.behaviours.push_back(first);
  b.program.plan.behaviours.push_back(Word({Item(turn)}));
  const ExecutionResult r = Execute(b.program);
  ASSERT_EQ(r.atoms.size(), 3u);
  EXPECT_EQ(r.atoms[0].ended_by, EndedBy::kTimer);
  EXPECT_EQ(r.atoms[1].ended_by, EndedBy::kBehaviour);
  EXPECT_NEAR(r.atoms[1].duration, 1.0, 1e-9);
  EXPECT_EQ(r.atoms[2].name, "turn");
  EXPECT_EQ(r.atoms[2].behaviour, 1);
  EXPECT_NEAR(r.final_state[0], 3.0, 1e-9);
  EXPECT_NEAR(r.final_state[2], 0.5, 1e-12);
}

// A behaviour's timer and its interrupt on its own t (time since the behaviour started).
TEST(Executor, BehaviourTimerAndOwnClock) {
  Builder b(Uni(), {0.0, 0.0, 0.0});
  const int go = b.AddAtom("go", {"1", "0"}, "", 1.0);
  Behaviour timed = Word({Item(go), Item(go), Item(go)});
  timed.T = 1.5;
  Behaviour clocked = Word({Item(go), Item(go), Item(go)});
  clocked.interrupt = b.Condition("t > 2.25");
  b.program.plan.behaviours.push_back(timed);
  b.program.plan.behaviours.push_back(clocked);
  const ExecutionResult r = Execute(b.program);
  ASSERT_EQ(r.atoms.size(), 5u);
  EXPECT_EQ(r.atoms[1].ended_by, EndedBy::kBehaviour);
  EXPECT_NEAR(r.atoms[1].duration, 0.5, 1e-12);
  EXPECT_EQ(r.atoms[4].ended_by, EndedBy::kBehaviour);
  EXPECT_NEAR(r.atoms[4].duration, 0.25, 1e-9);
  EXPECT_NEAR(r.duration, 1.5 + 2.25, 1e-9);
  EXPECT_NEAR(r.final_state[0], 3.75, 1e-9);
}

// A behaviour whose interrupt holds at its start is skipped whole.
TEST(Executor, BehaviourSkippedWhole) {
  Builder b(Uni(), {5.0, 0.0, 0.0});
  const int go = b.AddAtom("go", {"1", "0"}, "", 1.0);
  const int turn = b.AddAtom("turn", {"0", "1"}, "", 1.0);
  Behaviour guarded = Word({Item(go), Item(go)});
  guarded.interrupt = b.Condition("x > 4");
  b.program.plan.behaviours.push_back(guarded);
  b.program.plan.behaviours.push_back(Word({Item(turn)}));
  const ExecutionResult r = Execute(b.program);
  ASSERT_EQ(r.atoms.size(), 1u);
  EXPECT_EQ(r.atoms[0].name, "turn");
  EXPECT_DOUBLE_EQ(r.final_state[0], 5.0);
}

// Nested behaviours: the inner one's timer ends only it; the outer goes on,
// and the outer's interrupt ends the inner one too.
TEST(Executor, NestedBehaviours) {
  Builder b(Uni(), {0.0, 0.0, 0.0});
  const int go = b.AddAtom("go", {"1", "0"}, "", 1.0);
  const int turn = b.AddAtom("turn", {"0", "1"}, "", 1.0);
  Behaviour inner = Word({Item(turn), Item(turn)});
  inner.T = 0.5;
  Behaviour inner2 = Word({Item(go), Item(go), Item(go)});
  Behaviour outer = Word({Item(go), Nested(inner), Item(go), Nested(inner2), Item(turn)});
  outer.interrupt = b.Condition("x > 3.5");
  b.program.plan.behaviours.push_back(outer);
  const ExecutionResult r = Execute(b.program);
  // go (1 s), turn cut at 0.5 by inner, go (1 s), inner2: go, go cut at x = 3.5 by outer.
  ASSERT_EQ(r.atoms.size(), 5u);
  EXPECT_EQ(r.atoms[1].name, "turn");
  EXPECT_EQ(r.atoms[1].ended_by, EndedBy::kBehaviour);
  EXPECT_NEAR(r.atoms[1].duration, 0.5, 1e-12);
  EXPECT_EQ(r.atoms[2].ended_by, EndedBy::kTimer);
  EXPECT_EQ(r.atoms[4].ended_by, EndedBy::kBehaviour);
  const double c = std::cos(0.5), s = std::sin(0.5);
  // x after atom 2: 1 + c; inner2 drives along heading 0.5: 1 + c + c d = 3.5.
  const double d = (3.5 - 1 - c) / c;
  EXPECT_NEAR(r.duration, 1 + 0.5 + 1 + d, 1e-9);
  EXPECT_NEAR(r.final_state[1], s * (1 + d), 1e-9);
}

// The plan's own timer and interrupt end everything (kPlan); the time limit too.
TEST(Executor, PlanLevelPreemptionAndTimeLimit) {
  Builder b(Uni(), {0.0, 0.0, 0.0});
  const int go = b.AddAtom("go", {"1", "0"}, "", 1.0);
  b.program.plan.behaviours.push_back(Word({Item(go), Item(go)}));
  b.program.plan.behaviours.push_back(Word({Item(go), Item(go)}));
  b.program.plan.T = 2.5;
  ExecutionResult r = Execute(b.program);
  ASSERT_EQ(r.atoms.size(), 3u);
  EXPECT_EQ(r.atoms[2].ended_by, EndedBy::kPlan);
  EXPECT_NEAR(r.duration, 2.5, 1e-12);
  EXPECT_FALSE(r.time_limit_hit);

  b.program.plan.T.reset();
  b.program.plan.interrupt = b.Condition("x >= 1.25");
  r = Execute(b.program);
  ASSERT_EQ(r.atoms.size(), 2u);
  EXPECT_EQ(r.atoms[1].ended_by, EndedBy::kPlan);
  EXPECT_NEAR(r.final_state[0], 1.25, 1e-9);

  b.program.plan.interrupt.reset();
  ExecuteOptions options;
  options.max_time = 3.2;
  r = Execute(b.program, options);
  ASSERT_EQ(r.atoms.size(), 4u);
  EXPECT_EQ(r.atoms[3].ended_by, EndedBy::kPlan);
  EXPECT_TRUE(r.time_limit_hit);
  EXPECT_NEAR(r.duration, 3.2, 1e-12);
}

// Sensor variables come from the callback (+infinity without one); the tail
// group sees "reversing" while alpha u_speed < 0.
TEST(Executor, SensingCallbackAndReversing) {
  Builder b(Uni(), {0.0, 0.0, 0.0});
  // A wall at x = 3 ahead and one at x = -2 behind.
  const int fwd = b.AddAtom("fwd", {"1", "0"}, "eye < 0.5", 10.0);
  const int back = b.AddAtom("back", {"-1", "0"}, "tail < 1", 10.0);
  b.program.plan.behaviours.push_back(Word({Item(fwd, 0.5, 1.0), Item(back, 2.0, 1.0)}));
  int reversing_calls = 0;
  ExecuteOptions options;
  options.sensing = [&](std::span<const double> x, bool reversing) {
    SensorValues s;
    s.eye = 3.0 - x[0];
    if (reversing) {
      ++reversing_calls;
      s.tail = x[0] + 2.0;
    }
    s.ofd = std::min(s.eye, s.tail);
    return s;
  };
  ExecutionResult r = Execute(b.program, options);
  ASSERT_EQ(r.atoms.size(), 2u);
  EXPECT_NEAR(r.atoms[0].duration, 2.5 / 0.5, 1e-9);
  EXPECT_NEAR(r.atoms[1].duration, (2.5 + 1.0) / 2.0, 1e-9);
  EXPECT_NEAR(r.final_state[0], -1.0, 1e-9);
  EXPECT_GT(reversing_calls, 0);
  // Without a world every sensor reads +infinity: neither interrupt fires.
  r = Execute(b.program);
  EXPECT_EQ(r.atoms[0].ended_by, EndedBy::kTimer);
  EXPECT_EQ(r.atoms[1].ended_by, EndedBy::kTimer);
}

// Samples every sample_dt and at both ends of each atom, on the exact trajectory.
TEST(Executor, TrajectorySamples) {
  Builder b(Uni(), {0.0, 0.0, 0.0});
  const int arc = b.AddAtom("arc", {"1", "1"}, "", 0.6);
  const int fb = b.AddAtom("fb", {"1 + 0 * t", "1"}, "x > 100", 0.6);  // not a scaling of arc: own interrupt
  b.program.plan.behaviours.push_back(Word({Item(arc), Item(fb)}));
  ExecuteOptions options;
  options.sample_dt = 0.25;
  const ExecutionResult r = Execute(b.program, options);
  // arc: 0, 0.25, 0.5, 0.6 | fb: 0.6, 0.75, 1.0, 1.2.
  ASSERT_EQ(r.trajectory.size(), 8u);
  const double times[] = {0, 0.25, 0.5, 0.6, 0.6, 0.75, 1.0, 1.2};
  for (int i = 0; i < 8; ++i) {
    EXPECT_NEAR(r.trajectory[i].t, times[i], 1e-12);
    EXPECT_EQ(r.trajectory[i].executed, i < 4 ? 0 : 1);
    const auto p = ArcPose(0, 0, 0, 1, 1, times[i]);
    EXPECT_NEAR(r.trajectory[i].x[0], p[0], 1e-9);
    EXPECT_NEAR(r.trajectory[i].x[1], p[1], 1e-9);
  }
}

// Retrace (executed atoms reversed, -alpha) returns the unicycle to its start,
// interrupted, t-dependent and integrated atoms included.
TEST(Executor, RetraceReturnsUnicycleToStart) {
  Builder b(Uni(), {0.3, -0.2, 0.7});
  const int go = b.AddAtom("go", {"1", "0.2"}, "x > 1.5", 5.0);
  const int wiggle = b.AddAtom("wiggle", {"0.5", "sin(2 * t)"}, "", 2.0);
  const int turn = b.AddAtom("turn", {"0", "1"}, "", 1.0);
  b.program.plan.behaviours.push_back(Word({Item(go), Item(wiggle, 1.3, 0.8), Item(turn, -2.0, 0.6)}));
  b.program.plan.behaviours.push_back(Word({Item(go, 1.0, 0.5), Item(go, -1.0, 0.4)}));
  const ExecutionResult r = Execute(b.program);
  EXPECT_GE(r.length, 3);
  const Program back = Retrace(b.program, r);
  EXPECT_EQ(back.start, r.final_state);
  const ExecutionResult rr = Execute(back);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(rr.final_state[i], b.program.start[i], 1e-9) << i;
  EXPECT_NEAR(rr.duration, r.duration, 1e-9);
  EXPECT_EQ(rr.length, r.length);
}

// Retrace keeps a state-feedback atom apart from a constant one that agrees
// with it near the origin (it once merged them: slow then go from x = 0
// retraced to x = -5.01).
TEST(Executor, RetraceKeepsStateFeedbackAtomsApart) {
  Builder b(Uni(), {0.0, 0.0, 0.0});
  const int slow = b.AddAtom("slow", {"0.2 + 0.8 * min(1, max(0, 6 - x))", "0"}, "x >= 7", 20.0);
  const int go = b.AddAtom("go", {"1", "0"}, "", 5.0);
  b.program.plan.behaviours.push_back(Word({Item(slow)}));
  b.program.plan.behaviours.push_back(Word({Item(go)}));
  const ExecutionResult r = Execute(b.program);
  EXPECT_NEAR(r.final_state[0], 12.0, 1e-6);
  const Program back = Retrace(b.program, r);
  const ExecutionResult rr = Execute(back);
  EXPECT_NEAR(rr.final_state[0], 0.0, 1e-6);
  EXPECT_NEAR(rr.duration, r.duration, 1e-9);
}

// Retrace returns the car to its start, turning wheel (integrated) included.
TEST(Executor, RetraceReturnsCarToStart) {
  Builder b(CarModel(0.5), {1.0, 1.0, 0.4, 0.0});
  const int fwd = b.AddAtom("fwd", {"1", "0"}, "", 1.0);
  const int steer = b.AddAtom("steer", {"0.5", "0.4"}, "", 1.0);
  b.program.plan.behaviours.push_back(
      Word({Item(steer), Item(fwd, 0.8, 1.5), Item(steer, -1.0, 2.0), Item(fwd, -0.5, 1.0)}));
  const ExecutionResult r = Execute(b.program);
  const ExecutionResult rr = Execute(Retrace(b.program, r));
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(rr.final_state[i], b.program.start[i], 1e-9) << i;
}

// A model with drift (x' = 1 + u) has no retrace.
class Drifty final : public Model {
 public:
  Drifty()
      : states_{"x", "y", "theta"},
        controls_{"v"},
        b_{Expression::Parse("1", VariableTable(states_)), Expression::Constant(0),
           Expression::Constant(0)},
        f_{Expression::Constant(1), Expression::Constant(0), Expression::Constant(0)} {}
  std::string name() const override { return "drifty"; }
  const std::vector<std::string>& state_names() const override { return states_; }
  const std::vector<std::string>& control_names() const override { return controls_; }
  const std::vector<Expression>& input_matrix() const override { return b_; }
  const std::vector<Expression>& drift() const override { return f_; }

 private:
  std::vector<std::string> states_, controls_;
  std::vector<Expression> b_, f_;
};

// Drift model: it executes (x' = f + B u) and retrace is a clear error.
TEST(Executor, DriftModelExecutesButHasNoRetrace) {
  Builder b(std::make_shared<Drifty>(), {0.0, 0.0, 0.0});
  const int push = b.AddAtom("push", {"2"}, "x > 4", 10.0);
  b.program.plan.behaviours.push_back(Word({Item(push)}));
  const ExecutionResult r = Execute(b.program);
  EXPECT_NEAR(r.atoms[0].duration, 4.0 / 3.0, 1e-9);
  try {
    (void)Retrace(b.program, r);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("retrace needs a driftless control-affine model (dx/dt = B(x) U); drifty is control-affine with drift"),
              std::string::npos)
        << e.what();
  }
}

// Resource limits and a blow-up: clear errors naming the atom.
TEST(Executor, StepLimitAndNonFiniteStateNameTheAtom) {
  Builder b(Uni(), {0.0, 0.0, 0.0});
  const int slow = b.AddAtom("slowpoke", {"1 + 0 * t", "0.5"}, "", 100.0);
  b.program.plan.behaviours.push_back(Word({Item(slow)}));
  ExecuteOptions options;
  options.max_steps_per_atom = 10;
  try {
    (void)Execute(b.program, options);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("slowpoke"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("max_steps_per_atom"), std::string::npos) << e.what();
  }
  // x' = 1 / (1 - x) from 0 reaches x = 1 at t = 0.5 and stops being defined.
  Builder c(Uni(), {0.0, 0.0, 0.0});
  const int blow = c.AddAtom("blowup", {"1 / (1 - x)", "0"}, "", 2.0);
  c.program.plan.behaviours.push_back(Word({Item(blow)}));
  try {
    (void)Execute(c.program);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("blowup"), std::string::npos) << e.what();
  }
}

// u_max saturates each scaled control |alpha u_i|.
TEST(Executor, ControlsSaturateAtUMax) {
  Builder b(Uni(), {0.0, 0.0, 0.0});
  b.program.u_max = {1.0, 1.5};
  const int go = b.AddAtom("go", {"1", "0"}, "", 1.0);
  const int fb = b.AddAtom("fb", {"10 - x", "0"}, "", 1.0);
  b.program.plan.behaviours.push_back(Word({Item(go, 3.0, 2.0), Item(fb, -1.0, 1.0)}));
  const ExecutionResult r = Execute(b.program);
  EXPECT_NEAR(r.final_state[0], 2.0 - 1.0, 1e-9);
}

// The executed plan (pi-hat) replays to the same end state with |pi| atoms.
TEST(Executor, ExecutedProgramReplays) {
  Builder b(Uni(), {0.0, 0.0, 0.0});
  const int go = b.AddAtom("go", {"1", "0.3"}, "x > 1", 5.0);
  const int turn = b.AddAtom("turn", {"0", "1"}, "", 1.0);
  Behaviour beh = Word({Item(go), Item(go), Item(turn), Item(turn)});
  beh.T = 4.0;
  b.program.plan.behaviours.push_back(beh);
  const ExecutionResult r = Execute(b.program);
  const Program hat = ExecutedProgram(b.program, r);
  EXPECT_EQ(CountAtoms(hat.plan), r.length);
  const ExecutionResult rh = Execute(hat);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(rh.final_state[i], r.final_state[i], 1e-9);
  EXPECT_NEAR(rh.duration, r.duration, 1e-9);
}


// --- Interrupt windows narrower than the sample spacing (issue 12) ---------

// Runs one atom (controls u, interrupt, timer T) from `start` on `model`.
ExecutionResult RunOne(std::shared_ptr<const Model> model, std::vector<double> start,
                       const std::vector<std::string>& u, const std::string& interrupt, double T) {
  Builder b(std::move(model), std::move(start));
  const int a = b.AddAtom("a", u, interrupt, T);
  b.program.plan.behaviours.push_back(Word({Item(a)}));
  return Execute(b.program);
}

// A window of 2 ms on a straight drive at v = 1 (constant controls: closed
// form) and with a t-dependent zero term (numerical integration): it ends where
// the window opens, x = 0.519.
TEST(ExecutorWindows, NarrowWindowOnStraightDrive) {
  for (const char* v : {"1", "1 + 0 * t"}) {
    const ExecutionResult r = RunOne(Uni(), {0, 0, 0}, {v, "0"}, "abs(x - 0.52) < 0.001", 2.0);
    ASSERT_EQ(r.atoms.size(), 1u);
    EXPECT_EQ(r.atoms[0].ended_by, EndedBy::kInterrupt) << v;
    EXPECT_NEAR(r.atoms[0].duration, 0.519, 1e-8) << v;
    EXPECT_NEAR(r.final_state[0], 0.519, 1e-8) << v;
  }
  // Windows down to 1e-6 s wide.
  for (double w : {1e-4, 1e-5, 1e-6}) {
    const std::string cond = "abs(x - 0.7) < " + FormatNumber(w / 2);
    const ExecutionResult r = RunOne(Uni(), {0, 0, 0}, {"1", "0"}, cond, 2.0);
    EXPECT_EQ(r.atoms[0].ended_by, EndedBy::kInterrupt) << w;
    EXPECT_NEAR(r.atoms[0].duration, 0.7 - w / 2, 1e-8) << w;
  }
}

// Equality: x == 0.977 holds at one instant. The closed form's x(t) = t is
// exact in doubles, so the atom ends exactly there; along the dense output it
// ends within the resolution of the crossing.
TEST(ExecutorWindows, EqualityFiresAtTheCrossing) {
  const ExecutionResult r = RunOne(Uni(), {0, 0, 0}, {"1", "0"}, "x == 0.977", 2.0);
  EXPECT_EQ(r.atoms[0].ended_by, EndedBy::kInterrupt);
  EXPECT_EQ(r.final_state[0], 0.977);
  EXPECT_NEAR(r.atoms[0].duration, 0.977, 1e-12);
  const ExecutionResult n = RunOne(Uni(), {0, 0, 0}, {"1 + 0 * t", "0"}, "x == 0.977", 2.0);
  EXPECT_EQ(n.atoms[0].ended_by, EndedBy::kInterrupt);
  EXPECT_NEAR(n.atoms[0].duration, 0.977, 1e-9);
  EXPECT_NEAR(n.final_state[0], 0.977, 1e-9);
  // Equality on time alone, and a point the trajectory never reaches.
  const ExecutionResult t = RunOne(Uni(), {0, 0, 0}, {"1", "0"}, "t == 0.3", 2.0);
  EXPECT_NEAR(t.atoms[0].duration, 0.3, 1e-12);
  const ExecutionResult miss = RunOne(Uni(), {0, 0, 0}, {"1", "0"}, "y == 0.001", 2.0);
  EXPECT_EQ(miss.atoms[0].ended_by, EndedBy::kTimer);
  EXPECT_NEAR(miss.atoms[0].duration, 2.0, 1e-12);
}

// Windows on a turning arc: x = sin t, y = 1 - cos t at v = omega = 1.
TEST(ExecutorWindows, NarrowWindowOnArc) {
  {  // transversal: y crosses 0.3 +- 0.0005
    const ExecutionResult r = RunOne(Uni(), {0, 0, 0}, {"1", "1"}, "abs(y - 0.3) < 0.0005", 3.0);
    EXPECT_EQ(r.atoms[0].ended_by, EndedBy::kInterrupt);
    EXPECT_NEAR(r.atoms[0].duration, std::acos(1 - 0.2995), 1e-8);
  }
  {  // near the top of x = sin t: holds for 2 ms around pi/2
    const ExecutionResult r = RunOne(Uni(), {0, 0, 0}, {"1", "1"}, "x > 0.9999995", 3.0);
    EXPECT_EQ(r.atoms[0].ended_by, EndedBy::kInterrupt);
    EXPECT_NEAR(r.atoms[0].duration, std::asin(0.9999995), 1e-7);
  }
  {  // a disk of radius 1e-3 the arc passes through
    const double t0 = 2.0;
    const auto p = ArcPose(0, 0, 0, 1, 1, t0);
    const std::string cond = "hypot(x - " + FormatNumber(p[0]) + ", y - " + FormatNumber(p[1]) +
                             ") < 0.001";
    const ExecutionResult r = RunOne(Uni(), {0, 0, 0}, {"1", "1"}, cond, 4.0);
    EXPECT_EQ(r.atoms[0].ended_by, EndedBy::kInterrupt);
    // The chord of the unit circle: 2 sin(d / 2) = 0.001.
    EXPECT_NEAR(r.atoms[0].duration, t0 - 2 * std::asin(0.0005), 1e-8);
  }
  {  // a window the arc does not reach: runs its timer
    const ExecutionResult r = RunOne(Uni(), {0, 0, 0}, {"1", "1"}, "x > 1.0000001", 3.0);
    EXPECT_EQ(r.atoms[0].ended_by, EndedBy::kTimer);
  }
}

// A numerically integrated atom: v = 1 + 0.1 sin(t), x = t + 0.1 (1 - cos t).
TEST(ExecutorWindows, NarrowWindowNumerical) {
  const ExecutionResult r =
      RunOne(Uni(), {0, 0, 0}, {"1 + 0.1 * sin(t)", "0"}, "abs(x - 0.8) < 0.0005", 3.0);
  EXPECT_EQ(r.atoms[0].ended_by, EndedBy::kInterrupt);
  double t = 0.8;  // Newton on x(t) = 0.7995
  for (int i = 0; i < 50; ++i) t -= (t + 0.1 * (1 - std::cos(t)) - 0.7995) / (1 + 0.1 * std::sin(t));
  EXPECT_NEAR(r.atoms[0].duration, t, 1e-8);
  // A feedback law, also numerical: x' = 2 - x from 0, x = 2 (1 - e^-t).
  const ExecutionResult f = RunOne(Uni(), {0, 0, 0}, {"2 - x", "0"}, "abs(x - 1) < 0.0001", 3.0);
  EXPECT_EQ(f.atoms[0].ended_by, EndedBy::kInterrupt);
  EXPECT_NEAR(f.atoms[0].duration, -std::log(1 - 0.9999 / 2), 1e-8);
}

// A behaviour's narrow interrupt ends the running atom (kBehaviour).
TEST(ExecutorWindows, BehaviourLevelNarrowWindow) {
  Builder b(Uni(), {0, 0, 0});
  const int go = b.AddAtom("go", {"1", "0"}, "", 1.0);
  const int turn = b.AddAtom("turn", {"0", "1"}, "", 0.5);
  Behaviour first = Word({Item(go), Item(go), Item(go)});
  first.interrupt = b.Condition("abs(x - 1.3) < 0.0005");
  b.program.plan.behaviours.push_back(first);
  b.program.plan.behaviours.push_back(Word({Item(turn)}));
  const ExecutionResult r = Execute(b.program);
  ASSERT_EQ(r.atoms.size(), 3u);
  EXPECT_EQ(r.atoms[0].ended_by, EndedBy::kTimer);
  EXPECT_EQ(r.atoms[1].ended_by, EndedBy::kBehaviour);
  EXPECT_NEAR(r.atoms[1].duration, 0.2995, 1e-8);
  EXPECT_EQ(r.atoms[2].name, "turn");
  // The plan's interrupt, on the behaviour clock's own t: t == 0.25 of the plan.
  Builder p(Uni(), {0, 0, 0});
  const int go2 = p.AddAtom("go", {"1", "0"}, "", 1.0);
  p.program.plan.behaviours.push_back(Word({Item(go2)}));
  p.program.plan.interrupt = p.Condition("abs(x - 0.25) < 1e-6");
  const ExecutionResult rp = Execute(p.program);
  EXPECT_EQ(rp.atoms[0].ended_by, EndedBy::kPlan);
  EXPECT_NEAR(rp.atoms[0].duration, 0.25 - 1e-6, 1e-8);
}

// The car: a fixed steering angle (closed form) and a turning wheel (numerical).
TEST(ExecutorWindows, CarNarrowWindows) {
  {  // phi = 0.3: theta' = tan(0.3) / 0.5; theta crosses 1 +- 1e-4
    const ExecutionResult r = RunOne(CarModel(), {0, 0, 0, 0.3}, {"1", "0"},
                                     "abs(theta - 1) < 0.0001", 3.0);
    EXPECT_EQ(r.atoms[0].ended_by, EndedBy::kInterrupt);
    EXPECT_NEAR(r.atoms[0].duration, 0.9999 / (std::tan(0.3) / 0.5), 1e-8);
  }
  {  // steer = 0.5, v = 1: phi = 0.5 t; phi window at 0.4 +- 1e-5, and x
    const ExecutionResult r = RunOne(CarModel(), {0, 0, 0, 0}, {"1", "0.5"},
                                     "abs(phi - 0.4) < 0.00001", 3.0);
    EXPECT_EQ(r.atoms[0].ended_by, EndedBy::kInterrupt);
    EXPECT_NEAR(r.atoms[0].duration, 0.39999 / 0.5, 1e-8);
    // x crosses 0.6 somewhere; the run ending there matches a run stopped by x >= 0.5995.
    const ExecutionResult a = RunOne(CarModel(), {0, 0, 0, 0}, {"1", "0.5"},
                                     "abs(x - 0.6) < 0.0005", 3.0);
    const ExecutionResult c = RunOne(CarModel(), {0, 0, 0, 0}, {"1", "0.5"}, "x >= 0.5995", 3.0);
    EXPECT_EQ(a.atoms[0].ended_by, EndedBy::kInterrupt);
    EXPECT_NEAR(a.atoms[0].duration, c.atoms[0].duration, 1e-8);
  }
}

// Randomized against an independent dense check: a few hundred straight,
// arc and numerically integrated atoms with windows of 2 to 6 ms; the
// reference checks the condition every 1e-4 s along its own closed form (or
// RK4). The executor must end where the reference first sees the window (or
// at an earlier instant where the condition truly holds), never later.
TEST(ExecutorWindows, RandomWindowsMatchDenseReference) {
  std::uint64_t seed = 12345;
  auto rnd = [&seed](double lo, double hi) {
    seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    return lo + (hi - lo) * static_cast<double>(seed >> 11) * 0x1p-53;
  };
  constexpr double kDt = 1e-4, kT = 2.0;
  int fired = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const double x0 = rnd(-1, 1), y0 = rnd(-1, 1), th0 = rnd(-3, 3);
    const double v = rnd(0.3, 1.5);
    const double w = trial % 3 == 0 ? 0.0 : rnd(-2, 2);
    const bool numerical = trial % 4 == 3;  // v (1 + 0.2 sin(3 t)): integrated
    const double half = rnd(1e-3, 3e-3) * v;  // a window of 2 to 6 ms when transversal
    // The pose of the reference at t.
    std::vector<std::array<double, 3>> ref;
    if (numerical) {
      std::array<double, 3> s{x0, y0, th0};
      auto f = [&](double t, const std::array<double, 3>& q) {
        const double vv = v * (1 + 0.2 * std::sin(3 * t));
        return std::array<double, 3>{vv * std::cos(q[2]), vv * std::sin(q[2]), w};
      };
      const int sub = 1;  // RK4 at kDt
      const double h = kDt / sub;
      ref.push_back(s);
      for (int k = 0; k < static_cast<int>(kT / kDt); ++k) {
        for (int j = 0; j < sub; ++j) {
          const double t = (k * sub + j) * h;
          const auto k1 = f(t, s);
          std::array<double, 3> q;
          for (int i = 0; i < 3; ++i) q[i] = s[i] + h / 2 * k1[i];
          const auto k2 = f(t + h / 2, q);
          for (int i = 0; i < 3; ++i) q[i] = s[i] + h / 2 * k2[i];
          const auto k3 = f(t + h / 2, q);
          for (int i = 0; i < 3; ++i) q[i] = s[i] + h * k3[i];
          const auto k4 = f(t + h, q);
          for (int i = 0; i < 3; ++i) s[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
        }
        ref.push_back(s);
      }
    } else {
      for (int k = 0; k <= static_cast<int>(kT / kDt); ++k)
        ref.push_back(ArcPose(x0, y0, th0, v, w, k * kDt));
    }
    // A window placed on the reference path at a random time (or off it).
    const auto at = ref[static_cast<std::size_t>(rnd(0.05, 1.9) / kDt)];
    const int kind = trial % 5;
    std::string cond;
    std::function<bool(const std::array<double, 3>&)> holds;
    const double cx = at[0] + (kind == 4 ? rnd(-0.5, 0.5) * half : 0.0), cy = at[1];
    if (kind <= 1) {
      cond = "abs(x - " + FormatNumber(cx) + ") < " + FormatNumber(half);
      holds = [=](const std::array<double, 3>& q) { return std::abs(q[0] - cx) < half; };
    } else if (kind == 2) {
      cond = "abs(y - " + FormatNumber(cy) + ") < " + FormatNumber(half);
      holds = [=](const std::array<double, 3>& q) { return std::abs(q[1] - cy) < half; };
    } else {
      cond = "hypot(x - " + FormatNumber(cx) + ", y - " + FormatNumber(cy) + ") < " +
             FormatNumber(half);
      holds = [=](const std::array<double, 3>& q) {
        return std::hypot(q[0] - cx, q[1] - cy) < half;
      };
    }
    double t_ref = -1;
    for (std::size_t k = 1; k < ref.size(); ++k)
      if (holds(ref[k])) {
        t_ref = static_cast<double>(k) * kDt;
        break;
      }
    const std::string speed =
        numerical ? FormatNumber(v) + " * (1 + 0.2 * sin(3 * t))" : FormatNumber(v);
    const ExecutionResult r = RunOne(Uni(), {x0, y0, th0}, {speed, FormatNumber(w)}, cond, kT);
    ASSERT_EQ(r.atoms.size(), 1u);
    const std::string what = "trial " + std::to_string(trial) + ": " + cond + " with v = " + speed +
                             ", omega = " + FormatNumber(w) + " from (" + FormatNumber(x0) + ", " +
                             FormatNumber(y0) + ", " + FormatNumber(th0) + ")";
    if (r.atoms[0].ended_by == EndedBy::kSkipped) continue;
    const double t = r.atoms[0].duration;
    if (t_ref >= 0) {
      ++fired;
      ASSERT_EQ(r.atoms[0].ended_by, EndedBy::kInterrupt) << what;
      EXPECT_LE(t, t_ref + 1e-7) << what;  // never later than the reference sees it
      if (t < t_ref - kDt - 1e-7) {
        // Earlier than the reference: a window it stepped over; the condition holds there.
        const std::array<double, 3> q{r.final_state[0], r.final_state[1], r.final_state[2]};
        EXPECT_TRUE(holds(q)) << what << " ends at " << t << ", reference " << t_ref;
      }
    } else if (r.atoms[0].ended_by == EndedBy::kInterrupt) {
      // A window narrower than the reference's step: it must hold (to rounding).
      const double px = r.final_state[0], py = r.final_state[1];
      const double m = kind <= 1   ? half - std::abs(px - cx)
                       : kind == 2 ? half - std::abs(py - cy)
                                   : half - std::hypot(px - cx, py - cy);
      EXPECT_GE(m, -1e-9) << what;
    } else {
      EXPECT_NEAR(t, kT, 1e-12) << what;
    }
  }
  EXPECT_GT(fired, 250);
}

}  // namespace
}  // namespace mdle::automata
