// The `mdle optimise` command: JSON fields, exit codes, the written plan.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "automata/plan_io.h"

namespace {

struct CliRun {
  int code = -1;
  std::string out, err;
};

CliRun Mdle(const std::string& args) {
  const auto err_path = std::filesystem::temp_directory_path() /
                        ("mdle_optimise_cli_err_" + std::to_string(::getpid()));
  const std::string cmd = std::string(MDLE_CLI_PATH) + " " + args + " 2>" + err_path.string();
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream e(err_path);
  r.err.assign(std::istreambuf_iterator<char>(e), std::istreambuf_iterator<char>());
  return r;
}

std::string Data(const std::string& f) { return std::string(MDLE_TEST_DATA_DIR) + "/" + f; }

bool HaveCli() { return std::filesystem::exists(MDLE_CLI_PATH); }

// --json prints exactly the documented fields, in order, with the known optimum.
TEST(OptimiseCli, JsonFieldsAndOptimum) {
  if (!HaveCli()) GTEST_SKIP() << "mdle not built";
  for (const char* backend : {"ipopt", "nlopt"}) {
    const CliRun r = Mdle("optimise " + Data("turn_straight.json") + " --target 3,4 --json --backend " + backend);
    ASSERT_EQ(r.code, 0) << r.out;
    const auto j = nlohmann::ordered_json::parse(r.out);
    std::vector<std::string> keys;
    for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
    EXPECT_EQ(keys, (std::vector<std::string>{"status", "backend", "word", "alpha", "beta",
                                               "performance", "duration", "length", "final",
                                               "iterations", "starts", "starts_agreed",
                                               "kkt_residual", "constraint_violation",
                                               "from_written", "certificate", "solve_ms",
                                               "message"}));
    EXPECT_EQ(j["word"], (nlohmann::json::array({"turn", "straight"})));
    EXPECT_LE(j["kkt_residual"].get<double>(), 1e-6);
    EXPECT_LE(j["constraint_violation"].get<double>(), 1e-7);
    EXPECT_GE(j["starts"].get<int>(), 1);
    EXPECT_GE(j["starts_agreed"].get<int>(), 1);
    EXPECT_EQ(j["status"], "optimal");  // [turn, straight]: the closed form proves it
    EXPECT_EQ(j["backend"], backend);
    const double T = std::atan2(4.0, 3.0) / 1.5 + 5.0;
    EXPECT_NEAR(j["duration"].get<double>(), T, 1e-6);
    EXPECT_NEAR(j["performance"].get<double>(), T + 0.2, 1e-6);
    EXPECT_EQ(j["length"], 2);
    EXPECT_NEAR(j["final"]["x"].get<double>(), 3.0, 1e-6);
    EXPECT_NEAR(j["final"]["y"].get<double>(), 4.0, 1e-6);
    EXPECT_EQ(j["alpha"].size(), 2u);
  }
}

// -o writes the optimised plan, which executes to the target.
TEST(OptimiseCli, WritesTheOptimisedPlan) {
  if (!HaveCli()) GTEST_SKIP() << "mdle not built";
  const auto dir = std::filesystem::temp_directory_path() / "mdle_optimise_cli_test";
  std::filesystem::create_directories(dir);
  for (const char* name : {"out.json", "out.mdle"}) {
    const std::string out = (dir / name).string();
    std::filesystem::remove(out);
    const CliRun r = Mdle("optimise " + Data("turn_straight.json") + " --target 3,4 -o " + out);
    ASSERT_EQ(r.code, 0);
    const auto program = mdle::automata::LoadProgram(out);
    ASSERT_EQ(program.plan.behaviours.size(), 1u);
    EXPECT_EQ(program.plan.behaviours[0].items.size(), 2u);
  }
}

// Infeasible problems exit 1 and write nothing; bad input exits 2.
TEST(OptimiseCli, ExitCodes) {
  if (!HaveCli()) GTEST_SKIP() << "mdle not built";
  const auto out = std::filesystem::temp_directory_path() / "mdle_optimise_infeasible.json";
  std::filesystem::remove(out);
  EXPECT_EQ(Mdle("optimise " + Data("turn_straight.json") + " --target 3,4 --disks " +
                 Data("far_apart.json") + " -o " + out.string()).code, 1);
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_EQ(Mdle("optimise " + Data("turn_straight.json") + " --target 300,400").code, 1);
  EXPECT_EQ(Mdle("optimise " + Data("turn_straight.json") + " --target 3").code, 2);
  EXPECT_EQ(Mdle("optimise " + Data("turn_straight.json") + " --target 3,4 --backend cplex").code, 2);
  EXPECT_EQ(Mdle("optimise " + Data("missing.json") + " --target 3,4").code, 2);
  const CliRun bad = Mdle("optimise " + Data("turn_straight.json") + " --target 3,4 --json --disks " +
                       Data("far_apart.json"));
  EXPECT_EQ(bad.code, 1);
  EXPECT_EQ(nlohmann::json::parse(bad.out)["status"], "infeasible");
  // Bad flags name themselves.
  for (const char* flags : {"--target 3,4,5,6", "--target 3,inf", "--target 3,4 --starts 0",
                            "--target 3,4 --time-limit 0", "--target 3,4 --backend cplex"}) {
    const CliRun r = Mdle("optimise " + Data("turn_straight.json") + " " + flags);
    EXPECT_EQ(r.code, 2) << flags;
    const std::string flag = std::string(flags).find("--starts") != std::string::npos ? "--starts"
                             : std::string(flags).find("--time-limit") != std::string::npos
                                 ? "--time-limit"
                             : std::string(flags).find("--backend") != std::string::npos ? "--backend"
                                                                                       : "--target";
    EXPECT_NE(r.err.find(flag), std::string::npos) << flags << ": " << r.err;
  }
}

// A pose target needing more atoms than the plan has (three equalities, two
// variables) is answered in the least-squares sense, never an internal error.
TEST(OptimiseCli, MoreEqualitiesThanVariables) {
  if (!HaveCli()) GTEST_SKIP() << "mdle not built";
  for (const char* backend : {"ipopt", "nlopt", "nlopt-cobyla"}) {
    const CliRun r = Mdle("optimise " + Data("turn_straight.json") + " --target 3,4,2 --json --backend " +
                          backend);
    EXPECT_TRUE(r.code == 1 || r.code == 3) << backend << ": " << r.err;
    EXPECT_EQ(r.err.find("internal"), std::string::npos) << r.err;
  }
}

// --search-words 2 finds [turn, straight] from the alphabet alone.
TEST(OptimiseCli, WordSearch) {
  if (!HaveCli()) GTEST_SKIP() << "mdle not built";
  const CliRun r = Mdle("optimise " + Data("turn_straight.json") + " --target 3,4 --search-words 2 --json");
  ASSERT_EQ(r.code, 0);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["duration"].get<double>(), std::atan2(4.0, 3.0) / 1.5 + 5.0, 1e-6);
  EXPECT_EQ(j["length"], 2);
}

}  // namespace
