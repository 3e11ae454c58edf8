// `mdle exec PLAN [--case CASE] [--retrace] [--json] [--trace CSV] [--svg SVG]`:
// runs a program on its kinetic state machine (automata/executor.h).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <iterator>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "automata/execution_io.h"
#include "automata/executor.h"
#include "automata/input_file.h"
#include "automata/plan_io.h"
#include "cli/common.h"

#if __has_include("geometry/world.h") && __has_include("geometry/sensors.h")
#include "geometry/sensors.h"
#include "geometry/world.h"
#define MDLE_EXEC_HAS_GEOMETRY 1
#if __has_include("geometry/svg.h")
#include "geometry/svg.h"
#define MDLE_EXEC_HAS_SVG 1
#endif
#else
#define MDLE_EXEC_HAS_GEOMETRY 0
#endif

namespace mdle::cli {
namespace {

using automata::ExecutionResult;
using automata::Program;

std::string Num(double v) {
  if (!std::isfinite(v)) return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// A short figure for tables: 6 significant digits.
std::string Short(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

Program LoadPlan(const std::string& path) {
  if (path != "-") return automata::LoadProgram(path);
  const std::string text = automata::ReadInputStream(std::cin, "<stdin>");
  return automata::LooksLikeJson(text) ? automata::ParseProgramJson(text, "<stdin>")
                                       : automata::ParseProgramText(text, "<stdin>");
}

std::string StateText(const Program& p, const std::vector<double>& x) {
  std::string out;
  const auto& names = p.model->state_names();
  for (std::size_t i = 0; i < names.size() && i < x.size(); ++i)
    out += (i ? ", " : "") + names[i] + " = " + Short(x[i]);
  return out;
}

std::string Table(const ExecutionResult& r) {
  std::vector<std::vector<std::string>> rows{
      {"#", "behaviour", "atom", "alpha", "beta", "start", "duration", "ended by"}};
  for (std::size_t i = 0; i < r.atoms.size(); ++i) {
    const auto& a = r.atoms[i];
    rows.push_back({std::to_string(i + 1), std::to_string(a.behaviour), a.name, Short(a.alpha),
                    Short(a.beta), Short(a.t_start), Short(a.duration), automata::to_string(a.ended_by)});
  }
  std::vector<std::size_t> width(rows[0].size(), 0);
  for (const auto& row : rows)
    for (std::size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size());
  std::string out;
  for (const auto& row : rows) {
    std::string line = " ";
    for (std::size_t c = 0; c < row.size(); ++c) {
      line += " " + row[c];
      if (c + 1 < row.size()) line += std::string(width[c] - row[c].size(), ' ');
    }
    out += line + "\n";
  }
  return out;
}

// t,<state names>,atom rows: every sample (0.01 s) and both ends of each atom.
void AppendTrace(const Program& p, const ExecutionResult& r, double t_offset, std::string* csv) {
  for (const auto& s : r.trajectory) {
    *csv += Num(s.t + t_offset);
    for (double v : s.x) *csv += "," + Num(v);
    *csv += ",";
    if (s.executed >= 0) *csv += r.atoms[s.executed].name;
    *csv += "\n";
  }
  (void)p;
}

struct Drawn {
  const Program* program;
  const ExecutionResult* result;
  const char* colour;
};

#if MDLE_EXEC_HAS_GEOMETRY
using CasePtr = std::shared_ptr<const geometry::Case>;
#else
using CasePtr = std::shared_ptr<const int>;
#endif

#if defined(MDLE_EXEC_HAS_SVG)
// The picture through geometry/svg.h: world (with --case), trajectories, start, goal, end.
std::string Svg(const std::vector<Drawn>& paths, const CasePtr& world_case) {
  geometry::Box view{1e300, 1e300, -1e300, -1e300};
  auto grow = [&](double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    view.xmin = std::min(view.xmin, x);
    view.ymin = std::min(view.ymin, y);
    view.xmax = std::max(view.xmax, x);
    view.ymax = std::max(view.ymax, y);
  };
  for (const auto& d : paths)
    for (const auto& s : d.result->trajectory) grow(s.x[0], s.x[1]);
  if (world_case) {
    const auto& b = world_case->world.bounds();
    grow(b.xmin, b.ymin);
    grow(b.xmax, b.ymax);
  }
  if (view.xmin > view.xmax) view = {-1, -1, 1, 1};
  const double pad = 0.05 * std::max({view.width(), view.height(), 1.0});
  if (!world_case) view = {view.xmin - pad, view.ymin - pad, view.xmax + pad, view.ymax + pad};
  geometry::SvgPicture pic(view);
  pic.SetTitle("mdle exec " + paths.front().program->file);
  if (world_case) {
    pic.AddWorld(world_case->world);
    pic.AddMarker({world_case->goal.x, world_case->goal.y}, geometry::MarkerKind::kGoal, "goal",
                  std::nullopt, world_case->goal.tolerance);
  }
  for (std::size_t k = 0; k < paths.size(); ++k) {
    const auto& traj = paths[k].result->trajectory;
    if (traj.empty()) continue;
    std::vector<geometry::Point> pts;
    pts.reserve(traj.size());
    for (const auto& s : traj) pts.emplace_back(s.x[0], s.x[1]);
    pic.AddTrajectory(pts, k == 0 ? "plan" : "retrace", paths[k].colour, 2.0, k > 0);
    if (k == 0) pic.AddMarker(pts.front(), geometry::MarkerKind::kStart, "start", traj.front().x[2]);
    pic.AddMarker(pts.back(), geometry::MarkerKind::kPoint, k == 0 ? "end" : "retrace end");
  }
  return pic.ToString();
}
#else
// An SVG picture: the world (with --case), the trajectories, start and end.
std::string Svg(const std::vector<Drawn>& paths, const CasePtr& world_case) {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  auto grow = [&](double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    x0 = std::min(x0, x);
    y0 = std::min(y0, y);
    x1 = std::max(x1, x);
    y1 = std::max(y1, y);
  };
  for (const auto& d : paths)
    for (const auto& s : d.result->trajectory) grow(s.x[0], s.x[1]);
#if MDLE_EXEC_HAS_GEOMETRY
  if (world_case) {
    const auto& b = world_case->world.bounds();
    grow(b.xmin, b.ymin);
    grow(b.xmax, b.ymax);
  }
#endif
  if (x0 > x1) x0 = y0 = -1, x1 = y1 = 1;
  const double pad = 0.05 * std::max({x1 - x0, y1 - y0, 1.0});
  x0 -= pad, y0 -= pad, x1 += pad, y1 += pad;
  const double scale = 800.0 / std::max(x1 - x0, y1 - y0);
  const double w = (x1 - x0) * scale, h = (y1 - y0) * scale;
  auto X = [&](double x) { return Short((x - x0) * scale); };
  auto Y = [&](double y) { return Short((y1 - y) * scale); };  // y up
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << Short(w) << "\" height=\"" << Short(h)
    << "\" viewBox=\"0 0 " << Short(w) << " " << Short(h) << "\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
#if MDLE_EXEC_HAS_GEOMETRY
  if (world_case) {
    const auto& b = world_case->world.bounds();
    o << "<rect x=\"" << X(b.xmin) << "\" y=\"" << Y(b.ymax) << "\" width=\"" << Short(b.width() * scale)
      << "\" height=\"" << Short(b.height() * scale) << "\" fill=\"none\" stroke=\"black\" stroke-width=\"3\"/>\n";
    for (const auto& ob : world_case->world.obstacles()) {
      if (ob.kind == geometry::Obstacle::Kind::kCircle) {
        o << "<circle cx=\"" << X(ob.circle.center.x()) << "\" cy=\"" << Y(ob.circle.center.y()) << "\" r=\""
          << Short(ob.circle.radius * scale) << "\" fill=\"#888\"/>\n";
      } else {
        o << "<polygon points=\"";
        for (const auto& v : ob.polygon) o << X(v.x()) << "," << Y(v.y()) << " ";
        o << "\" fill=\"#888\"/>\n";
      }
    }
    const auto& g = world_case->goal;
    o << "<circle cx=\"" << X(g.x) << "\" cy=\"" << Y(g.y) << "\" r=\"" << Short(g.tolerance * scale)
      << "\" fill=\"none\" stroke=\"green\" stroke-width=\"2\"/>\n";
  }
#else
  (void)world_case;
#endif
  for (const auto& d : paths) {
    if (d.result->trajectory.empty()) continue;
    o << "<polyline fill=\"none\" stroke=\"" << d.colour << "\" stroke-width=\"2\" points=\"";
    for (const auto& s : d.result->trajectory) o << X(s.x[0]) << "," << Y(s.x[1]) << " ";
    o << "\"/>\n";
    const auto& a = d.result->trajectory.front().x;
    const auto& z = d.result->trajectory.back().x;
    o << "<circle cx=\"" << X(a[0]) << "\" cy=\"" << Y(a[1]) << "\" r=\"5\" fill=\"" << d.colour << "\"/>\n";
    o << "<circle cx=\"" << X(z[0]) << "\" cy=\"" << Y(z[1]) << "\" r=\"5\" fill=\"none\" stroke=\""
      << d.colour << "\" stroke-width=\"2\"/>\n";
  }
  o << "</svg>\n";
  return o.str();
}
#endif

struct ExecArgs {
  std::string plan, case_file, trace, svg;
  bool retrace = false, json = false;
};

int RunExec(const ExecArgs& args) {
  const Program program = LoadPlan(args.plan);
  automata::ExecuteOptions options;
  const bool sample = !args.trace.empty() || !args.svg.empty();
  if (sample) options.sample_dt = 0.01;
  CasePtr world_case;
  if (!args.case_file.empty()) {
#if MDLE_EXEC_HAS_GEOMETRY
    auto c = std::make_shared<geometry::Case>(geometry::LoadCase(args.case_file));
    if (c->robot.model != program.model->name())
      std::cerr << "mdle: note: " << args.case_file << " has a " << c->robot.model << "; " << args.plan
                << " runs a " << program.model->name() << " (its sensors read the case's world)\n";
    options.sensing = geometry::MakeSensingFunction(c->world, c->robot);
    world_case = std::move(c);
#else
    throw InputError(SourceLocation{args.case_file, 0, 0, ""},
                     "--case needs the geometry library, which this build does not have");
#endif
  }
  if (args.retrace) {
    // The retrace replays the controls each atom applied along the recorded
    // path; both runs use RetraceOptions' tolerances, since a loop that is
    // stable forwards amplifies the forward run's error on the way back.
    options = automata::ForRetrace(options);
  }
  const ExecutionResult result = automata::Execute(program, options);
  std::optional<Program> back;
  std::optional<ExecutionResult> back_result;
  if (args.retrace) {
    back = automata::Retrace(program, result, options.sensing);
    if (back->plan.behaviours.empty()) {
      back_result = ExecutionResult{};  // nothing ran: nothing to retrace
      back_result->final_state = result.final_state;
    } else {
      back_result = automata::Execute(*back, automata::RetraceOptions(options));
    }
  }
  // The retrace replays each atom's recorded controls (exact to the
  // integrator for open-loop, time and state feedback); sensor readings
  // that jump inside a step are not replayed exactly. Say so when the
  // retrace misses the start by more than 1e-9 m.
  std::string retrace_warning;
  double retrace_miss = 0.0;
  if (back_result) {
    retrace_miss = std::hypot(back_result->final_state[0] - program.start[0],
                              back_result->final_state[1] - program.start[1]);
    const automata::PlanSlots slots(*program.model);
    std::vector<std::string> sensing_atoms;
    for (const auto& a : result.atoms) {
      if (a.ended_by == automata::EndedBy::kSkipped || !(a.duration > 0)) continue;
      const auto& atom = program.alphabet[a.atom];
      bool reads = false;
      for (const auto& e : atom.u) reads = reads || slots.UsesSensors(e);
      if (reads && std::find(sensing_atoms.begin(), sensing_atoms.end(), atom.name) == sensing_atoms.end())
        sensing_atoms.push_back(atom.name);
    }
    if (!sensing_atoms.empty() && options.sensing && retrace_miss > 1e-9) {
      std::string names;
      for (const auto& n : sensing_atoms) names += (names.empty() ? "" : ", ") + n;
      retrace_warning = "the retrace of sensor-feedback atoms (" + names +
                        ") replays their recorded controls, but a reading that jumps inside an "
                        "integration step is not replayed exactly; it ends " + Short(retrace_miss) +
                        " m from the start";
      std::cerr << "mdle: exec: warning: " << retrace_warning << "\n";
    }
  }

  if (!args.trace.empty()) {
    std::string csv = "t";
    for (const auto& n : program.model->state_names()) csv += "," + n;
    csv += ",atom\n";
    AppendTrace(program, result, 0.0, &csv);
    if (back_result) AppendTrace(*back, *back_result, result.duration, &csv);
    WriteFileAtomically(args.trace, csv);
  }
  if (!args.svg.empty()) {
    std::vector<Drawn> paths{{&program, &result, "#1f5fbf"}};
    if (back_result) paths.push_back({&*back, &*back_result, "#d9541e"});
    WriteFileAtomically(args.svg, Svg(paths, world_case));
  }

  if (args.json) {
    nlohmann::ordered_json j;
    j["final"] = automata::StateToJson(program, back_result ? back_result->final_state : result.final_state);
    if (back_result) j["plan_final"] = automata::StateToJson(program, result.final_state);
    j["executed"] = automata::ExecutedAtomsToJson(result);
    j["skipped"] = result.skipped;
    j["length"] = result.length;
    j["duration"] = result.duration;
    j["performance"] = result.performance;
    if (result.time_limit_hit) j["time_limit_hit"] = true;
    if (back_result) {
      nlohmann::ordered_json r;
      r["final"] = automata::StateToJson(program, back_result->final_state);
      r["executed"] = automata::ExecutedAtomsToJson(*back_result);
      r["length"] = back_result->length;
      r["duration"] = back_result->duration;
      r["miss"] = retrace_miss;
      r["exact"] = retrace_warning.empty();
      if (!retrace_warning.empty()) r["warning"] = retrace_warning;
      j["retrace"] = std::move(r);
    }
    std::cout << Dump(j) << "\n";
    return kDone;
  }
  std::cout << args.plan << ": " << program.model->name() << ", " << automata::CountAtoms(program.plan)
            << " scaled atoms in " << program.plan.behaviours.size() << " behaviours\n"
            << Table(result) << "final: " << StateText(program, result.final_state) << "\n"
            << "|pi| = " << result.length << " atoms (" << result.skipped << " skipped), T(pi) = "
            << Short(result.duration) << " s, Pi = T + lambda |pi| = " << Short(result.performance)
            << " (lambda = " << Short(program.lambda) << ")\n";
  if (result.time_limit_hit) std::cout << "the run hit its time limit\n";
  if (back_result) {
    std::cout << "retrace: " << back_result->length << " atoms, " << Short(back_result->duration)
              << " s, back at: " << StateText(program, back_result->final_state) << "\n";
  }
  return kDone;
}

}  // namespace

void RegisterExecCommand(CLI::App& app) {
  auto* sub = app.add_subcommand("exec", "Run a program on its kinetic state machine");
  auto args = std::make_shared<ExecArgs>();
  sub->add_option("PLAN", args->plan, "program file (.mdle or mdle-plan/1 JSON; '-' for standard input)")
      ->required();
  sub->add_option("--case", args->case_file,
                  "mdle-case/1 world to sense in (the case's robot sensors; without it every sensor reads +inf)");
  sub->add_flag("--retrace", args->retrace,
                "then run the retrace (executed atoms reversed: -alpha, or each atom's recorded controls reversed in time and negated) and report where it ends; both runs integrate to rel 1e-13");
  sub->add_flag("--json", args->json, "print the run as JSON");
  sub->add_option("--trace", args->trace, "write t,<state names>,atom rows every 0.01 s and at every switch");
  sub->add_option("--svg", args->svg, "draw the trajectory (and the world, with --case) as SVG");
  sub->footer(
      "JSON: {\"final\":{STATE:value,...},\"executed\":[{\"behaviour\":i,\"atom\":NAME,\"alpha\":a,\n"
      "\"beta\":b,\"duration\":d,\"ended_by\":\"timer|interrupt|behaviour|plan\"},...],\"skipped\":n,\n"
      "\"length\":L,\"duration\":T,\"performance\":P}. \"behaviour\" is the 0-based index of the\n"
      "top-level behaviour; \"executed\" lists the atoms that ran for t > 0 (skipped ones are\n"
      "counted in \"skipped\"); length = |pi|, duration = T(pi), performance = T + lambda |pi|.\n"
      "With --retrace, \"final\" is the state after the retrace, \"plan_final\" the state after\n"
      "the plan, and \"retrace\":{\"final\",\"executed\",\"length\",\"duration\",\"miss\",\"exact\"[,\"warning\"]}\n"
      "describes the retrace (miss: its distance from the start; exact: false, with a warning, when atoms that read sensors in a world leave a miss over 1e-9 m);\n"
      "the other fields describe the plan. --trace then continues with the retrace's rows (t\n"
      "counted on from the plan's end). Exit codes: 0 done, 2 bad usage or input.\n"
      "Example:\n  mdle exec cases/plans/drive_until.mdle --json\n"
      "  mdle exec cases/plans/square.json --retrace --trace square.csv");
  SetAction(sub, [args]() { return RunExec(*args); });
}

}  // namespace mdle::cli
