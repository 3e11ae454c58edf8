// docs/TUTORIAL.md does what it says: its program and disks are taken from
// the page itself, and each command's claimed outcome (output, figures, exit
// code) is checked against the real binary, so the page cannot rot.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <vector>

#include "tests/cli/cli_runner.h"

namespace {

using mdle::cli_test::CliResult;
using mdle::cli_test::ReadAll;
using mdle::cli_test::RunCli;
using mdle::cli_test::ScratchDir;

// The fenced code blocks of the page, in order: {language, body}.
std::vector<std::pair<std::string, std::string>> Blocks(const std::string& md) {
  std::vector<std::pair<std::string, std::string>> out;
  const std::regex fence("```(\\w*)\\n([\\s\\S]*?)```");
  for (auto it = std::sregex_iterator(md.begin(), md.end(), fence); it != std::sregex_iterator(); ++it)
    out.emplace_back((*it)[1], (*it)[2]);
  return out;
}

// The block right after the sentence naming `file` ("Save this as `f`").
std::string SavedAs(const std::string& md, const std::string& file) {
  const std::size_t at = md.find("`" + file + "`");
  EXPECT_NE(at, std::string::npos) << file;
  const auto blocks = Blocks(md.substr(at));
  EXPECT_FALSE(blocks.empty()) << file;
  return blocks.empty() ? "" : blocks.front().second;
}

// `mdle verify PLAN --disks DISKS --initial-box 0.02,0.02,0.01 -o CERT`
// certifies (exit 0), and `mdle recheck CERT` finds it valid (exit 0).
void ExpectCertifiedAndRechecked(const std::string& plan, const std::string& disks,
                                 const std::string& cert) {
  const CliResult verify =
      RunCli({"verify", plan, "--disks", disks, "--initial-box", "0.02,0.02,0.01", "-o", cert});
  EXPECT_EQ(verify.exit_code, 0) << verify.out << verify.err;
  EXPECT_NE(verify.out.find("verdict: certified"), std::string::npos) << verify.out;
  const CliResult recheck = RunCli({"recheck", cert});
  EXPECT_EQ(recheck.exit_code, 0) << recheck.out;
  EXPECT_EQ(recheck.out.rfind("valid: the certificate re-checks", 0), 0u) << recheck.out;
}

// Sections 2-4: check, exec (x = 1, y = 0.5, theta = pi/2, |pi| = 3,
// T = 3.0708 s, Pi = 3.3708, cruise cut by its interrupt after 0.5 s),
// verify with the initial box (certified, exit 0), recheck (valid), the
// planner run on paper_fig6 and its certificate, the centre path certified
// against the world model, and `unknown` (exit 3) with --case.
TEST(Tutorial, EveryStepDoesWhatItSays) {
  const std::string md = ReadAll(std::string(MDLE_CASES_DIR) + "/../docs/TUTORIAL.md");
  ASSERT_FALSE(md.empty());
  ScratchDir dir;
  const std::string hello = dir / "hello.mdle", disks = dir / "free.json";
  std::ofstream(hello) << SavedAs(md, "hello.mdle");
  std::ofstream(disks) << SavedAs(md, "free.json");

  const CliResult check = RunCli({"check", hello});
  EXPECT_EQ(check.exit_code, 0) << check.err;
  EXPECT_NE(check.out.find("ok (unicycle, 3 atoms, 3 behaviours)"), std::string::npos) << check.out;
  EXPECT_NE(md.find("ok (unicycle, 3 atoms, 3 behaviours)"), std::string::npos);

  const CliResult exec = RunCli({"exec", hello, "--json"});
  ASSERT_EQ(exec.exit_code, 0) << exec.err;
  const auto j = nlohmann::json::parse(exec.out);
  EXPECT_NEAR(j["final"]["x"].get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(j["final"]["y"].get<double>(), 0.5, 1e-6);
  EXPECT_NEAR(j["final"]["theta"].get<double>(), 1.5707963267948966, 1e-12);
  EXPECT_EQ(j["length"], 3);
  EXPECT_NEAR(j["duration"].get<double>(), 3.0708, 5e-5);
  EXPECT_NEAR(j["performance"].get<double>(), 3.3708, 5e-5);
  ASSERT_EQ(j["executed"].size(), 3u);
  EXPECT_EQ(j["executed"][2]["ended_by"], "interrupt");
  EXPECT_NEAR(j["executed"][2]["duration"].get<double>(), 0.5, 1e-6);
  for (const char* claim : {"x = 1, y = 0.5, theta = 1.5708", "T(pi)` = 3.0708 s", "= 3.3708"})
    EXPECT_NE(md.find(claim), std::string::npos) << claim;

  ExpectCertifiedAndRechecked(hello, disks, dir / "hello.cert.json");

  const std::string fig6 = dir / "fig6";
  const std::string c = std::string(MDLE_CASES_DIR) + "/paper_fig6.json";
  const CliResult run = RunCli({"run", c, "--runs", "2", "--out", fig6});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  for (const char* f : {"report.md", "plan.mdle", "plan.json", "disks.json", "trajectory.csv",
                        "world.svg", "certificate.json"})
    EXPECT_TRUE(std::filesystem::exists(fig6 + "/" + f)) << f;
  EXPECT_EQ(RunCli({"recheck", fig6 + "/certificate.json"}).exit_code, 0);
  const CliResult centre =
      RunCli({"verify", fig6 + "/plan.json", "--disks", fig6 + "/disks.json"});
  EXPECT_EQ(centre.exit_code, 0) << centre.out;
  const CliResult with_case =
      RunCli({"verify", fig6 + "/plan.json", "--disks", fig6 + "/disks.json", "--case", c});
  EXPECT_EQ(with_case.exit_code, 3) << with_case.out;
  EXPECT_NE(with_case.out.find("verdict: unknown"), std::string::npos) << with_case.out;
}

// The README's five-minute section: its program and disks run, certify
// (exit 0, `verdict: certified`) and recheck, and exec ends where it says.
TEST(Tutorial, ReadmeFiveMinutesWorks) {
  const std::string readme = ReadAll(std::string(MDLE_CASES_DIR) + "/../README.md");
  const std::size_t at = readme.find("## Five minutes");
  ASSERT_NE(at, std::string::npos);
  const auto blocks = Blocks(readme.substr(at));
  ASSERT_GE(blocks.size(), 3u);
  ScratchDir dir;
  const std::string hello = dir / "hello.mdle", disks = dir / "free.json";
  std::ofstream(hello) << blocks[0].second;
  std::ofstream(disks) << blocks[1].second;
  const CliResult exec = RunCli({"exec", hello});
  EXPECT_EQ(exec.exit_code, 0) << exec.err;
  EXPECT_NE(exec.out.find("final: x = 1, y = 0.5, theta = 1.5708"), std::string::npos) << exec.out;
  EXPECT_NE(exec.out.find("= 3.3708"), std::string::npos) << exec.out;
  ExpectCertifiedAndRechecked(hello, disks, dir / "c.json");
}

}  // namespace
