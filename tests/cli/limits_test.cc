// Bounded resources on hostile input, through the CLI: past each limit a
// clear error (exit 2) naming the file, never a hang or an out-of-memory.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tests/cli/cli_runner.h"

namespace {

using mdle::cli_test::CliResult;
using mdle::cli_test::RunCli;
using mdle::cli_test::ScratchDir;

std::string Data(const std::string& name) { return std::string(MDLE_TEST_DATA_DIR) + "/" + name; }

void Write(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

// A 65 MiB file (sparse: no disk used) is refused by every loader before it is read.
TEST(Limits, FileSizeEveryLoader) {
  ScratchDir dir;
  const std::string big = dir / "big.json";
  Write(big, "{");
  std::filesystem::resize_file(big, (std::uintmax_t{65} << 20));
  const std::string want = big + ": file larger than 64 MiB (the input size limit)";
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"check", big}, {"exec", big}, {"sense", big, "--pose", "1,1,0"},
           {"verify", Data("good.mdle"), "--disks", big}, {"recheck", big},
           {"compile", Data("good.mdle"), "--disks", big}, {"batch", big}}) {
    if (!mdle::cli_test::HasCommand(args[0])) continue;
    const CliResult r = RunCli(args, "", 60);
    EXPECT_EQ(r.exit_code, 2) << args[0] << ": " << r.err;
    EXPECT_NE(r.err.find(want), std::string::npos) << args[0] << ": " << r.err;
  }
}

// An endless file (/dev/zero) and an endless standard input stop at 64 MiB.
TEST(Limits, EndlessInputStops) {
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"check", "/dev/zero"}, {"sense", "/dev/zero", "--pose", "1,1,0"}, {"recheck", "/dev/zero"},
           {"verify", Data("good.mdle"), "--disks", "/dev/zero"}}) {
    if (!mdle::cli_test::HasCommand(args[0])) continue;
    const CliResult r = RunCli(args, "", 120);
    EXPECT_EQ(r.exit_code, 2) << args[0] << ": " << r.err;
    EXPECT_NE(r.err.find("/dev/zero: file larger than 64 MiB"), std::string::npos) << args[0] << ": " << r.err;
  }
  for (const std::string cmd : {"check", "exec"}) {
    const CliResult r = RunCli({cmd, "-"}, "/dev/zero", 120);
    EXPECT_EQ(r.exit_code, 2) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("<stdin>: file larger than 64 MiB"), std::string::npos) << cmd << ": " << r.err;
  }
}

// Behaviours nested 70 deep (the limit is 64), in the text language and in JSON.
TEST(Limits, NestingDepth) {
  CliResult r = RunCli({"check", Data("deep_nesting.mdle")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("deep_nesting.mdle:4:129: behaviours nested deeper than 64"), std::string::npos) << r.err;
  ScratchDir dir;
  std::string plan = "[{\"atom\": \"go\"}]";
  for (int i = 0; i < 70; ++i) plan = "[" + plan + "]";
  Write(dir / "deep.json", "{\"format\": \"mdle-plan/1\", \"model\": \"unicycle\", \"alphabet\": "
                           "{\"go\": {\"u\": [\"1\", \"0\"], \"T\": 1}}, \"plan\": [" + plan + "]}");
  r = RunCli({"check", dir / "deep.json"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("behaviours nested deeper than 64"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("deep.json: plan[0]"), std::string::npos) << r.err;
}

// More than 1 000 000 scaled atoms: 2^21 from 21 doubling behaviours (a 600-byte
// file), and 1 000 001 listed one by one in JSON.
TEST(Limits, NumberOfAtoms) {
  CliResult r = RunCli({"check", Data("many_atoms.mdle")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("many_atoms.mdle:22:21: more than 1000000 atoms in the plan"), std::string::npos) << r.err;
  ScratchDir dir;
  std::string items;
  items.reserve(14'000'100);
  for (int i = 0; i < 1'000'001; ++i) items += i ? ",{\"atom\":\"go\"}" : "{\"atom\":\"go\"}";
  Write(dir / "many.json", "{\"format\":\"mdle-plan/1\",\"model\":\"unicycle\",\"alphabet\":"
                           "{\"go\":{\"u\":[\"1\",\"0\"],\"T\":1}},\"plan\":[[" + items + "]]}");
  r = RunCli({"check", dir / "many.json"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("many.json: plan[0][1000000]: more than 1000000 atoms in the plan"), std::string::npos)
      << r.err;
}

// An expression longer than 100 000 characters or nested deeper than 200.
TEST(Limits, ExpressionSize) {
  CliResult r = RunCli({"check", Data("deep_expression.mdle")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("deep_expression.mdle:2:214: expression nested deeper than 200"), std::string::npos) << r.err;
  ScratchDir dir;
  std::string sum = "x";
  while (sum.size() <= 100000) sum += " + x";
  Write(dir / "long.json", "{\"format\":\"mdle-plan/1\",\"model\":\"unicycle\",\"alphabet\":"
                           "{\"go\":{\"u\":[\"" + sum + "\",\"0\"],\"T\":1}},\"plan\":[[{\"atom\":\"go\"}]]}");
  r = RunCli({"check", dir / "long.json"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("alphabet.go.u[0]"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("expression longer than 100000 characters"), std::string::npos) << r.err;
}

// A feedback atom of 1e9 s stops after 10 000 000 integration steps, naming the atom.
TEST(Limits, IntegrationStepsPerAtom) {
  const CliResult r = RunCli({"exec", Data("long_feedback.mdle")}, "", 600);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("long_feedback.mdle:2:6: atom 'f' (started at t = 0): more than 10000000 "
                       "integration steps or samples (max_steps_per_atom)"),
            std::string::npos)
      << r.err;
}

// A trace of a 1e5 s atom (1e7 samples at 0.01 s) stops at 2 000 000 samples
// and writes no trace file.
TEST(Limits, TrajectorySamples) {
  ScratchDir dir;
  Write(dir / "long.mdle", "model unicycle\natom f u = (1, 0) for 100000\nplan { f }\n");
  const CliResult r = RunCli({"exec", dir / "long.mdle", "--trace", dir / "t.csv"}, "", 300);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("more than 2000000 trajectory samples (one every 0.01 s)"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "t.csv"));
}

}  // namespace

namespace {

// mdle run stops at the case's simulated-time limit (planner.max_time): a goal
// 18 m away is not reached in 1 s; the run ends "time-limit", exit 1.
TEST(Limits, SimulatedTimeOfARun) {
  if (!mdle::cli_test::HasCommand("run")) GTEST_SKIP() << "'mdle run' is not built in yet";
  const CliResult r = RunCli({"run", Data("case_short_time.json"), "--json"}, "", 300);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.out.find("\"status\":\"time-limit\""), std::string::npos) << r.out.substr(0, 300);
}

}  // namespace
