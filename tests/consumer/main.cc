// Runs a unicycle plan through the installed mdle::automata library.
#include <cmath>
#include <cstdio>

#include "automata/executor.h"
#include "automata/model.h"

int main() {
  using namespace mdle::automata;
  Program program;
  program.model = MakeModel("unicycle", {});
  program.start = {0.0, 0.0, 0.0};
  const PlanSlots slots(*program.model);
  Atom straight;
  straight.name = "straight";
  straight.u = {Expression::Parse("1", slots.table), Expression::Parse("0", slots.table)};
  straight.T = 2.0;
  program.alphabet.Add(straight);
  Behaviour b;
  BehaviourItem item;
  item.atom.atom = 0;
  b.items.push_back(item);
  program.plan.behaviours.push_back(b);
  const ExecutionResult r = Execute(program);
  const bool ok = std::abs(r.final_state[0] - 2.0) < 1e-9 && r.length == 1;
  std::printf("consumer: x = %.9f, |pi| = %d: %s\n", r.final_state[0], r.length, ok ? "ok" : "WRONG");
  return ok ? 0 : 1;
}
