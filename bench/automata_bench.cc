// Executor throughput: atoms executed per second (docs/PERFORMANCE.md, "Executor").
//
// The 10,000-atom constant-control plan runs in closed form (exact arcs); the
// baseline is the same plan forced through the Dormand–Prince integrator
// (each control written as `c + 0 * t`, which reads t and so is not constant).
#include <benchmark/benchmark.h>

#include <random>

#include "automata/executor.h"
#include "automata/plan_io.h"

namespace mdle::automata {
namespace {

struct AtomSpec {
  const char* name;
  double v, omega;
};
constexpr AtomSpec kAtoms[] = {{"straight", 1.0, 0.0},  {"left", 0.8, 0.9},  {"right", 0.8, -0.9},
                               {"tight_left", 0.4, 1.4}, {"tight_right", 0.4, -1.4}, {"spin", 0.0, 1.0}};

// `n` scaled atoms drawn from a 6-atom unicycle alphabet, in behaviours of 10.
// numerical: controls read t (forces the integrator); interrupts: each atom
// watches a state condition that never fires (cost of locating).
Program ConstantPlan(int n, bool numerical, bool interrupts) {
  Program p;
  p.model = std::make_shared<Unicycle>();
  p.start = {0, 0, 0};
  const PlanSlots slots(*p.model);
  for (const auto& a : kAtoms) {
    Atom atom;
    atom.name = a.name;
    const std::string tail = numerical ? " + 0 * t" : "";
    atom.u.push_back(Expression::Parse(std::to_string(a.v) + tail, slots.table));
    atom.u.push_back(Expression::Parse(std::to_string(a.omega) + tail, slots.table));
    if (interrupts) atom.interrupt = Expression::Parse("x * x + y * y > 1e12", slots.table);
    atom.T = 1.0;
    p.alphabet.Add(std::move(atom));
  }
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> pick(0, 5);
  std::uniform_real_distribution<double> alpha(-1.0, 1.0), beta(0.2, 1.5);
  for (int i = 0; i < n; i += 10) {
    Behaviour b;
    for (int k = 0; k < 10 && i + k < n; ++k) {
      BehaviourItem item;
      item.atom.atom = pick(rng);
      item.atom.alpha = alpha(rng);
      item.atom.beta = beta(rng);
      b.items.push_back(item);
    }
    p.plan.behaviours.push_back(std::move(b));
  }
  return p;
}

// `n` feedback atoms: heading regulation omega = -k (theta - target) and a
// speed law reading the state, each ended by an interrupt on the state.
Program FeedbackPlan(int n) {
  Program p;
  p.model = std::make_shared<Unicycle>();
  p.start = {0, 0, 0};
  const PlanSlots slots(*p.model);
  auto parse = [&](const std::string& s) { return Expression::Parse(s, slots.table); };
  for (int k = 0; k < 4; ++k) {
    const double target = -1.5 + k;
    Atom a;
    a.name = "regulate" + std::to_string(k);
    a.u = {parse("1 / (1 + 0.01 * (x * x + y * y))"), parse("-2 * (theta - " + std::to_string(target) + ")")};
    a.interrupt = parse("abs(theta - " + std::to_string(target) + ") < 0.01");
    a.T = 1.0;
    p.alphabet.Add(std::move(a));
  }
  std::mt19937 rng(2);
  std::uniform_int_distribution<int> pick(0, 3);
  Behaviour b;
  for (int i = 0; i < n; ++i) {
    BehaviourItem item;
    item.atom.atom = pick(rng);
    b.items.push_back(item);
  }
  p.plan.behaviours.push_back(std::move(b));
  return p;
}

void RunPlan(benchmark::State& state, const Program& p) {
  std::int64_t atoms = 0;
  for (auto _ : state) {
    const ExecutionResult r = Execute(p);
    benchmark::DoNotOptimize(r.final_state.data());
    atoms += static_cast<std::int64_t>(r.atoms.size());
  }
  state.SetItemsProcessed(atoms);
}

// 10,000 constant-control atoms, closed form (the figure the aim is about).
void BM_ConstantPlanClosedForm(benchmark::State& state) {
  RunPlan(state, ConstantPlan(10000, false, false));
}
BENCHMARK(BM_ConstantPlanClosedForm)->Unit(benchmark::kMillisecond);

// Baseline: the same 10,000 atoms through the numerical integrator.
void BM_ConstantPlanIntegrated(benchmark::State& state) {
  RunPlan(state, ConstantPlan(10000, true, false));
}
BENCHMARK(BM_ConstantPlanIntegrated)->Unit(benchmark::kMillisecond);

// Closed form while watching a state interrupt (sampled along each arc).
void BM_ConstantPlanClosedFormWatched(benchmark::State& state) {
  RunPlan(state, ConstantPlan(10000, false, true));
}
BENCHMARK(BM_ConstantPlanClosedFormWatched)->Unit(benchmark::kMillisecond);

// The same, integrated: interrupts checked on the dense output.
void BM_ConstantPlanIntegratedWatched(benchmark::State& state) {
  RunPlan(state, ConstantPlan(10000, true, true));
}
BENCHMARK(BM_ConstantPlanIntegratedWatched)->Unit(benchmark::kMillisecond);

// 1,000 feedback atoms (u depends on the state) with located interrupts.
void BM_FeedbackPlan(benchmark::State& state) { RunPlan(state, FeedbackPlan(1000)); }
BENCHMARK(BM_FeedbackPlan)->Unit(benchmark::kMillisecond);

// Declared models (issue 15): `n` feedback atoms on a four-state model, the
// built-in car (baseline, closed form never applies: the controls read the
// state) against the declared trailer of cases/models/trailer.mdle, in the
// same run. Each atom steers its last state towards a target and ends when
// it is within 0.01.
std::string FourStatePlan(const std::string& model, const std::string& second, const std::string& last,
                          int n) {
  std::string t = model + "\n";
  for (int k = 0; k < 4; ++k) {
    const std::string target = std::to_string(0.3 * (k - 1.5));
    t += "atom r" + std::to_string(k) + " u = (v = 1 / (1 + 0.01 * (x * x + y * y)), " + second + " = -2 * (" +
         last + " - " + target + ")) until abs(" + last + " - " + target + ") < 0.01 for 1\n";
  }
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> pick(0, 3);
  t += "plan {\n";
  for (int i = 0; i < n; ++i) t += " r" + std::to_string(pick(rng));
  return t + "\n}\n";
}

constexpr const char* kTrailer =
    "model trailer(d = 1) {\n state x, y, theta, phi\n controls v, steer\n x' = v * cos(theta)\n"
    " y' = v * sin(theta)\n theta' = steer\n phi' = v / d * sin(theta - phi)\n}";

void BM_FeedbackCar(benchmark::State& state) {
  RunPlan(state, ParseProgramText(FourStatePlan("model car", "steer", "phi", 1000), "car"));
}
BENCHMARK(BM_FeedbackCar)->Unit(benchmark::kMillisecond);

void BM_FeedbackDeclaredTrailer(benchmark::State& state) {
  RunPlan(state, ParseProgramText(FourStatePlan(kTrailer, "steer", "theta", 1000), "trailer"));
}
BENCHMARK(BM_FeedbackDeclaredTrailer)->Unit(benchmark::kMillisecond);

// The same trailer flow through the built-in-free path but written as the
// unicycle with the trailer's state: the declared unicycle (models/unicycle.mdle)
// against the built-in on the feedback plan above.
void BM_FeedbackDeclaredUnicycle(benchmark::State& state) {
  const std::string decl =
      "model unicycle {\n state x, y, theta\n controls v, omega\n x' = v * cos(theta)\n"
      " y' = v * sin(theta)\n theta' = omega\n}";
  Program p = FeedbackPlan(1000);
  p.model = ParseModelText(decl, "unicycle.mdle");
  RunPlan(state, p);
}
BENCHMARK(BM_FeedbackDeclaredUnicycle)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace mdle::automata

BENCHMARK_MAIN();
