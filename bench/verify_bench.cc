// The certifier's speed: constant-control atoms certified per second against
// 10, 100 and 1,000 disks, feedback atoms per second, `any` timing as the
// plan grows, and, in the same run, a plain floating-point check of the same
// trajectories (sampled points in disks) to show what soundness costs.
#include <benchmark/benchmark.h>

#include <memory>
#include <random>

#include "automata/executor.h"
#include "automata/plan_io.h"
#include "geometry/predicates.h"
#include "verify/certify.h"

namespace {

using mdle::geometry::Disk;
using nlohmann::json;

// A chain of `n` disks of radius 1 along the x axis, 1.2 apart, and a
// one-atom plan along it (arc of small curvature) of length ~1.
struct Setup {
  mdle::automata::Program program;
  std::vector<Disk> disks;
};

Setup Make(int disks, const std::string& omega, int atoms = 1, bool interrupt = false) {
  Setup s;
  for (int i = 0; i < disks; ++i) s.disks.push_back(Disk{{1.2 * i, 0.0}, 1.0});
  json alphabet = {{"a", {{"u", {"1", omega}}, {"T", 1.0}}}};
  if (interrupt) alphabet["a"]["interrupt"] = "x > 1000";
  json word = json::array();
  for (int k = 0; k < atoms; ++k) word.push_back({{"atom", "a"}, {"alpha", 1}, {"beta", 1}});
  const json doc = {{"format", "mdle-plan/1"}, {"model", "unicycle"}, {"start", {0.0, 0.0, 0.0}},
                    {"alphabet", alphabet}, {"plan", json::array({word})}};
  s.program = mdle::automata::ProgramFromJson(doc, "bench");
  return s;
}

void BM_CertifyConstant(benchmark::State& state) {
  const Setup s = Make(static_cast<int>(state.range(0)), "0.1");
  for (auto _ : state) {
    auto c = mdle::verify::Certify(s.program, s.disks);
    if (!c.ok()) state.SkipWithError("not certified");
    benchmark::DoNotOptimize(c);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CertifyConstant)->Arg(10)->Arg(100)->Arg(1000);

// The same with one Certifier (disk index built once) and the program shared,
// not copied: what the planner, batches and repeated calls pay.
void BM_CertifyConstantReuse(benchmark::State& state) {
  const Setup s = Make(static_cast<int>(state.range(0)), "0.1");
  const mdle::verify::Certifier certifier(s.disks);
  const auto program = std::make_shared<const mdle::automata::Program>(s.program);
  for (auto _ : state) {
    auto c = certifier.Certify(program);
    if (!c.ok()) state.SkipWithError("not certified");
    benchmark::DoNotOptimize(c);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CertifyConstantReuse)->Arg(10)->Arg(100)->Arg(1000);

// Baseline: execute, then test 100 sampled points in the disks in double.
void BM_FloatCheckConstant(benchmark::State& state) {
  const Setup s = Make(static_cast<int>(state.range(0)), "0.1");
  const mdle::geometry::DiskUnion u(s.disks);
  mdle::automata::ExecuteOptions eo;
  eo.sample_dt = 0.01;
  for (auto _ : state) {
    const auto r = mdle::automata::Execute(s.program, eo);
    bool inside = true;
    for (const auto& p : r.trajectory) {
      bool in = false;
      for (int i : u.Candidates({p.x[0], p.x[1], p.x[0], p.x[1]})) {
        const auto& d = s.disks[i];
        in = in || (d.center - mdle::geometry::Point(p.x[0], p.x[1])).squaredNorm() <= d.radius * d.radius;
      }
      inside = inside && in;
    }
    benchmark::DoNotOptimize(inside);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FloatCheckConstant)->Arg(10)->Arg(100)->Arg(1000);

void BM_CertifyFeedback(benchmark::State& state) {
  const Setup s = Make(100, "-0.5 * theta + 0.1");
  for (auto _ : state) {
    auto c = mdle::verify::Certify(s.program, s.disks);
    if (!c.ok()) state.SkipWithError("not certified");
    benchmark::DoNotOptimize(c);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CertifyFeedback);

void BM_FloatCheckFeedback(benchmark::State& state) {
  const Setup s = Make(100, "-0.5 * theta + 0.1");
  mdle::automata::ExecuteOptions eo;
  eo.sample_dt = 0.01;
  for (auto _ : state) {
    const auto r = mdle::automata::Execute(s.program, eo);
    bool inside = true;
    for (const auto& p : r.trajectory) inside = inside && mdle::geometry::PointInUnion({p.x[0], p.x[1]}, s.disks);
    benchmark::DoNotOptimize(inside);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FloatCheckFeedback);

// `any` timing, interruptible atoms: cost as the plan grows (atoms per plan).
void BM_CertifyAnyTiming(benchmark::State& state) {
  const int atoms = static_cast<int>(state.range(0));
  const Setup s = Make(atoms + 2, "0", atoms, true);
  mdle::verify::CertifyOptions o;
  o.timing = mdle::verify::Timing::kAny;
  for (auto _ : state) {
    auto c = mdle::verify::Certify(s.program, s.disks, o);
    benchmark::DoNotOptimize(c);
  }
  state.SetItemsProcessed(state.iterations() * atoms);
}
BENCHMARK(BM_CertifyAnyTiming)->Arg(1)->Arg(4)->Arg(16)->Arg(64);

void BM_CertifyExecutedTiming(benchmark::State& state) {
  const int atoms = static_cast<int>(state.range(0));
  const Setup s = Make(atoms + 2, "0", atoms, true);
  for (auto _ : state) {
    auto c = mdle::verify::Certify(s.program, s.disks);
    benchmark::DoNotOptimize(c);
  }
  state.SetItemsProcessed(state.iterations() * atoms);
}
BENCHMARK(BM_CertifyExecutedTiming)->Arg(1)->Arg(4)->Arg(16)->Arg(64);

}  // namespace

BENCHMARK_MAIN();
