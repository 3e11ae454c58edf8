#include "optimise/optimise.h"

#include <gtest/gtest.h>

#include <cmath>

#include "automata/executor.h"
#include "optimise/backend.h"

namespace {

using mdle::automata::Alphabet;
using mdle::automata::Atom;
using mdle::automata::Expression;
using mdle::automata::Model;
using mdle::automata::PlanSlots;
using namespace mdle::optimise;

Atom MakeAtom(const Model& model, const std::string& name, std::vector<std::string> u,
              double T = 1.0, std::optional<std::string> interrupt = std::nullopt) {
  const PlanSlots slots(model);
  Atom a;
  a.name = name;
  for (const auto& e : u) a.u.push_back(Expression::Parse(e, slots.table));
  if (interrupt) a.interrupt = Expression::Parse(*interrupt, slots.table);
  a.T = T;
  return a;
}

ScalingProblem UnicycleProblem(std::vector<int> word, Target target) {
  ScalingProblem p;
  p.model = std::make_shared<mdle::automata::Unicycle>();
  p.alphabet.Add(MakeAtom(*p.model, "turn", {"0", "1"}));
  p.alphabet.Add(MakeAtom(*p.model, "straight", {"1", "0"}));
  p.start = {0, 0, 0};
  p.word = std::move(word);
  p.target = target;
  p.u_max = {1.0, 1.5};
  p.lambda = 0.1;
  return p;
}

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
    ASSERT_EQ(r.status, Status::kOptimal) << backend << ": " << r.message;
    EXPECT_NEAR(r.duration, expected, 1e-6) << backend;
    EXPECT_NEAR(r.performance, expected + 0.2, 1e-6) << backend;
    EXPECT_EQ(r.length, 2);
    EXPECT_NEAR(r.final_state[0], 3.0, 1e-6);
    EXPECT_NEAR(r.final_state[1], 4.0, 1e-6);
    EXPECT_NEAR(std::abs(r.alpha[0]), 1.5, 1e-6);
    EXPECT_NEAR(r.alpha[1], 1.0, 1e-6);
  }
}

}  // namespace
