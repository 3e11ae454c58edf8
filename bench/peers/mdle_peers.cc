// mdle_peers: mdle's reactive planner side by side with OMPL's RRT* (whole
// map known) and a lower bound on the path length, on bundled and generated
// worlds. Writes results.json (read by report.py) and one OMPL benchmark log
// per world and budget (Planner Arena). See docs/PEERS.md.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <ompl/config.h>
#include <ompl/util/RandomNumbers.h>

#include "bench/peers/generated.h"
#include "bench/peers/lower_bound.h"
#include "bench/peers/mdle_peer.h"
#include "bench/peers/ompl_peer.h"
#include "geometry/world.h"

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace mdle::peers {
namespace {

struct World {
  std::string name;
  std::string path;    // the case file mdle runs
  std::string source;  // "bundled" or "generated"
  geometry::Case c;
};

std::string Slug(std::string s) {
  for (char& ch : s)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '-' && ch != '_') ch = '_';
  return s;
}

void WriteText(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp);
    f << text;
  }
  fs::rename(tmp, path);
}

// The lower bound on analytic worlds: a disk to go around, a straight
// corridor, an empty room. Returns the number of failures.
int SelfTest() {
  int failures = 0;
  auto check = [&](const std::string& what, double got, double lo, double hi) {
    const bool ok = got >= lo && got <= hi;
    std::cout << (ok ? "ok   " : "FAIL ") << what << ": " << got << " in [" << lo << ", " << hi
              << "]\n";
    if (!ok) ++failures;
  };
  geometry::Case c;
  c.robot.radius = 0.15;
  c.goal.tolerance = 0.25;
  // Around a disk of radius 1 at (5,5) from (2,5) to (8,5): two tangents
  // and an arc of the grown circle R = 1.15.
  c.world = geometry::World({0, 0, 10, 10}, {geometry::Obstacle::MakeCircle({5, 5}, 1.0)});
  c.start = {2, 5, 0};
  c.goal.x = 8;
  c.goal.y = 5;
  const double R = 1.15, d = 3.0;
  const double exact = 2 * std::sqrt(d * d - R * R) + R * (std::numbers::pi - 2 * std::acos(R / d));
  const double lb = ComputeLowerBound(c).value;
  check("disk: bound <= exact - tol", lb, (exact - 0.25) * 0.997, exact - 0.25);
  // A straight corridor: the bound is the straight line less the tolerance.
  c.world = geometry::World({0, 0, 10, 4}, {geometry::Obstacle::MakePolygon({{1, 0}, {9, 0}, {9, 1.5}, {1, 1.5}}),
                                            geometry::Obstacle::MakePolygon({{1, 4}, {9, 4}, {9, 2.5}, {1, 2.5}})});
  c.start = {0.5, 2, 0};
  c.goal.x = 9.5;
  c.goal.y = 2;
  check("corridor: straight", ComputeLowerBound(c).value, 8.75 - 1e-9, 8.75 + 1e-9);
  // A wall with a gap too narrow for the robot (0.25 < 2r): no way through
  // the gap, so the way round the wall's end: (1,1) -> wall end -> (9,1).
  c.world = geometry::World({0, 0, 10, 10},
                            {geometry::Obstacle::MakePolygon({{4.9, 0}, {5.1, 0}, {5.1, 4.0}, {4.9, 4.0}}),
                             geometry::Obstacle::MakePolygon({{4.9, 4.25}, {5.1, 4.25}, {5.1, 8.0}, {4.9, 8.0}})});
  c.start = {1, 1, 0};
  c.goal.x = 9;
  c.goal.y = 1;
  {
    // Exact: tangent from s to the grown corner (4.9, 8), arc to the top,
    // the top edge (0.2), and the mirror image down to g.
    const double r = 0.15, L = std::hypot(3.9, 7.0);
    const double beta = std::atan2(7.0, 3.9) + std::asin(r / L);
    const double exact_gap = 2 * std::sqrt(L * L - r * r) + 2 * r * beta + 0.2;
    check("narrow gap: round the wall", ComputeLowerBound(c).value, (exact_gap - 0.25) * 0.997,
          exact_gap - 0.25);
  }
  // Empty room: the straight line.
  c.world = geometry::World({0, 0, 10, 10}, {});
  c.start = {1, 2, 0};
  c.goal.x = 7;
  c.goal.y = 10 - 2;
  check("empty: straight", ComputeLowerBound(c).value, std::hypot(6, 6) - 0.25 - 1e-9,
        std::hypot(6, 6) - 0.25 + 1e-9);
  // Car facing away from a goal 2 m ahead of its back: Reeds-Shepp = reverse
  // straight, 2 - tol.
  c.robot.model = "car";
  c.start = {5, 5, 0};
  c.goal.x = 3;
  c.goal.y = 5;
  check("car: straight reverse", ComputeLowerBound(c).reeds_shepp, 1.75 - 0.2, 1.75 + 1e-6);
  // Car with the goal 1 m to its side: Reeds-Shepp needs more than 1 - tol.
  c.start = {5, 5, 0};
  c.goal.x = 5;
  c.goal.y = 6;
  const double rs_side = ComputeLowerBound(c).reeds_shepp;
  check("car: sideways > straight", rs_side, 0.75 + 1e-3, 10);
  return failures;
}

