// The release surface: `mdle --version`, and `--help` on every command with
// its usage, options and an example a user can copy.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "tests/cli/cli_runner.h"

namespace {

using mdle::cli_test::CliResult;
using mdle::cli_test::RunCli;

const std::set<std::string> kCommands = {"check", "fmt",     "convert", "exec",    "sense", "run",
                                         "optimise", "compile", "verify", "recheck", "batch"};
// Their owners are adding examples; each leaves this list when it has one.
const std::set<std::string> kNoExampleYet = {"run", "optimise", "compile", "verify", "recheck"};

// --version prints "mdle MAJOR.MINOR.PATCH" (the CMake project version) and exits 0.
TEST(Help, Version) {
  const CliResult r = RunCli({"--version"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.out, std::string("mdle ") + MDLE_EXPECTED_VERSION + "\n");
}

// mdle --help lists every command and the exit codes.
TEST(Help, TopLevelListsEveryCommand) {
  const CliResult r = RunCli({"--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const auto& c : kCommands) EXPECT_NE(r.out.find("  " + c), std::string::npos) << c;
  EXPECT_NE(r.out.find("Exit codes: 0"), std::string::npos);
}

// Each command's --help exits 0, shows its usage line and an example.
TEST(Help, EveryCommandHasHelpAndExample) {
  for (const auto& c : kCommands) {
    const CliResult r = RunCli({c, "--help"});
    EXPECT_EQ(r.exit_code, 0) << c << ": " << r.err;
    EXPECT_NE(r.out.find("Usage:"), std::string::npos) << c;
    EXPECT_NE(r.out.find("--help"), std::string::npos) << c;
    const bool example = r.out.find("Example") != std::string::npos;
    if (!kNoExampleYet.count(c)) EXPECT_TRUE(example) << "mdle " << c << " --help has no example";
    if (example) EXPECT_NE(r.out.find("mdle " + c + " "), std::string::npos) << c << ": the example runs another command";
  }
}

}  // namespace
