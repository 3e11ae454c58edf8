// The planner's runs certify: on every bundled case, `mdle run --out` writes
// a certificate of the last run's executed plan (executed timing) that says
// `certified` and that `mdle recheck` accepts from scratch; the car's cases
// (arcs at a fixed wheel angle, steering standing still, three-point turns)
// among them.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/cli/cli_runner.h"

namespace {

using mdle::cli_test::CliResult;
using mdle::cli_test::ReadAll;
using mdle::cli_test::RunCli;
using mdle::cli_test::ScratchDir;

class RunCertifies : public ::testing::TestWithParam<std::string> {};

// The run's certificate is `certified`, covers the executed plan's atoms
// with a positive margin, and rechecks valid (exit 0).
TEST_P(RunCertifies, ExecutedPlanIsCertifiedAndRechecks) {
  const std::string name = GetParam();
  ScratchDir dir;
  const std::string out = dir / "out";
  const CliResult run =
      RunCli({"run", std::string(MDLE_CASES_DIR) + "/" + name + ".json", "--out", out});
  ASSERT_TRUE(run.exit_code == 0 || (name == "enclosed_goal" && run.exit_code == 1))
      << run.exit_code << " " << run.err;
  const auto cert = nlohmann::json::parse(ReadAll(out + "/certificate.json"));
  EXPECT_EQ(cert.at("format"), "mdle-cert/2");
  EXPECT_EQ(cert.at("timing"), "executed");
  EXPECT_EQ(cert.at("verdict"), "certified") << name << ": " << cert.value("unknown", nlohmann::json()).dump();
  EXPECT_GT(cert.at("min_margin").get<double>(), 0.0);
  const auto plan = nlohmann::json::parse(ReadAll(out + "/plan.json"));
  EXPECT_EQ(cert.at("plan"), plan);
  for (const auto& atom : cert.at("atoms")) EXPECT_TRUE(atom.at("covered").get<bool>()) << name;
  const CliResult recheck = RunCli({"recheck", out + "/certificate.json"});
  EXPECT_EQ(recheck.exit_code, 0) << name << ": " << recheck.out << recheck.err;
  const std::string report = ReadAll(out + "/report.md");
  EXPECT_NE(report.find("executed plan: certified"), std::string::npos) << report;
}

// `run --out` writes all its files or none: with report.md taken by a
// directory, it fails (exit 2, naming report.md) and leaves no plan,
// certificate, picture or staged file behind. `compile --to spaceex` alike
// for its .xml and .cfg.
TEST(RunOutput, IsAllOrNothing) {
  ScratchDir dir;
  const std::string out = dir / "out";
  std::filesystem::create_directories(out + "/report.md");
  const CliResult run =
      RunCli({"run", std::string(MDLE_CASES_DIR) + "/paper_fig5.json", "--out", out});
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("report.md"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("cannot write file"), std::string::npos) << run.err;
  std::vector<std::string> left;
  for (const auto& e : std::filesystem::directory_iterator(out)) left.push_back(e.path().filename());
  EXPECT_EQ(left, std::vector<std::string>{"report.md"});

  const std::string xml = dir / "m.xml";
  std::filesystem::create_directories(dir / "m.cfg");
  const CliResult compile = RunCli({"compile", std::string(MDLE_CASES_DIR) + "/plans/square.mdle",
                                    "--to", "spaceex", "-o", xml});
  EXPECT_EQ(compile.exit_code, 2) << compile.err;
  EXPECT_FALSE(std::filesystem::exists(xml));
}

std::vector<std::string> BundledCases() {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(MDLE_CASES_DIR))
    if (e.path().extension() == ".json") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

INSTANTIATE_TEST_SUITE_P(Bundled, RunCertifies, ::testing::ValuesIn(BundledCases()),
                         [](const auto& info) { return info.param; });

}  // namespace