ordered_json RunJson(const OmplRun& r) {
  return {{"solved", r.solved},   {"time_s", r.time_s},
          {"length", r.length},   {"simplified_length", r.simplified_length},
          {"first_solution_s", r.first_solution_s}, {"iterations", r.iterations}};
}

// mdle's runs as a planner in the OMPL log.
ExtraPlanner MdleAsPlanner(const std::string& name, const MdleResult& m, std::size_t k) {
  ExtraPlanner p;
  p.name = name;
  if (k >= m.runs.size()) return p;
  const MdleRun& r = m.runs[k];
  std::map<std::string, std::string> run;
  run["time REAL"] = std::to_string(r.wall_ms / 1000.0);
  run["solved BOOLEAN"] = r.reached ? "1" : "0";
  run["approximate solution BOOLEAN"] = "0";
  run["status ENUM"] = r.reached ? "6" : "2";  // PlannerStatus EXACT_SOLUTION / TIMEOUT
  if (r.reached) {
    run["solution length REAL"] = std::to_string(r.path_length);
    run["simplified solution length REAL"] = std::to_string(r.path_length);
  }
  run["partial plans INTEGER"] = std::to_string(r.partial_plans);
  run["time per decision REAL"] = std::to_string(r.ms_per_decision() / 1000.0);
  run["plan length INTEGER"] = std::to_string(r.plan_length);
  run["disks INTEGER"] = std::to_string(r.disks);
  run["simulated duration REAL"] = std::to_string(r.duration);
  run["collisions INTEGER"] = std::to_string(r.collisions);
  if (k < m.certification.size()) {
    run["certified fraction REAL"] = std::to_string(m.certification[k].certified_fraction);
  }
  p.runs.push_back(run);
  return p;
}

}  // namespace
}  // namespace mdle::peers

