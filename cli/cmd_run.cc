// `mdle run CASE [--runs N] [--json] [--svg SVG] [--out DIR] [--optimiser NAME]`:
// the reactive planner of paper section 3 on a case (planner/planner.h).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "automata/plan_io.h"
#include "cli/common.h"
#include "geometry/svg.h"
#include "geometry/world.h"
#include "planner/planner.h"
#include "planner/simulate.h"

#if __has_include("verify/certify.h")
#include "verify/certify.h"
#define MDLE_RUN_HAS_VERIFY 1
#else
#define MDLE_RUN_HAS_VERIFY 0
#endif

namespace mdle::cli {
namespace {

struct RunArgs {
  std::string case_file, svg, out, optimiser;
  int runs = 1;
  bool json = false;
};

std::string Fixed(double v, int digits = 3) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

void DrawPicture(geometry::SvgPicture& pic, const geometry::Case& c,
                 const std::vector<planner::RunResult>& results,
                 const planner::WorldModel& model) {
  pic.AddWorld(c.world);
  std::vector<geometry::Disk> disks;
  for (const auto& n : model.nodes())
    if (!n.removed) disks.push_back(n.disk);
  pic.AddDisks(disks, "obstacle-free disks");
  // Ground truth: disks the planner took as free that hold an obstacle point.
  std::vector<geometry::Disk> unsafe;
  for (const auto& r : results)
    for (int i : r.unsafe_disks) unsafe.push_back(r.free_disks.at(i));
  if (!unsafe.empty()) pic.AddDisks(unsafe, "disks that are not free (ground truth)", "#d62728");
  for (std::size_t k = 0; k < results.size(); ++k) {
    std::vector<geometry::Point> pts;
    for (const auto& row : results[k].trajectory) pts.emplace_back(row[1], row[2]);
    pic.AddTrajectory(pts, "run " + std::to_string(k + 1), "", k + 1 == results.size() ? 2.5 : 1.5,
                      k + 1 != results.size());
  }
  pic.AddMarker({c.start.x, c.start.y}, geometry::MarkerKind::kStart, "start", c.start.theta);
  pic.AddMarker({c.goal.x, c.goal.y}, geometry::MarkerKind::kGoal, "goal", std::nullopt,
                c.goal.tolerance);
}

std::string Report(const geometry::Case& c, const std::string& file,
                   const std::vector<planner::RunResult>& results, const std::string& verdict) {
  std::ostringstream s;
  s << "# mdle run: " << (c.name.empty() ? file : c.name) << "\n\n";
  s << "Case `" << file << "`, robot `" << c.robot.model << "` (radius " << c.robot.radius
    << ", r_crit " << c.robot.r_crit << ", r_max " << c.robot.sensors.r_max << "), lambda "
    << c.lambda << " s, max_time " << c.max_time << " s.\n\n";
  if (!results.empty()) {
    const auto& f0 = results.front().figures;
    s << "The planner saw only its sensors; free disks by the `" << f0.free_disk
      << "` rule, strategy `" << f0.strategy << "`, learning `" << f0.learning
      << "`. Collisions, clearance and unsafe disks are ground truth: the simulator's exact "
         "check against the world, which the planner never reads.\n\n";
  }
  s << "| run | reached | status | path length | duration | plan length | performance | "
       "partial plans | disks | unsafe disks | max intrusion | min clearance | collisions | "
       "ratio | wall ms |\n";
  s << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t k = 0; k < results.size(); ++k) {
    const auto& f = results[k].figures;
    s << "| " << k + 1 << " | " << (f.reached ? "yes" : "no") << " | " << to_string(f.status)
      << " | " << Fixed(f.path_length) << " | " << Fixed(f.duration) << " | " << f.plan_length
      << " | " << Fixed(f.performance) << " | " << f.partial_plans << " | " << f.disks << " | "
      << f.unsafe_disks << " | " << Fixed(f.max_intrusion, 4) << " | " << Fixed(f.min_clearance, 4) << " | " << f.collisions << " | " << Fixed(f.ratio) << " | "
      << Fixed(f.wall_ms, 1) << " |\n";
  }
  s << "\nBoundary traces, retraces and cycles broken per run:";
  for (const auto& r : results)
    s << " (" << r.figures.traces << ", " << r.figures.retraces << ", " << r.figures.cycles << ")";
  s << ".\n";
  if (results.size() > 1) {
    s << "\nWorld-model update (section 3.4) per repeat run: contained disks dropped (i), "
         "pairs merged (ii), look-ahead hops (iii):";
    for (std::size_t k = 1; k < results.size(); ++k)
      s << " run " << k + 1 << ": " << results[k].figures.contained_dropped << ", "
        << results[k].figures.pairs_merged << ", " << results[k].figures.looked_ahead << ";";
    s << "\n";
  }
  s << "\nCertificate of the last run's executed plan: " << verdict << ".\n";
  return s.str();
}

int RunRun(const RunArgs& a) {
  MDLE_THROW_UNLESS(a.runs >= 1, SourceLocation{}.Field("--runs"), "--runs must be >= 1");
  geometry::Case c = geometry::LoadCase(a.case_file);
  const geometry::Task task = geometry::TaskOf(c);
  planner::PlannerOptions options = planner::PlannerOptions::FromCase(task, a.case_file);
  if (!a.optimiser.empty()) options.optimiser = a.optimiser;
  planner::PlannerAlphabet alphabet = planner::AlphabetForCase(task, a.case_file, options.lambda);
  const bool progress = StderrIsTerminal();
  if (progress) {
    auto last = std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
    options.progress = [last](int run, int plans, double t, double d) {
      const auto now = std::chrono::steady_clock::now();
      if (now - *last < std::chrono::milliseconds(200)) return;
      *last = now;
      std::fprintf(stderr, "\rrun %d: %d partial plans, t = %.1f s, %.2f m to the goal   ", run + 1,
                   plans, t, d);
    };
  }
  planner::ReactivePlanner planner(task, std::move(alphabet), options);
  if (planner.optimiser_fell_back())
    std::cerr << "mdle: optimiser '" << options.optimiser
              << "' is not built in; using the closed forms\n";
  planner::WorldModel model;
  // The planner sees only the simulator's readings; the ground truth comes after.
  const std::vector<planner::RunResult> results = planner::Simulate(planner, c, a.runs, &model);
  if (progress) std::fprintf(stderr, "\r%60s\r", "");
  const planner::RunResult& last = results.back();

  // Every output file is written at the end, all or nothing.
  std::vector<std::pair<std::string, std::string>> outputs;
  if (!a.svg.empty() || !a.out.empty()) {
    geometry::SvgPicture pic(c.world.bounds());
    pic.SetTitle((c.name.empty() ? a.case_file : c.name) + ": mdle run");
    DrawPicture(pic, c, results, model);
    if (!a.svg.empty()) outputs.emplace_back(a.svg, pic.ToString());
    if (!a.out.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(a.out, ec);
      if (ec || !std::filesystem::is_directory(a.out))
        throw InputError(SourceLocation{a.out, 0, 0, ""},
                         "cannot create the output directory" + (ec ? ": " + ec.message() : ""));
      outputs.emplace_back(a.out + "/world.svg", pic.ToString());
    }
  }
  if (!a.out.empty()) {
    const std::string dir = a.out + "/";
    const auto& prog = last.executed;
    const bool has_plan = !prog.plan.behaviours.empty();
    if (has_plan) {
      outputs.emplace_back(dir + "plan.mdle", automata::FormatProgram(prog));
      outputs.emplace_back(dir + "plan.json", Dump(automata::ProgramToJson(prog), 2) + "\n");
    }
    outputs.emplace_back(dir + "disks.json", Dump(model.ToJson(), 2) + "\n");
    std::ostringstream csv;
    csv.precision(17);
    csv << "t,x,y,theta\n";
    for (const auto& r : last.trajectory) csv << r[0] << "," << r[1] << "," << r[2] << "," << r[3] << "\n";
    outputs.emplace_back(dir + "trajectory.csv", csv.str());
    std::string verdict = "not attempted (verify library not built)";
#if MDLE_RUN_HAS_VERIFY
    if (has_plan && !last.certificate_disks.empty()) {
      verify::CertifyOptions co;
      co.timing = verify::Timing::kExecuted;
      co.sensing = geometry::MakeSensingFunction(c.world, c.robot);
      const geometry::World world = c.world;
      co.disk_is_free = [world](const geometry::Point& p, double r) {
        return geometry::ExactDiskIsFree(world, p, r);
      };
      co.robot_radius = c.robot.radius;
      // The verdict covers the sensed disks; whether they are free is said apart.
      co.disks_must_be_free = false;
      co.case_json = geometry::ToJson(c);
      const verify::Certificate cert = verify::Certify(prog, last.certificate_disks, co);
      outputs.emplace_back(dir + "certificate.json", Dump(verify::CertificateToJson(cert), 2) + "\n");
      verdict = std::string(verify::to_string(cert.verdict)) +
                (cert.ok() ? " (min margin " + Fixed(cert.min_margin, 4) + " m)" : "") +
                " inside the sensed disks; " +
                (cert.collision_check == "passed"
                     ? std::string("every disk is free of the world's obstacles (ground truth)")
                     : std::to_string(cert.unsafe_disks.size()) +
                           " of the disks are not free of the world's obstacles (ground truth)");
    } else {
      verdict = "no executed plan to certify";
    }
#endif
    outputs.emplace_back(dir + "report.md", Report(c, a.case_file, results, verdict));
  }
  WriteFilesAtomically(outputs);

  if (a.json) {
    nlohmann::ordered_json j = planner::FiguresToJson(last.figures, false);
    nlohmann::ordered_json traj = nlohmann::ordered_json::array();
    for (const auto& r : last.trajectory) traj.push_back({r[0], r[1], r[2], r[3]});
    j["trajectory"] = std::move(traj);
    nlohmann::ordered_json runs = nlohmann::ordered_json::array();
    for (const auto& r : results) {
      nlohmann::ordered_json e = planner::FiguresToJson(r.figures, true);
      nlohmann::ordered_json rt = nlohmann::ordered_json::array();
      for (const auto& row : r.trajectory) rt.push_back({row[0], row[1], row[2], row[3]});
      e["trajectory"] = std::move(rt);
      runs.push_back(std::move(e));
    }
    j["runs"] = std::move(runs);
    std::cout << Dump(j) << "\n";
  } else {
    for (std::size_t k = 0; k < results.size(); ++k) {
      const auto& f = results[k].figures;
      std::cout << "run " << k + 1 << ": " << (f.reached ? "reached" : "not reached") << " ("
                << to_string(f.status) << "), path " << Fixed(f.path_length) << " m, T "
                << Fixed(f.duration) << " s, |pi| " << f.plan_length << ", Pi "
                << Fixed(f.performance) << ", " << f.partial_plans << " partial plans, "
                << f.disks << " disks, min clearance " << Fixed(f.min_clearance, 4) << " m, "
                << f.collisions << " collisions, " << f.unsafe_disks << " unsafe disks";
      if (k > 0) std::cout << ", ratio " << Fixed(f.ratio);
      std::cout << ", " << Fixed(f.wall_ms, 1) << " ms\n";
    }
  }
  return last.figures.reached ? kDone : kNotReached;
}

}  // namespace

void RegisterRunCommand(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* sub = app.add_subcommand(
      "run", "Run the reactive planner (paper section 3) on a case; exit 0 reached, 1 not reached");
  sub->footer("Example: mdle run cases/paper_fig6.json --runs 2 --out out/fig6\n"
              "Exit codes: 0 reached, 1 not reached, 2 bad input.");
  sub->add_option("CASE", args->case_file, "mdle-case/1 file")->required();
  sub->add_option("--runs", args->runs,
                  "repeat the task N times, each run starting with the world model of the earlier ones");
  sub->add_flag("--json", args->json, "print the figures and the last run's trajectory as JSON");
  sub->add_option("--svg", args->svg, "draw the world, the disks and every run's path");
  sub->add_option("--out", args->out,
                  "write plan.mdle, plan.json, disks.json, trajectory.csv, world.svg, report.md, "
                  "certificate.json to DIR");
  sub->add_option("--optimiser", args->optimiser,
                  "closed-form, ipopt, nlopt or nlopt-cobyla (overrides planner.optimiser)");
  SetAction(sub, [args]() { return RunRun(*args); });
}

}  // namespace mdle::cli
