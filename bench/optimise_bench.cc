// Solve time and iterations of the scaling optimiser per backend, for 1- to
// 6-atom words of the unicycle, and the word search with K = 3. COBYLA
// (derivative-free) is the baseline measured in the same run.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>

#include "automata/model.h"
#include "automata/plan.h"
#include "optimise/optimise.h"

namespace {

using namespace mdle;

optimise::ScalingProblem Problem(int atoms) {
  optimise::ScalingProblem p;
  p.model = std::make_shared<automata::Unicycle>();
  const automata::PlanSlots slots(*p.model);
  auto atom = [&](const char* name, const char* v, const char* w) {
    automata::Atom a;
    a.name = name;
    a.u = {automata::Expression::Parse(v, slots.table), automata::Expression::Parse(w, slots.table)};
    a.T = 1.0;
    return a;
  };
  p.alphabet.Add(atom("turn", "0", "1"));
  p.alphabet.Add(atom("straight", "1", "0"));
  p.start = {0, 0, 0};
  p.u_max = {1, 1.5};
  p.lambda = 0.1;
  // [straight] to (3, 0); [turn, straight, turn, ...] to (3, 4) (heading 0 from 3 atoms on).
  if (atoms == 1) {
    p.word = {1};
    p.target = {3, 0};
  } else {
    for (int i = 0; i < atoms; ++i) p.word.push_back(i % 2 == 0 ? 0 : 1);
    p.target = {3, 4};
    if (atoms >= 3) p.target.theta = 0.0;
  }
  return p;
}

void Solve(benchmark::State& state, const char* backend) {
  const optimise::ScalingProblem p = Problem(static_cast<int>(state.range(0)));
  optimise::OptimiseOptions o;
  o.backend = backend;
  o.starts = 1;
  o.try_dropping_atoms = false;
  double iterations = 0, ok = 0, runs = 0;
  for (auto _ : state) {
    const optimise::ScalingResult r = optimise::OptimiseScaling(p, o);
    benchmark::DoNotOptimize(r.performance);
    iterations += r.iterations;
    ok += r.ok() ? 1 : 0;
    ++runs;
  }
  state.counters["iterations"] = iterations / runs;
  state.counters["optimal"] = ok / runs;
}

void BM_Ipopt(benchmark::State& s) { Solve(s, "ipopt"); }
void BM_NloptSlsqp(benchmark::State& s) { Solve(s, "nlopt"); }
void BM_CobylaBaseline(benchmark::State& s) { Solve(s, "nlopt-cobyla"); }
BENCHMARK(BM_Ipopt)->DenseRange(1, 6)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NloptSlsqp)->DenseRange(1, 6)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CobylaBaseline)->DenseRange(1, 6)->Unit(benchmark::kMillisecond);

void BM_WordSearchK3(benchmark::State& state) {
  optimise::ScalingProblem p = Problem(2);
  p.word.clear();
  optimise::OptimiseOptions o;
  o.backend = state.range(0) == 0 ? "nlopt" : "ipopt";
  o.search_words = 3;
  double words = 0, runs = 0;
  for (auto _ : state) {
    const optimise::ScalingResult r = optimise::OptimiseScaling(p, o);
    benchmark::DoNotOptimize(r.performance);
    words += r.words_tried;
    ++runs;
  }
  state.counters["words"] = words / runs;
  state.SetLabel(o.backend);
}
BENCHMARK(BM_WordSearchK3)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
