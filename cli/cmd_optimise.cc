// `mdle optimise PLAN --target x,y[,theta] [--tolerance e] [--disks DISKS]
// [--backend ipopt|nlopt|nlopt-cobyla] [--search-words K] [--starts N]
// [--time-limit S] [--quiet] [--json] [-o OUT]`: the scaling factors
// (alpha, beta) of the plan's atoms, or the best word up to length K,
// minimising Pi = T + lambda |pi| (optimise/optimise.h).
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <iterator>
#include <string>

#include "automata/plan_io.h"
#include "cli/common.h"
#include "optimise/backend.h"
#include "optimise/optimise.h"
#include "verify/certify.h"

#if __has_include("geometry/disks.h")
#include "geometry/disks.h"
#define MDLE_OPTIMISE_GEOMETRY_DISKS 1
#endif

namespace mdle::cli {
namespace {

struct OptimiseArgs {
  std::string plan;
  std::string target;
  double tolerance = 1e-6;
  std::string disks;
  std::string backend = "ipopt";
  int search_words = 0;
  int starts = 8;
  double time_limit = 60.0;
  bool quiet = false;
  bool json = false;
  std::string out;
};

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// optimal, locally-optimal: 0; infeasible, uncertified: 1; the limits: 3.
int ExitFor(optimise::Status s) {
  switch (s) {
    case optimise::Status::kOptimal:
    case optimise::Status::kLocallyOptimal: return kDone;
    case optimise::Status::kInfeasible:
    case optimise::Status::kUncertified: return kNotReached;
    case optimise::Status::kIterationLimit:
    case optimise::Status::kTimeLimit: return kInconclusive;
    case optimise::Status::kBackendUnavailable: return kBadInput;
  }
  return kNotReached;
}

int RunOptimise(const OptimiseArgs& args) {
  const std::vector<double> t = ParseNumberList(args.target, "--target", 2, 3);
  MDLE_THROW_UNLESS(args.tolerance > 0 && std::isfinite(args.tolerance),
                    (SourceLocation{"", 0, 0, "--tolerance"}), "must be a positive number");
  MDLE_THROW_UNLESS(args.search_words >= 0 && args.search_words <= 8,
                    (SourceLocation{"", 0, 0, "--search-words"}), "must be in 0..8");
  MDLE_THROW_UNLESS(args.starts >= 1 && args.starts <= 1000, (SourceLocation{"", 0, 0, "--starts"}),
                    "must be in 1..1000");
  MDLE_THROW_UNLESS(args.time_limit > 0 && std::isfinite(args.time_limit),
                    (SourceLocation{"", 0, 0, "--time-limit"}), "must be a positive number of seconds");
  const auto known = optimise::BackendNames();
  MDLE_THROW_UNLESS(std::find(known.begin(), known.end(), args.backend) != known.end(),
                    (SourceLocation{"", 0, 0, "--backend"}),
                    "unknown backend '" + args.backend + "' (ipopt, nlopt, nlopt-cobyla)");
  const automata::Program program = automata::LoadProgram(args.plan);
  optimise::Target target;
  target.x = t[0];
  target.y = t[1];
  if (t.size() == 3) target.theta = t[2];
  target.tolerance = args.tolerance;
  optimise::ScalingProblem problem = optimise::ProblemFromProgram(program, target);
  if (!args.disks.empty()) {
#ifdef MDLE_OPTIMISE_GEOMETRY_DISKS
    problem.disks = geometry::LoadDisks(args.disks).PlainDisks();
#else
    problem.disks = optimise::LoadDisks(args.disks);
#endif
  }
  optimise::OptimiseOptions options;
  options.backend = args.backend;
  options.search_words = args.search_words;
  options.starts = args.starts;
  options.time_limit_s = args.time_limit;
  // A progress line a second on stderr, unless asked for quiet or the JSON
  // goes to a pipe.
  const bool progress = !args.quiet && !(args.json && !isatty(STDOUT_FILENO));
  if (progress)
    options.progress = [](const optimise::OptimiseProgress& p) {
      std::fprintf(stderr, "mdle: optimise: %.0f s, %d starts, %d words, best Pi %s\n", p.elapsed_s,
                   p.starts_done, p.words_tried,
                   std::isfinite(p.best_performance) ? std::to_string(p.best_performance).c_str()
                                                     : "none yet");
    };
  optimise::ScalingResult r = optimise::OptimiseScaling(problem, options);

  // With disks, the written plan is certified before it is called optimal.
  const automata::Program scaled = optimise::ScaledProgram(program, r);
  std::string certificate = "none";
  if (r.answer && r.ok() && !problem.disks.empty()) {
    verify::CertifyOptions co;
    const verify::Certificate cert = verify::Certify(scaled, problem.disks, co);
    certificate = verify::to_string(cert.verdict);
    if (cert.verdict != verify::Verdict::kCertified) {
      r.status = optimise::Status::kUncertified;
      r.message = "the optimised plan is not certified inside the disks (" + certificate + ")";
    }
  }

  const auto& names = program.model->state_names();
  if (args.json) {
    const nlohmann::ordered_json j = optimise::ScalingResultToJson(program, r, certificate);
    std::cout << Dump(j) << "\n";
  } else if (r.answer) {
    std::cout << "status: " << optimise::to_string(r.status) << " (" << r.backend << ")\n";
    std::cout << "performance Pi = T + lambda |pi| = " << r.performance << " (T = " << r.duration
              << " s, |pi| = " << r.length << ")" << (r.from_written ? ", the plan as written" : "")
              << "\n";
    for (std::size_t i = 0; i < r.word.size(); ++i)
      std::cout << "  " << program.alphabet[r.word[i]].name << ": alpha " << r.alpha[i]
                << ", beta " << r.beta[i] << (r.beta[i] > 0 ? "" : " (dropped)") << "\n";
    std::cout << "final:";
    for (std::size_t i = 0; i < names.size() && i < r.final_state.size(); ++i)
      std::cout << " " << names[i] << "=" << r.final_state[i];
    std::cout << "\nKKT residual " << r.kkt_residual << ", constraint violation "
              << r.constraint_violation << "; " << r.starts << " starts, " << r.starts_agreed
              << " agreed\niterations: " << r.iterations << ", solve " << r.solve_ms << " ms\n";
    if (!problem.disks.empty()) std::cout << "certificate: " << certificate << "\n";
  }
  if (!r.ok()) std::cerr << "mdle: optimise: " << optimise::to_string(r.status) << ": " << r.message << "\n";
  if (r.status == optimise::Status::kBackendUnavailable) return kBadInput;
  // The plan is written only when it is the whole answer.
  if (!args.out.empty() && r.ok()) {
    WriteFileAtomically(args.out, EndsWith(args.out, ".json")
                                      ? Dump(automata::ProgramToJson(scaled), 2) + "\n"
                                      : automata::FormatProgram(scaled));
  }
  return ExitFor(r.status);
}

}  // namespace

void RegisterOptimiseCommand(CLI::App& app) {
  auto args = std::make_shared<OptimiseArgs>();
  CLI::App* sub = app.add_subcommand(
      "optimise", "Scalings (alpha, beta) of a plan's atoms, or the best word, minimising Pi = T + lambda |pi|");
  sub->add_option("PLAN", args->plan, "the program (mdle-plan/1 JSON or .mdle text)")->required();
  sub->add_option("--target", args->target, "target x,y[,theta]")->required();
  sub->add_option("--tolerance", args->tolerance, "tolerance on the target (default 1e-6)");
  sub->add_option("--disks", args->disks,
                  "mdle-disks/1 union of disks to stay inside; the answer is certified in them");
  sub->add_option("--backend", args->backend, "ipopt (default), nlopt (SLSQP) or nlopt-cobyla");
  sub->add_option("--search-words", args->search_words,
                  "optimise every admissible word up to length K and keep the best (eq. 8)");
  sub->add_option("--starts", args->starts,
                  "starts per word: the plan as written, then deterministic ones (default 8)");
  sub->add_option("--time-limit", args->time_limit, "seconds for the whole search (default 60)");
  sub->add_flag("--quiet", args->quiet, "no progress line on stderr");
  sub->add_flag("--json", args->json, "machine-readable result");
  sub->add_option("-o,--out", args->out,
                  "write the optimised plan (.json: mdle-plan/1, else .mdle) when optimal or locally optimal");
  sub->footer(
      "Example: mdle optimise cases/plans/unicycle_alphabet.mdle --target 3,4 --search-words 2 "
      "--json\n"
      "Status: optimal (proven), locally-optimal (KKT holds, measured by mdle), infeasible, "
      "iteration-limit, time-limit, uncertified (with --disks).\n"
      "Exit codes: 0 optimal or locally-optimal, 1 infeasible or uncertified, 2 bad input, "
      "3 iteration-limit or time-limit.");
  SetAction(sub, [args] { return RunOptimise(*args); });
}

}  // namespace mdle::cli
