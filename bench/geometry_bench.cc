// Geometry speed: ray casts with the grid index vs brute force (60-obstacle
// world), a full `sense` scan, and exact arc-in-union queries vs a plain
// floating-point check, against 10, 100 and 1000 disks.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "geometry/generate.h"
#include "geometry/predicates.h"
#include "geometry/sensors.h"

namespace {

using namespace mdle::geometry;

const Case& World60() {
  static const Case c = [] {
    GenerateOptions o;
    o.seed = 60;
    o.obstacles = 60;
    o.min_gap = 0.3;
    return GenerateCase(o);
  }();
  return c;
}

struct Rays {
  std::vector<Point> origins, dirs;
};

const Rays& RandomRays() {
  static const Rays r = [] {
    Rays out;
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> U(0.2, 19.8), A(0, 2 * M_PI);
    while (out.origins.size() < 4096) {
      const Point p(U(rng), U(rng));
      if (Clearance(World60().world, p) <= 0) continue;
      const double a = A(rng);
      out.origins.push_back(p);
      out.dirs.push_back({std::cos(a), std::sin(a)});
    }
    return out;
  }();
  return r;
}

void BM_RayCastIndexed(benchmark::State& st) {
  const World& w = World60().world;
  const Rays& r = RandomRays();
  size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(RayCast(w, r.origins[i & 4095], r.dirs[i & 4095], 2.0));
    ++i;
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_RayCastIndexed);

void BM_RayCastBruteForce(benchmark::State& st) {
  const World& w = World60().world;
  const Rays& r = RandomRays();
  size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(RayCastBruteForce(w, r.origins[i & 4095], r.dirs[i & 4095], 2.0));
    ++i;
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_RayCastBruteForce);

// One full scan (9 eye + 6 body + 3 tail rays) at random free poses.
void BM_SenseScan(benchmark::State& st) {
  const Case& c = World60();
  const Rays& r = RandomRays();
  size_t i = 0;
  for (auto _ : st) {
    const Point& p = r.origins[i & 4095];
    benchmark::DoNotOptimize(Sense(c.world, c.robot.sensors, {p.x(), p.y(), 0.1 * i}));
    ++i;
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_SenseScan);

// n disks covering a 20 x 20 field; arcs of length ~0.5 from random points inside the union.
struct ArcSet {
  std::vector<Disk> disks;
  std::vector<Arc> arcs;
};

ArcSet MakeArcs(int n) {
  ArcSet s;
  std::mt19937_64 rng(n);
  const double side = 20.0;
  const double r = 1.3 * side / std::sqrt(static_cast<double>(n));
  std::uniform_real_distribution<double> U(0, side), A(0, 2 * M_PI), R(1.0, 5.0), J(-0.2, 0.2);
  const int k = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  for (int i = 0; i < n; ++i)
    s.disks.push_back({{(i % k + 0.5) * side / k + J(rng) * r, (i / k + 0.5) * side / k + J(rng) * r},
                       r * (0.8 + 0.2 * (J(rng) + 0.2))});
  for (int i = 0; i < 1024; ++i) {
    const double R0 = R(rng);
    const Point c(U(rng), U(rng));
    const double a = A(rng);
    s.arcs.push_back(Arc::FromAngles(c, R0, a, 0.5 / R0 * (i % 2 ? 1 : -1)));
  }
  return s;
}

void BM_ArcInUnionExact(benchmark::State& st) {
  const ArcSet s = MakeArcs(static_cast<int>(st.range(0)));
  const DiskUnion u(s.disks);
  size_t i = 0;
  int64_t inside = 0;
  for (auto _ : st) {
    inside += u.ContainsArc(s.arcs[i & 1023]);
    ++i;
  }
  st.counters["inside_share"] = static_cast<double>(inside) / st.iterations();
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_ArcInUnionExact)->Arg(10)->Arg(100)->Arg(1000);

// Baseline: the same algorithm in plain doubles over every disk (no index, no filter, not exact).
void BM_ArcInUnionPlainDouble(benchmark::State& st) {
  const ArcSet s = MakeArcs(static_cast<int>(st.range(0)));
  size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(inexact::ArcInUnion(s.arcs[i & 1023], s.disks));
    ++i;
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_ArcInUnionPlainDouble)->Arg(10)->Arg(100)->Arg(1000);

void BM_SegmentInUnionExact(benchmark::State& st) {
  const ArcSet s = MakeArcs(static_cast<int>(st.range(0)));
  const DiskUnion u(s.disks);
  size_t i = 0;
  for (auto _ : st) {
    const Arc& a = s.arcs[i & 1023];
    benchmark::DoNotOptimize(u.ContainsSegment(a.StartPoint(), a.EndPoint()));
    ++i;
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_SegmentInUnionExact)->Arg(100);

}  // namespace

BENCHMARK_MAIN();
