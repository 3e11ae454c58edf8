// Optimal scaling of a two-atom behaviour, called as a library: the unicycle
// from (0, 0, 0) to (3, 4) with u_max = (1, 1.5) by [turn, straight]; the
// optimum turns atan2(4, 3) at 1.5 rad/s and drives 5 m at 1 m/s.
#include <cmath>
#include <cstdio>
#include <memory>

#include "automata/model.h"
#include "automata/plan.h"
#include "optimise/optimise.h"

int main() {
  using namespace mdle;
  auto model = std::make_shared<automata::Unicycle>();
  const automata::PlanSlots slots(*model);
  auto atom = [&](const char* name, const char* v, const char* omega) {
    automata::Atom a;
    a.name = name;
    a.u = {automata::Expression::Parse(v, slots.table), automata::Expression::Parse(omega, slots.table)};
    a.T = 1.0;
    return a;
  };
  optimise::ScalingProblem problem;
  problem.model = model;
  problem.alphabet.Add(atom("turn", "0", "1"));
  problem.alphabet.Add(atom("straight", "1", "0"));
  problem.start = {0, 0, 0};
  problem.word = {0, 1};  // [turn, straight]
  problem.target = {.x = 3, .y = 4};
  problem.u_max = {1.0, 1.5};
  problem.lambda = 0.1;

  optimise::OptimiseOptions options;
  options.backend = "ipopt";  // or "nlopt" (SLSQP), "nlopt-cobyla"
  const optimise::ScalingResult r = optimise::OptimiseScaling(problem, options);
  if (!r.ok()) {
    std::fprintf(stderr, "%s: %s\n", optimise::to_string(r.status), r.message.c_str());
    return 1;
  }
  std::printf("status %s, Pi = %.9f (T = %.9f, |pi| = %d)\n", optimise::to_string(r.status),
              r.performance, r.duration, r.length);
  for (std::size_t i = 0; i < r.word.size(); ++i)
    std::printf("  %s: alpha %.6f beta %.6f\n", problem.alphabet[r.word[i]].name.c_str(),
                r.alpha[i], r.beta[i]);
  const double expected = std::atan2(4.0, 3.0) / 1.5 + 5.0;
  std::printf("expected T = atan2(4,3)/1.5 + 5 = %.9f\n", expected);
  return std::abs(r.duration - expected) < 1e-6 ? 0 : 1;
}
