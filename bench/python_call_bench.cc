// The C++ side of bench/python_bench.py: one `verify` of a plan in a disk
// union, the work mdle.verify does (Certify, the report, the certificate as
// JSON text), timed without Python.
//   bench_python_call PLAN DISKS [HALF_WIDTH] [--benchmark_* flags]
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "automata/plan_io.h"
#include "geometry/disks.h"
#include "verify/certify.h"

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);  // takes the --benchmark_* flags out of argv
  if (argc < 3) {
    std::fprintf(stderr, "usage: bench_python_call PLAN DISKS [HALF_WIDTH] [--benchmark_* flags]\n");
    return 2;
  }
  const mdle::automata::Program program = mdle::automata::LoadProgram(argv[1]);
  const std::vector<mdle::geometry::Disk> disks = mdle::geometry::LoadDisks(argv[2]).PlainDisks();
  mdle::verify::CertifyOptions options;
  if (argc > 3)
    options.initial_half_widths.assign(static_cast<std::size_t>(program.model->num_states()), std::atof(argv[3]));
  benchmark::RegisterBenchmark("verify", [&](benchmark::State& state) {
    bool ok = true;
    for (auto _ : state) {
      const mdle::verify::Certificate c = mdle::verify::Certify(program, disks, options);
      auto report = mdle::verify::ReportToJson(c);
      std::string cert = mdle::verify::CertificateToJson(c).dump();
      ok = ok && c.ok();
      benchmark::DoNotOptimize(report);
      benchmark::DoNotOptimize(cert);
    }
    state.counters["certified"] = ok;
  })->Unit(benchmark::kMillisecond);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
