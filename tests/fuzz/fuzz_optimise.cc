// libFuzzer: a fuzzed program goes to the optimiser with a target, disks,
// backend and limits taken from its last bytes: no crash, no hang, no
// exception but InputError, and an answer always reaches its target.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "automata/error.h"
#include "automata/plan_io.h"
#include "optimise/backend.h"
#include "optimise/optimise.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace mdle;
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto byte = [&](std::size_t k) { return size > k ? data[size - 1 - k] : std::uint8_t{0}; };
  try {
    const automata::Program p = automata::LooksLikeJson(text)
                                    ? automata::ParseProgramJson(text, "fuzz.json")
                                    : automata::ParseProgramText(text, "fuzz.mdle");
    optimise::Target target;
    target.x = (static_cast<int>(byte(0)) - 128) / 16.0;
    target.y = (static_cast<int>(byte(1)) - 128) / 16.0;
    if (byte(2) & 1) target.theta = (static_cast<int>(byte(3)) - 128) / 32.0;
    target.tolerance = byte(4) & 1 ? 1e-6 : 1e-3;
    optimise::ScalingProblem problem = optimise::ProblemFromProgram(p, target);
    if (byte(5) & 1) {
      problem.disks.push_back(geometry::Disk{{problem.start.empty() ? 0.0 : problem.start[0], 0.0}, 1.0 + byte(6) / 16.0});
      problem.disks.push_back(geometry::Disk{{target.x, target.y}, 0.25 + byte(7) / 64.0});
    }
    optimise::OptimiseOptions o;
    o.backend = optimise::BackendNames()[byte(8) % 3];
    o.starts = 1 + byte(9) % 3;
    o.max_iterations = 20;
    o.search_words = problem.word.empty() || (byte(10) & 1) ? 1 + byte(10) % 2 : 0;
    o.time_limit_s = 1.0;
    o.max_disk_assignments = 4;
    const optimise::ScalingResult r = optimise::OptimiseScaling(problem, o);
    if (r.answer && !(r.miss <= target.tolerance)) std::abort();  // an answer reaches the target
    if (r.ok() && !r.answer) std::abort();
  } catch (const mdle::InputError&) {
  }
  return 0;
}
