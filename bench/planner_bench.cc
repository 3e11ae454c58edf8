// Benchmarks of the reactive planner: one partial plan (sense, field,
// control point, closed form, execute), whole runs on generated 20 x 20
// worlds of 10, 60 and 300 obstacles, and growth with the sensor rays.
// Baseline in the same run: the closed-form choice alone (no sensing, no
// execution).
#include <benchmark/benchmark.h>

#include "geometry/generate.h"
#include "geometry/world.h"
#include "planner/planner.h"
#include "planner/simulate.h"
#include "planner/steer.h"

namespace {

using namespace mdle;

geometry::Case World(int obstacles, int eye_rays = 9) {
  geometry::GenerateOptions g;
  g.seed = 7;
  g.obstacles = obstacles;
  g.max_radius = 1.0;
  geometry::Case c = geometry::GenerateCase(g);
  c.robot.sensors.eye.rays = eye_rays;
  return c;
}

// Baseline: the closed-form steering choice alone.
void BM_ClosedFormSteer(benchmark::State& state) {
  const geometry::Robot robot;
  const planner::PlannerAlphabet a(planner::BuiltinAlphabet(robot, 0.1), robot, {});
  planner::SteerRequest q;
  q.state = {0, 0, 0.3};
  q.target = planner::Point(0.8, 0.9);
  q.disk = geometry::Disk{planner::Point(0, 0), 1.3};
  for (auto _ : state) benchmark::DoNotOptimize(planner::ClosedFormSteerer().Steer(a, q));
}
BENCHMARK(BM_ClosedFormSteer);

// A whole run; reports time per partial plan as a counter.
void BM_Run(benchmark::State& state) {
  const geometry::Case c = World(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const planner::PlannerOptions o = planner::PlannerOptions::FromCase(geometry::TaskOf(c), "");
  const planner::ReactivePlanner p(geometry::TaskOf(c), planner::AlphabetForCase(geometry::TaskOf(c), "", o.lambda), o);
  int plans = 0, reached = 0, runs = 0;
  for (auto _ : state) {
    planner::WorldModel m;
    const planner::RunResult r = planner::SimulateRun(p, c, m, 0);
    plans += r.figures.partial_plans;
    reached += r.figures.reached;
    ++runs;
  }
  state.counters["partial_plans"] = static_cast<double>(plans) / runs;
  state.counters["reached"] = static_cast<double>(reached) / runs;
  state.counters["per_plan"] =
      benchmark::Counter(plans, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Run)
    ->Args({10, 9})
    ->Args({60, 9})
    ->Args({300, 9})
    ->Args({60, 3})
    ->Args({60, 27})
    ->Args({60, 81})
    ->Unit(benchmark::kMillisecond);

// Repeat run (learning) on a 60-obstacle world.
void BM_LearnedRun(benchmark::State& state) {
  const geometry::Case c = World(60);
  const planner::PlannerOptions o = planner::PlannerOptions::FromCase(geometry::TaskOf(c), "");
  const planner::ReactivePlanner p(geometry::TaskOf(c), planner::AlphabetForCase(geometry::TaskOf(c), "", o.lambda), o);
  planner::WorldModel m;
  (void)planner::SimulateRun(p, c, m, 0);
  for (auto _ : state) {
    planner::WorldModel copy = m;
    benchmark::DoNotOptimize(planner::SimulateRun(p, c, copy, 1));
  }
}
BENCHMARK(BM_LearnedRun)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
