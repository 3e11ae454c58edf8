// `mdle optimise PLAN --target x,y[,theta] [--tolerance e] [--disks DISKS]
// [--backend ipopt|nlopt|nlopt-cobyla] [--search-words K] [--json] [-o OUT]`:
// optimal scaling factors (alpha, beta) of the plan's atoms, or the best word
// up to length K, minimising Pi = T + lambda |pi| (optimise/optimise.h).
#include <cmath>
#include <iostream>
#include <iterator>
#include <string>

#include "automata/plan_io.h"
#include "cli/common.h"
#include "optimise/optimise.h"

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
  bool json = false;
  std::string out;
};

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

int RunOptimise(const OptimiseArgs& args) {
  const automata::Program program = automata::LoadProgram(args.plan);
  const std::vector<double> t = ParseNumberList(args.target, "--target", 2, 3);
  MDLE_THROW_UNLESS(args.tolerance > 0 && std::isfinite(args.tolerance),
                    (SourceLocation{"", 0, 0, "--tolerance"}), "must be a positive number");
  MDLE_THROW_UNLESS(args.search_words >= 0 && args.search_words <= 8,
                    (SourceLocation{"", 0, 0, "--search-words"}), "must be in 0..8");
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
  const optimise::ScalingResult r = optimise::OptimiseScaling(problem, options);

  if (args.json) {
    nlohmann::ordered_json j;
    j["status"] = optimise::to_string(r.status);
    j["backend"] = r.backend;
    j["alpha"] = r.alpha;
    j["beta"] = r.beta;
    j["performance"] = r.ok() ? nlohmann::ordered_json(r.performance) : nlohmann::ordered_json();
    j["duration"] = r.ok() ? nlohmann::ordered_json(r.duration) : nlohmann::ordered_json();
    j["length"] = r.length;
    nlohmann::ordered_json fin = nlohmann::ordered_json::object();
    const auto& names = program.model->state_names();
    for (std::size_t i = 0; i < names.size() && i < r.final_state.size(); ++i)
      fin[names[i]] = r.final_state[i];
    j["final"] = fin;
    j["iterations"] = r.iterations;
    j["solve_ms"] = r.solve_ms;
    std::cout << Dump(j) << "\n";
  } else if (r.ok()) {
    std::cout << "status: " << optimise::to_string(r.status) << " (" << r.backend << ")\n";
    std::cout << "performance Pi = T + lambda |pi| = " << r.performance << " (T = " << r.duration
              << " s, |pi| = " << r.length << ")\n";
    for (std::size_t i = 0; i < r.word.size(); ++i)
      std::cout << "  " << program.alphabet[r.word[i]].name << ": alpha " << r.alpha[i]
                << ", beta " << r.beta[i] << (r.beta[i] > 0 ? "" : " (dropped)") << "\n";
    std::cout << "final:";
    const auto& names = program.model->state_names();
    for (std::size_t i = 0; i < names.size() && i < r.final_state.size(); ++i)
      std::cout << " " << names[i] << "=" << r.final_state[i];
    std::cout << "\niterations: " << r.iterations << ", solve " << r.solve_ms << " ms\n";
  }
  if (!r.ok()) {
    std::cerr << "mdle: optimise: " << optimise::to_string(r.status) << ": " << r.message << "\n";
    return r.status == optimise::Status::kBackendUnavailable ? kBadInput : kNotReached;
  }
  if (!args.out.empty()) {
    const automata::Program scaled = optimise::ScaledProgram(program, r);
    WriteFileAtomically(args.out, EndsWith(args.out, ".json")
                                      ? Dump(automata::ProgramToJson(scaled), 2) + "\n"
                                      : automata::FormatProgram(scaled));
  }
  return kDone;
}

}  // namespace

void RegisterOptimiseCommand(CLI::App& app) {
  auto args = std::make_shared<OptimiseArgs>();
  CLI::App* sub = app.add_subcommand(
      "optimise", "Optimal scalings (alpha, beta) of a plan's atoms, or the best word, minimising Pi = T + lambda |pi|");
  sub->add_option("PLAN", args->plan, "the program (mdle-plan/1 JSON or .mdle text)")->required();
  sub->add_option("--target", args->target, "target x,y[,theta]")->required();
  sub->add_option("--tolerance", args->tolerance, "tolerance on the target (default 1e-6)");
  sub->add_option("--disks", args->disks, "mdle-disks/1 union of disks to stay inside");
  sub->add_option("--backend", args->backend, "ipopt (default), nlopt (SLSQP) or nlopt-cobyla")
      ->check(CLI::IsMember({"ipopt", "nlopt", "nlopt-cobyla"}));
  sub->add_option("--search-words", args->search_words,
                  "optimise every admissible word up to length K and keep the best (eq. 8)");
  sub->add_flag("--json", args->json, "machine-readable result");
  sub->add_option("-o,--out", args->out, "write the optimised plan (.json: mdle-plan/1, else .mdle)");
  sub->footer(
      "Example: mdle optimise cases/plans/unicycle_alphabet.mdle --target 3,4 --search-words 2 "
      "--backend nlopt --json\n"
      "Exit codes: 0 optimal, 1 infeasible / not reached, 2 bad input.");
  SetAction(sub, [args] { return RunOptimise(*args); });
}

}  // namespace mdle::cli
