#pragma once
// Scaling problems the optimiser's tests share (test code only).
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "automata/model.h"
#include "automata/plan.h"
#include "optimise/optimise.h"

namespace mdle::optimise::testing {

inline automata::Atom MakeAtom(const automata::Model& model, const std::string& name,
                               std::vector<std::string> u, double T = 1.0,
                               std::optional<std::string> interrupt = std::nullopt) {
  const automata::PlanSlots slots(model);
  automata::Atom a;
  a.name = name;
  for (const auto& e : u) a.u.push_back(automata::Expression::Parse(e, slots.table));
  if (interrupt) a.interrupt = automata::Expression::Parse(*interrupt, slots.table);
  a.T = T;
  return a;
}

/// The unicycle from (0, 0, 0) with u_max (1, 1.5) and lambda 0.1: atoms
/// turn (0, v = 0, omega = 1) and straight (1, v = 1, omega = 0); with `arc`
/// also arc (2, v = 1, omega = 1: radius 1 whatever alpha).
inline ScalingProblem UnicycleProblem(std::vector<int> word, Target target, bool arc = false) {
  ScalingProblem p;
  p.model = std::make_shared<automata::Unicycle>();
  p.alphabet.Add(MakeAtom(*p.model, "turn", {"0", "1"}));
  p.alphabet.Add(MakeAtom(*p.model, "straight", {"1", "0"}));
  if (arc) p.alphabet.Add(MakeAtom(*p.model, "arc", {"1", "1"}));
  p.start = {0, 0, 0};
  p.word = std::move(word);
  p.target = target;
  p.u_max = {1.0, 1.5};
  p.lambda = 0.1;
  return p;
}

/// Parallel parking: the car (wheelbase 0.5, |v|, |steer rate| <= 1) from
/// (0, 0, 0, 0) to (1, 0.5, 0) by [wheel, cruise] x 3, lambda 0.1.
inline ScalingProblem CarParallelParkProblem() {
  ScalingProblem p;
  p.model = std::make_shared<automata::Car>(0.5);
  p.alphabet.Add(MakeAtom(*p.model, "cruise", {"1", "0"}));
  p.alphabet.Add(MakeAtom(*p.model, "wheel", {"0", "1"}, 0.6));
  p.start = {0, 0, 0, 0};
  p.u_max = {1, 1};
  p.word = {1, 0, 1, 0, 1, 0};
  p.target = {1.0, 0.5, 0.0};
  p.lambda = 0.1;
  return p;
}

}  // namespace mdle::optimise::testing
