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

// Declared models (issue 15): one feedback atom on a four-state model
// certified in a chain of 100 disks, the built-in car (baseline) against the
// declared trailer, in the same run.
mdle::automata::Program FourState(const std::string& model, const std::string& second) {
  return mdle::automata::ParseProgramText(
      model + "\nstart (0, 0, 0, 0.1)\natom a u = (v = 1, " + second + " = -0.5 * theta + 0.1) for 1\nplan { a }\n",
      "bench");
}

void CertifyLoop(benchmark::State& state, const mdle::automata::Program& p) {
  const Setup s = Make(100, "0");
  for (auto _ : state) {
    auto c = mdle::verify::Certify(p, s.disks);
    if (!c.ok()) state.SkipWithError("not certified");
    benchmark::DoNotOptimize(c);
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_CertifyFeedbackCar(benchmark::State& state) { CertifyLoop(state, FourState("model car", "steer")); }
BENCHMARK(BM_CertifyFeedbackCar);

void BM_CertifyFeedbackDeclaredTrailer(benchmark::State& state) {
  CertifyLoop(state, FourState("model trailer(d = 1) {\n state x, y, theta, phi\n controls v, steer\n"
                               " x' = v * cos(theta)\n y' = v * sin(theta)\n theta' = steer\n"
                               " phi' = v / d * sin(theta - phi)\n}",
                               "steer"));
}
BENCHMARK(BM_CertifyFeedbackDeclaredTrailer);

// The float baseline: execute, sample every 0.01 s, test each sample in the disks.
void FloatCheckLoop(benchmark::State& state, const Setup& s) {
  mdle::automata::ExecuteOptions eo;
  eo.sample_dt = 0.01;
  for (auto _ : state) {
    const auto r = mdle::automata::Execute(s.program, eo);
    bool inside = true;
    for (const auto& p : r.trajectory) inside = inside && mdle::geometry::PointInUnion({p.x[0], p.x[1]}, s.disks);
    benchmark::DoNotOptimize(inside);
  }
}

void BM_FloatCheckFeedback(benchmark::State& state) {
  const Setup s = Make(100, "-0.5 * theta + 0.1");
  FloatCheckLoop(state, s);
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


// A 20-atom plan with interrupts: ten drives `until x > k + 1` (their
// timers 2 s never run out), each followed by a small turn and back, from
// a box of half width `box` (x, y) and box / 2 (theta), under a disturbance
// bound `dist` on both controls, along a chain of disks of radius 1.
Setup Interrupts(double box, double dist, mdle::verify::CertifyOptions& o) {
  Setup s;
  for (int i = 0; i < 14; ++i) s.disks.push_back(Disk{{1.0 * i - 1.0, 0.0}, 1.0});
  json alphabet = json::object();
  json word = json::array();
  for (int k = 0; k < 10; ++k) {
    const std::string name = "to" + std::to_string(k + 1);
    alphabet[name] = {{"u", {"1", "0"}}, {"interrupt", "x > " + std::to_string(k + 1)}, {"T", 2.0}};
    word.push_back({{"atom", name}, {"alpha", 1}, {"beta", 1}});
    word.push_back({{"atom", "wiggle"}, {"alpha", k % 2 ? -1 : 1}, {"beta", 1}});
  }
  alphabet["wiggle"] = {{"u", {"0", "0.5"}}, {"T", 0.2}};
  const json doc = {{"format", "mdle-plan/1"}, {"model", "unicycle"}, {"start", {0.0, 0.0, 0.0}},
                    {"alphabet", alphabet}, {"plan", json::array({word})}};
  s.program = mdle::automata::ProgramFromJson(doc, "bench");
  o.initial_half_widths = {box, box, box / 2};
  if (dist > 0) o.disturbance = {dist, dist};
  return s;
}

// The 20-atom plan from a 2 cm box: the figure (< 50 ms).
void BM_Certify20AtomsInterruptsBox(benchmark::State& state) {
  mdle::verify::CertifyOptions o;
  const Setup s = Interrupts(0.02, 0.0, o);
  for (auto _ : state) {
    auto c = mdle::verify::Certify(s.program, s.disks, o);
    if (!c.ok()) state.SkipWithError("not certified");
    benchmark::DoNotOptimize(c);
  }
  state.SetItemsProcessed(state.iterations() * 20);
}
BENCHMARK(BM_Certify20AtomsInterruptsBox)->Unit(benchmark::kMillisecond);

// Its float baseline in the same run: one executor run, points sampled every 0.01 s.
void BM_FloatCheck20AtomsInterrupts(benchmark::State& state) {
  mdle::verify::CertifyOptions o;
  const Setup s = Interrupts(0.0, 0.0, o);
  FloatCheckLoop(state, s);
  state.SetItemsProcessed(state.iterations() * 20);
}
BENCHMARK(BM_FloatCheck20AtomsInterrupts)->Unit(benchmark::kMillisecond);

// Certifies the 20-atom plan from a box of half width `box` under a
// disturbance bound `dist`; counts whether every run certified.
void RunInterrupts(benchmark::State& state, double box, double dist) {
  mdle::verify::CertifyOptions o;
  const Setup s = Interrupts(box, dist, o);
  bool ok = true;
  for (auto _ : state) {
    auto c = mdle::verify::Certify(s.program, s.disks, o);
    ok = ok && c.ok();
    benchmark::DoNotOptimize(c);
  }
  state.counters["certified"] = ok;
}

// Cost against the box's half width (mm) ...
void BM_CertifyBoxWidth(benchmark::State& state) { RunInterrupts(state, state.range(0) * 1e-3, 0.0); }
BENCHMARK(BM_CertifyBoxWidth)->Arg(0)->Arg(5)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMillisecond);

// ... and against the disturbance bound (per mille of the unit controls), point start.
void BM_CertifyDisturbance(benchmark::State& state) { RunInterrupts(state, 0.0, state.range(0) * 1e-3); }
BENCHMARK(BM_CertifyDisturbance)->Arg(0)->Arg(2)->Arg(5)->Arg(10)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
