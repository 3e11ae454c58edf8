// libFuzzer: a fuzzed program runs through the executor and the certifier
// with small limits: no crash, no hang, no exception but InputError.
#include <cstddef>
#include <cstdint>
#include <string>

#include "automata/error.h"
#include "automata/executor.h"
#include "automata/plan_io.h"
#include "geometry/types.h"
#include "verify/certify.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace mdle;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const automata::Program p = automata::LooksLikeJson(text)
                                    ? automata::ParseProgramJson(text, "fuzz.json")
                                    : automata::ParseProgramText(text, "fuzz.mdle");
    automata::ExecuteOptions options;
    options.max_steps_per_atom = 20000;
    options.max_time = 50.0;
    (void)automata::Execute(p, options);
    std::vector<geometry::Disk> disks = {geometry::Disk{{0.0, 0.0}, 5.0}};
    verify::CertifyOptions copt;
    copt.max_pieces = 2000;
    copt.budget_ms = 300;  // well inside the fuzzer's 10 s per input
    copt.max_depth = 12;
    (void)verify::Certify(p, disks, copt);
  } catch (const mdle::InputError&) {
  }
  return 0;
}
