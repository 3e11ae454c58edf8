// `mdle run` end to end: the --json fields in order, --out files, exit codes.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

namespace {

struct Output {
  int code = -1;
  std::string out;
};

Output Mdle(const std::string& args) {
  const std::string cmd = std::string(MDLE_CLI_PATH) + " " + args + " 2>/dev/null";
  Output o;
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) o.out.append(buf.data(), n);
  const int status = pclose(p);
  o.code = WEXITSTATUS(status);
  return o;
}

std::string Case(const std::string& name) { return std::string(MDLE_CASES_DIR) + "/" + name; }

// --json prints exactly the documented keys, runs with their ratio; exit 0 when reached.
TEST(RunCommand, JsonFieldsAndRuns) {
  const Output o = Mdle("run " + Case("u_trap.json") + " --runs 2 --json");
  ASSERT_EQ(o.code, 0);
  const auto j = nlohmann::ordered_json::parse(o.out);
  std::vector<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"reached", "path_length", "duration", "plan_length",
                                            "performance", "partial_plans", "disks",
                                            "min_clearance", "collisions", "unsafe_disks",
                                            "max_intrusion", "free_disk", "strategy",
                                            "learning", "wall_ms", "planner_ms", "trajectory",
                                            "runs"}));
  // Each run carries its own trajectory and what produced it.
  for (const auto& r : j["runs"]) {
    EXPECT_GE(r["planner_ms"].get<double>(), 0.0);
    EXPECT_LE(r["planner_ms"].get<double>(), r["wall_ms"].get<double>());
    EXPECT_GT(r["trajectory"].size(), 2u);
    EXPECT_EQ(r["free_disk"], "paper");
    EXPECT_EQ(r["strategy"], "map");
    EXPECT_TRUE(r["unsafe_disks"].is_number_integer());
    EXPECT_GE(r["max_intrusion"].get<double>(), 0.0);
  }
  EXPECT_EQ(j["runs"][1]["trajectory"], j["trajectory"]);
  EXPECT_TRUE(j["reached"].get<bool>());
  EXPECT_EQ(j["collisions"].get<int>(), 0);
  ASSERT_EQ(j["runs"].size(), 2u);
  EXPECT_DOUBLE_EQ(j["runs"][0]["ratio"].get<double>(), 1.0);
  EXPECT_LE(j["runs"][1]["ratio"].get<double>(), 0.7);
  // The top level is the last run.
  EXPECT_DOUBLE_EQ(j["path_length"].get<double>(), j["runs"][1]["path_length"].get<double>());
  // Trajectory rows [t, x, y, theta], t non-decreasing, at most 0.05 s apart.
  const auto& t = j["trajectory"];
  ASSERT_GT(t.size(), 2u);
  for (size_t i = 1; i < t.size(); ++i) {
    EXPECT_GE(t[i][0].get<double>(), t[i - 1][0].get<double>());
    EXPECT_LE(t[i][0].get<double>() - t[i - 1][0].get<double>(), 0.05 + 1e-9);
  }
}

// --out writes every file; an unsolvable world exits 1; a missing file exits 2.
TEST(RunCommand, OutDirectoryAndExitCodes) {
  const auto dir = std::filesystem::temp_directory_path() / "mdle_run_test_out";
  std::filesystem::remove_all(dir);
  const Output o = Mdle("run " + Case("sparse_clutter.json") + " --out " + dir.string());
  EXPECT_EQ(o.code, 0);
  for (const char* f : {"plan.mdle", "plan.json", "disks.json", "trajectory.csv", "world.svg",
                        "report.md", "certificate.json"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  std::ifstream disks(dir / "disks.json");
  const auto d = nlohmann::json::parse(disks);
  EXPECT_EQ(d["format"], "mdle-disks/1");
  std::ifstream cert(dir / "certificate.json");
  const auto c = nlohmann::json::parse(cert);
  EXPECT_EQ(c["verdict"], "certified");
  EXPECT_EQ(Mdle("run " + Case("enclosed_goal.json") + " --json").code, 1);
  EXPECT_EQ(Mdle("run /nonexistent/case.json").code, 2);
  EXPECT_EQ(Mdle("run " + Case("u_trap.json") + " --optimiser simplex").code, 2);
  std::filesystem::remove_all(dir);
}

// Learning takes a candidate only when it is certified: on these worlds the
// learned run's certificate (the executed plan inside the disks it used)
// says certified for every free-disk rule and strategy. paper_fig6 under
// `sound` once took a learned hop that left its disks by 0.33 m (two disks
// equal to rounding fooled the floating-point prefilter).
TEST(RunCommand, LearnedRunsAreCertified) {
  const auto dir = std::filesystem::temp_directory_path() / "mdle_run_learned_cert";
  struct Variant {
    const char* file;
    const char* free_disk;
    const char* strategy;
  };
  const Variant variants[] = {{"paper_fig6.json", "sound", "tangent"}, {"paper_fig6.json", "paper", "paper"},
                              {"paper_fig6.json", "paper", "map"},     {"rooms_doors.json", "paper", "paper"},
                              {"rooms_doors.json", "paper", "map"},    {"u_trap.json", "paper", "tangent"}};
  for (const Variant& v : variants) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    std::ifstream in(Case(v.file));
    auto c = nlohmann::json::parse(in);
    c["planner"]["free_disk"] = v.free_disk;
    c["planner"]["strategy"] = v.strategy;
    if (std::string(v.free_disk) == "sound") c["world"]["min_obstacle_width"] = 0.3;
    // The case's relative paths (an alphabet file) resolve against the cases folder.
    if (c["planner"].contains("alphabet"))
      c["planner"]["alphabet"] = std::string(MDLE_CASES_DIR) + "/" + c["planner"]["alphabet"].get<std::string>();
    const auto file = dir / "case.json";
    std::ofstream(file) << c.dump();
    const Output o = Mdle("run " + file.string() + " --runs 2 --json --out " + (dir / "out").string());
    SCOPED_TRACE(std::string(v.file) + " " + v.free_disk + "/" + v.strategy);
    ASSERT_EQ(o.code, 0);
    const auto j = nlohmann::json::parse(o.out);
    ASSERT_EQ(j["runs"].size(), 2u);
    EXPECT_TRUE(j["runs"][1]["reached"].get<bool>());
    EXPECT_LE(j["runs"][1]["performance"].get<double>(), j["runs"][0]["performance"].get<double>());
    std::ifstream cert(dir / "out" / "certificate.json");
    EXPECT_EQ(nlohmann::json::parse(cert)["verdict"], "certified");
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