int main(int argc, char** argv) {
  using namespace mdle::peers;
  CLI::App app{"mdle's reactive planner side by side with OMPL's RRT* and a lower bound"};
  std::vector<std::string> cases;
  int generate = 0;
  std::uint64_t seed = 1;
  std::vector<double> budgets{1.0, 5.0};
  int ompl_runs = 1;
  int car_every = 4;
  int obstacles = 20;
  double world_size = 20.0;
  std::string mdle_path;
  std::string out_dir = "peers-out";
  std::string logs_dir;
  double mdle_timeout = 300;
  bool self_test = false;
  app.add_option("cases", cases, "mdle-case/1 files");
  app.add_option("--generate", generate, "number of generated worlds");
  app.add_option("--seed", seed, "seed of the first generated world (then seed+1, ...)");
  app.add_option("--obstacles", obstacles, "obstacles per generated world");
  app.add_option("--size", world_size, "side of the generated square worlds, metres");
  app.add_option("--car-every", car_every, "every k-th generated world drives the car (0: never)");
  app.add_option("--budgets", budgets, "OMPL time budgets, seconds")->delimiter(',');
  app.add_option("--ompl-runs", ompl_runs, "RRT* runs per world and budget");
  app.add_option("--mdle", mdle_path, "the mdle binary (none: skip mdle)");
  app.add_option("--mdle-timeout", mdle_timeout, "seconds before an mdle run is abandoned");
  app.add_option("--out", out_dir, "output directory (results.json, worlds/, mdle/)");
  app.add_option("--logs", logs_dir, "directory for the OMPL benchmark logs (default OUT/logs)");
  app.add_flag("--self-test", self_test, "check the lower bound on analytic worlds and exit");
  CLI11_PARSE(app, argc, argv);

  if (self_test) {
    const int failures = SelfTest();
    std::cout << (failures ? "self-test FAILED\n" : "self-test passed\n");
    return failures ? 1 : 0;
  }
  if (logs_dir.empty()) logs_dir = out_dir + "/logs";
  fs::create_directories(out_dir + "/worlds");
  fs::create_directories(logs_dir);
  ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(seed));

  std::vector<World> worlds;
  for (const auto& p : cases) {
    World w;
    w.c = mdle::geometry::LoadCase(p);
    w.name = w.c.name.empty() ? fs::path(p).stem().string() : w.c.name;
    w.path = fs::absolute(p).string();
    w.source = "bundled";
    // Two bundled cases may share a name: their logs and outputs must not collide.
    for (const auto& other : worlds)
      if (other.name == w.name) w.name = fs::path(p).parent_path().filename().string() + "-" + w.name;
    worlds.push_back(std::move(w));
  }
  for (int i = 0; i < generate; ++i) {
    World w;
    const bool car = car_every > 0 && (i % car_every) == car_every - 1;
    w.c = SolvableCase(seed + i, obstacles, car ? "car" : "unicycle", world_size);
    w.name = w.c.name;
    w.path = fs::absolute(out_dir + "/worlds/" + Slug(w.name) + ".json").string();
    WriteText(w.path, mdle::geometry::ToJson(w.c).dump(2) + "\n");
    w.source = "generated";
    worlds.push_back(std::move(w));
  }

  ordered_json results = {{"format", "mdle-peers/1"},
                          {"ompl_version", OmplVersion()},
                          {"budgets", budgets},
                          {"ompl_runs", ompl_runs},
                          {"seed", seed},
                          {"worlds", ordered_json::array()}};
  int bound_violations = 0;
  for (const auto& w : worlds) {
    std::cerr << "[peers] " << w.name << " (" << w.c.robot.model << ", "
              << w.c.world.obstacles().size() << " obstacles)\n";
    ordered_json row = {{"name", w.name}, {"source", w.source}, {"case", w.path},
                        {"model", w.c.robot.model},
                        {"obstacles", w.c.world.obstacles().size()}};
    const auto t0 = std::chrono::steady_clock::now();
    const LowerBound lb = ComputeLowerBound(w.c);
    const double lb_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    row["lower_bound"] = {{"value", lb.value},           {"euclidean", lb.euclidean},
                          {"reeds_shepp", lb.reeds_shepp}, {"reachable", lb.goal_reachable},
                          {"graph_nodes", lb.graph_nodes}, {"ms", lb_ms}};
    auto below_bound = [&](double length) { return length < lb.value * (1 - 1e-9) - 1e-9; };

    MdleResult m;
    if (!mdle_path.empty()) {
      m = RunMdle(mdle_path, w.path, fs::absolute(out_dir + "/mdle/" + Slug(w.name)).string(), 2,
                  mdle_timeout);
      ordered_json mj = {{"exit", m.exit_code}, {"error", m.error},
                         {"process_wall_ms", m.process_wall_ms}, {"runs", ordered_json::array()}};
      for (std::size_t k = 0; k < m.runs.size(); ++k) {
        const auto& r = m.runs[k];
        ordered_json rj = {{"reached", r.reached},         {"path_length", r.path_length},
                           {"duration", r.duration},       {"wall_ms", r.wall_ms},
                           {"partial_plans", r.partial_plans},
                           {"ms_per_decision", r.ms_per_decision()},
                           {"plan_length", r.plan_length}, {"disks", r.disks},
                           {"collisions", r.collisions},   {"min_clearance", r.min_clearance}};
        if (k < m.certification.size()) {
          const auto& cert = m.certification[k];
          rj["certificate"] = {{"verdict", cert.verdict},
                               {"certified_fraction", cert.certified_fraction},
                               {"atoms", cert.atoms},
                               {"atoms_covered", cert.atoms_covered},
                               {"source", cert.source}};
        }
        if (r.reached && below_bound(r.path_length)) {
          ++bound_violations;
          rj["below_lower_bound"] = true;
        }
        mj["runs"].push_back(rj);
      }
      row["mdle"] = mj;
    }

    ordered_json oj = ordered_json::object();
    for (double budget : budgets) {
      OmplOptions o;
      o.budget_s = budget;
      o.runs = ompl_runs;
      std::ostringstream bname;
      bname << budget;
      o.experiment = w.name + " (" + w.c.robot.model + ", " + bname.str() + " s)";
      o.log_path = logs_dir + "/" + Slug(w.name) + "_" + bname.str() + "s.log";
      o.parameters["world STRING"] = w.name;
      o.parameters["model STRING"] = w.c.robot.model;
      o.parameters["obstacles INTEGER"] = std::to_string(w.c.world.obstacles().size());
      o.parameters["lower bound REAL"] = std::to_string(lb.value);
      if (!m.runs.empty()) {
        o.extra.push_back(MdleAsPlanner("mdle_reactive", m, 0));
        if (m.runs.size() > 1) o.extra.push_back(MdleAsPlanner("mdle_learned", m, 1));
      }
      const auto runs = RunRrtStar(w.c, o);
      ordered_json arr = ordered_json::array();
      for (const auto& r : runs) {
        auto rj = RunJson(r);
        if (r.solved && below_bound(r.length)) {
          ++bound_violations;
          rj["below_lower_bound"] = true;
        }
        arr.push_back(rj);
      }
      oj[bname.str()] = arr;
      oj[bname.str() + "_log"] = fs::absolute(o.log_path).string();
    }
    row["ompl"] = oj;
    results["worlds"].push_back(row);
    WriteText(out_dir + "/results.json", results.dump(1) + "\n");
  }
  results["bound_violations"] = bound_violations;
  WriteText(out_dir + "/results.json", results.dump(1) + "\n");
  std::cerr << "[peers] " << worlds.size() << " worlds, " << bound_violations
            << " paths below the lower bound\n";
  return bound_violations == 0 ? 0 : 1;
}
