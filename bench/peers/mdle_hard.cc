// mdle_hard: the hard generated families (hard.h) as mdle-case/1 files with
// their labels and lower bounds, for bench/peers/hard.sh.
//   mdle_hard --write-hard DIR [--per-family 30] [--enclosed 3]
//   mdle_hard --self-test
// Writes DIR/<name>.json (the case), DIR/<name>.bound.json (its lower bound)
// and DIR/manifest.json (name, family, seed, enclosed, solvable, lower_bound).
#include <CLI/CLI.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>

#include "bench/peers/hard.h"
#include "geometry/generate.h"
#include "geometry/world.h"

namespace fs = std::filesystem;
using nlohmann::ordered_json;
using namespace mdle::peers;

namespace {

void WriteText(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp);
    f << text;
    if (!f) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, path);
}

ordered_json BoundJson(const HardWorld& h) {
  const auto& c = h.c;
  const double straight =
      std::max(0.0, std::hypot(c.goal.x - c.start.x, c.goal.y - c.start.y) - c.goal.tolerance);
  ordered_json j = {
      {"name", h.name},
      {"family", h.family},
      {"seed", h.seed},
      {"enclosed", h.enclosed},
      {"solvable", h.solvable},
      {"visibility_reachable", h.bound.goal_reachable},
      {"grid_solvable", h.grid_solvable},
      {"bottleneck_clearance", h.bottleneck},
      {"lower_bound", h.bound.goal_reachable ? ordered_json(h.bound.value) : ordered_json()},
      {"straight_line", straight},
      {"obstacles", c.world.obstacles().size()},
      {"graph_nodes", h.bound.graph_nodes},
      {"bound_ms", h.bound_ms},
      {"case", h.name + ".json"}};
  j["params"] = h.params;
  return j;
}

// Smallest width of an obstacle over all directions (circle: its diameter;
// convex polygon: the least distance between parallel supporting lines).
double MinWidth(const mdle::geometry::Obstacle& o) {
  if (o.kind == mdle::geometry::Obstacle::Kind::kCircle) return 2 * o.circle.radius;
  double best = std::numeric_limits<double>::infinity();
  const auto& v = o.polygon;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const auto e = v[(i + 1) % v.size()] - v[i];
    const mdle::geometry::Point n(-e.y() / e.norm(), e.x() / e.norm());
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& p : v) {
      lo = std::min(lo, n.dot(p));
      hi = std::max(hi, n.dot(p));
    }
    best = std::min(best, hi - lo);
  }
  return best;
}

int SelfTest() {
  int failures = 0;
  for (const auto& f : HardFamilies())
    for (std::uint64_t seed : {1ull, 2ull, 77ull})
      for (bool enclosed : {false, true}) {
        const auto a = HardCase(f, seed, enclosed), b = HardCase(f, seed, enclosed);
        const bool same = mdle::geometry::ToJson(a).dump() == mdle::geometry::ToJson(b).dump();
        double thinnest = std::numeric_limits<double>::infinity();
        for (const auto& o : a.world.obstacles()) thinnest = std::min(thinnest, MinWidth(o));
        const bool thick = thinnest >= 0.3 - 1e-9;
        const auto round = mdle::geometry::ParseCase(mdle::geometry::ToJson(a));
        const bool reparsed =
            mdle::geometry::ToJson(round).dump() == mdle::geometry::ToJson(a).dump();
        // No keys beyond the format's: a case file may carry no unknown key.
        const bool plain = a.extra.empty();
        bool ok = same && thick && reparsed && plain;
        if (enclosed) {
          const auto h = LabelCase(a, f, seed, true);
          ok = ok && !h.bound.goal_reachable && !h.grid_solvable;
        }
        std::cout << (ok ? "ok   " : "FAIL ") << a.name << ": deterministic " << same
                  << ", thinnest " << thinnest << ", round trip " << reparsed << ", no extra keys "
                  << plain << "\n";
        if (!ok) ++failures;
      }
  return failures;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Hard generated worlds (u-traps, corridors, clutter, rooms) with lower bounds"};
  std::string dir;
  int per_family = 30, enclosed = 3;
  bool self_test = false;
  app.add_option("--write-hard", dir, "write the cases, bounds and manifest.json into DIR");
  app.add_option("--per-family", per_family, "solvable worlds per family");
  app.add_option("--enclosed", enclosed, "enclosed-goal (unsolvable) worlds per family");
  app.add_flag("--self-test", self_test, "determinism, obstacle widths, enclosed labels");
  CLI11_PARSE(app, argc, argv);
  if (self_test) {
    const int failures = SelfTest();
    std::cout << (failures ? "self-test FAILED\n" : "self-test passed\n");
    return failures ? 1 : 0;
  }
  if (dir.empty()) {
    std::cerr << "mdle_hard: give --write-hard DIR or --self-test\n";
    return 2;
  }
  fs::create_directories(dir);
  ordered_json manifest = {{"format", "mdle-hard/1"},
                           {"per_family", per_family},
                           {"enclosed_per_family", enclosed},
                           {"worlds", ordered_json::array()}};
  static int skipped = 0;
  const auto t0 = std::chrono::steady_clock::now();
  auto worlds = HardSet(per_family, enclosed, [](const HardWorld& h) {
    const bool kept = h.enclosed ? (!h.bound.goal_reachable && !h.grid_solvable) : h.solvable;
    if (!kept) ++skipped;
    std::cerr << "[hard] " << h.name
              << (kept ? ""
                       : " (skipped: visibility " + std::to_string(h.bound.goal_reachable) +
                             ", grid " + std::to_string(h.grid_solvable) + ")")
              << (h.bound.goal_reachable ? ", bound " + std::to_string(h.bound.value) : "") << "\n";
  });
  const double total_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  for (const auto& h : worlds) {
    WriteText(fs::path(dir) / (h.name + ".json"), mdle::geometry::ToJson(h.c).dump(2) + "\n");
    const auto j = BoundJson(h);
    WriteText(fs::path(dir) / (h.name + ".bound.json"), j.dump(2) + "\n");
    manifest["worlds"].push_back(j);
  }
  manifest["skipped_seeds"] = skipped;
  WriteText(fs::path(dir) / "manifest.json", manifest.dump(1) + "\n");
  std::cerr << "[hard] wrote " << worlds.size() << " worlds to " << dir << " (" << skipped
            << " seeds skipped, " << total_ms / 1000 << " s)\n";
  return 0;
}
