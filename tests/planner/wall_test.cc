// The wall between the world and the planner (issue 13): the planner library
// cannot read obstacles, and a run is a function of its sensor readings
// alone (a recorded run replays bit for bit with no world at all).
#include <array>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "automata/plan_io.h"
#include "geometry/generate.h"
#include "geometry/sensor_source.h"
#include "geometry/simulator.h"
#include "geometry/world.h"
#include "planner/planner.h"
#include "planner/simulate.h"

namespace {

using namespace mdle;

std::string Command(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  pclose(p);
  return out;
}

// Nothing the planner library calls takes a world, a case or the simulator:
// every function that reads obstacles takes a geometry::World.
TEST(Wall, PlannerLibraryCallsNothingThatReadsObstacles) {
  const std::string lib = MDLE_PLANNER_LIBRARY;
  const bool shared = lib.find(".so") != std::string::npos;
  const std::string symbols =
      Command("nm -C --undefined-only " + std::string(shared ? "-D " : "") + "'" + lib + "'");
  ASSERT_NE(symbols.find("mdle::"), std::string::npos) << "nm gave nothing for " << lib;
  std::istringstream in(symbols);
  std::string line;
  int checked = 0;
  const std::regex forbidden(
      R"(geometry::(World\b|WorldIndex|Case\b|Simulator|Sense\(|RayCast|Clearance|Exact|MakeSensingFunction|LoadCase|ParseCase|CheckClearance|Generate|ProbablySolvable|VerifiedFreeDisk|Verify\())");
  while (std::getline(in, line)) {
    if (line.find("mdle::") == std::string::npos) continue;
    ++checked;
    EXPECT_FALSE(std::regex_search(line, forbidden)) << line;
  }
  EXPECT_GT(checked, 5);
}

// Planner sources include only the geometry headers that know no world.
TEST(Wall, PlannerSourcesIncludeNoWorld) {
  const std::set<std::string> allowed = {"geometry/types.h", "geometry/robot.h",
                                         "geometry/predicates.h", "geometry/sensor_source.h",
                                         "geometry/free_disk.h", "geometry/world_model.h"};
  const std::filesystem::path root(MDLE_SOURCE_DIR);
  const std::regex include(R"re(#include\s+"([^"]+)")re");
  auto includes = [&](const std::filesystem::path& f) {
    std::ifstream in(f);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    std::vector<std::string> out;
    for (std::sregex_iterator it(text.begin(), text.end(), include), end; it != end; ++it)
      out.push_back((*it)[1]);
    return out;
  };
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(root / "planner")) {
    const std::string name = e.path().filename().string();
    if (name.rfind("simulate.", 0) == 0) continue;  // the world's side
    if (e.path().extension() != ".h" && e.path().extension() != ".cc") continue;
    ++files;
    for (const std::string& inc : includes(e.path()))
      if (inc.rfind("geometry/", 0) == 0 || inc.rfind("verify/", 0) == 0)
        EXPECT_TRUE(allowed.count(inc) || inc.rfind("verify/", 0) == 0) << name << " includes " << inc;
  }
  EXPECT_GT(files, 8);
  // And the allowed headers include no world themselves.
  for (const std::string& h : allowed)
    for (const std::string& inc : includes(root / h))
      if (inc.rfind("geometry/", 0) == 0) EXPECT_TRUE(allowed.count(inc)) << h << " includes " << inc;
}

bool SameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

// Record every reading of a two-run case, then run the planner again on the
// recording alone: the same trajectory, bit for bit, and the same plan.
void ExpectReplayMatches(const geometry::Case& c, const std::string& file) {
  const geometry::Task task = geometry::TaskOf(c);
  const planner::PlannerOptions o = planner::PlannerOptions::FromCase(task, file);
  const planner::ReactivePlanner p(task, planner::AlphabetForCase(task, file, o.lambda), o);
  geometry::Simulator sim(c.world, c.robot);
  geometry::RecordingSensorSource rec(sim);
  const auto live = p.RunRepeated(2, rec);
  ASSERT_GT(rec.events().size(), 10u);
  geometry::ReplaySensorSource replay(rec.events());
  const auto again = p.RunRepeated(2, replay);
  EXPECT_TRUE(replay.exhausted()) << replay.asked() << " of " << rec.events().size();
  ASSERT_EQ(live.size(), again.size());
  for (std::size_t k = 0; k < live.size(); ++k) {
    const auto& a = live[k].trajectory;
    const auto& b = again[k].trajectory;
    ASSERT_EQ(a.size(), b.size()) << "run " << k;
    for (std::size_t i = 0; i < a.size(); ++i)
      for (int j = 0; j < 4; ++j) ASSERT_TRUE(SameBits(a[i][j], b[i][j])) << "run " << k << " row " << i;
    EXPECT_EQ(automata::FormatProgram(live[k].executed), automata::FormatProgram(again[k].executed));
    EXPECT_EQ(live[k].free_disks.size(), again[k].free_disks.size());
    EXPECT_TRUE(SameBits(live[k].figures.performance, again[k].figures.performance));
  }
}

TEST(Wall, RecordedReadingsReplayBitForBit) {
  for (const char* name : {"u_trap.json", "paper_fig6.json"}) {
    SCOPED_TRACE(name);
    const std::string file = std::string(MDLE_CASES_DIR) + "/" + name;
    ExpectReplayMatches(geometry::LoadCase(file), file);
  }
  for (std::uint64_t seed : {3u, 11u}) {
    SCOPED_TRACE(seed);
    geometry::GenerateOptions g;
    g.seed = seed;
    g.obstacles = 30;
    ExpectReplayMatches(geometry::GenerateCase(g), "");
  }
}

// A replay asked a question it never recorded fails loudly.
TEST(Wall, ReplayRefusesOtherQuestions) {
  geometry::ReplaySensorSource empty({});
  EXPECT_THROW((void)empty.Read(geometry::Pose{0, 0, 0}, false), std::logic_error);
  const std::string file = std::string(MDLE_CASES_DIR) + "/u_trap.json";
  const geometry::Case c = geometry::LoadCase(file);
  geometry::Simulator sim(c.world, c.robot);
  geometry::RecordingSensorSource rec(sim);
  (void)rec.Read(geometry::Pose{c.start.x, c.start.y, c.start.theta}, false);
  geometry::ReplaySensorSource replay(rec.events());
  EXPECT_THROW((void)replay.Read(geometry::Pose{c.start.x + 1e-12, c.start.y, c.start.theta}, false),
               std::logic_error);
}

}  // namespace
