// The whole use of the optimiser as a library (the example of
// optimise/optimise.h): a program, a target and the disks to stay in; the
// best scalings, their word, and a certificate that the optimised plan
// stays inside. Exits 0 when certified at the known optimum,
// T = atan2(4, 3) / 1.5 + 5.
#include <cmath>
#include <cstdio>

#include "automata/plan_io.h"
#include "optimise/optimise.h"
#include "verify/certify.h"

int main(int argc, char** argv) {
  using namespace mdle;
  const automata::Program program = automata::LoadProgram(argc > 1 ? argv[1] : MDLE_EXAMPLE_PLAN);
  optimise::ScalingProblem problem = optimise::ProblemFromProgram(program, {.x = 3, .y = 4});
  problem.disks = {{{0, 0}, 3.0}, {{3, 4}, 3.0}};
  const optimise::ScalingResult r = optimise::OptimiseScaling(problem, {.backend = "ipopt"});
  if (!r.ok()) return std::fprintf(stderr, "%s: %s\n", optimise::to_string(r.status), r.message.c_str()), 1;
  for (std::size_t i = 0; i < r.word.size(); ++i)
    std::printf("%s: alpha %.6f, beta %.6f\n", program.alphabet[r.word[i]].name.c_str(), r.alpha[i], r.beta[i]);
  const verify::Certificate cert = verify::Certify(optimise::ScaledProgram(program, r), problem.disks);
  std::printf("%s, Pi %.9f, %s\n", optimise::to_string(r.status), r.performance, verify::to_string(cert.verdict));

  const double expected = std::atan2(4.0, 3.0) / 1.5 + 5.0;
  return cert.verdict == verify::Verdict::kCertified && std::abs(r.duration - expected) < 1e-6 ? 0 : 1;
}
