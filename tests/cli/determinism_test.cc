// Determinism: the same input (and seed) gives byte-identical JSON, plans and
// certificates, run after run. Commands not built in yet are skipped.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/cli/cli_runner.h"

namespace {

using mdle::cli_test::CliResult;
using mdle::cli_test::ReadAll;
using mdle::cli_test::RunCli;
using mdle::cli_test::ScratchDir;

std::string Data(const std::string& name) { return std::string(MDLE_TEST_DATA_DIR) + "/" + name; }
std::string Case(const std::string& name) { return std::string(MDLE_CASES_DIR) + "/" + name; }

#define REQUIRE_COMMAND(cmd) \
  if (!mdle::cli_test::HasCommand(cmd)) GTEST_SKIP() << "'mdle " cmd "' is not built in yet"

// Runs the command twice; both runs must agree on exit code and stdout.
std::string Twice(const std::vector<std::string>& args) {
  const CliResult a = RunCli(args), b = RunCli(args);
  EXPECT_EQ(a.exit_code, b.exit_code) << a.err << b.err;
  EXPECT_EQ(a.out, b.out) << "stdout differs between two runs of " << args[0];
  EXPECT_FALSE(a.out.empty()) << args[0] << ": " << a.err;
  return a.out;
}

// Wall-clock fields are the one thing allowed to differ.
void DropWallTime(nlohmann::ordered_json* j) {
  if (j->is_object()) {
    j->erase("wall_ms");
    j->erase("planner_ms");
    for (auto& [k, v] : j->items()) DropWallTime(&v);
  } else if (j->is_array()) {
    for (auto& v : *j) DropWallTime(&v);
  }
}

// report.md without its "wall ms" table column.
std::string WithoutWallColumn(const std::string& md) {
  std::istringstream in(md);
  std::string line, out;
  int column = -1;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '|') {
      std::vector<std::string> cells;
      std::stringstream ss(line.substr(1));
      std::string cell;
      while (std::getline(ss, cell, '|')) cells.push_back(cell);
      for (std::size_t i = 0; i < cells.size(); ++i)
        if (cells[i].find("wall") != std::string::npos) column = static_cast<int>(i);
      if (column >= 0 && column < static_cast<int>(cells.size())) cells.erase(cells.begin() + column);
      line = "|";
      for (const auto& c : cells) line += c + "|";
    }
    out += line + "\n";
  }
  return out;
}

// mdle exec --json of every bundled plan, and with a world's sensors.
TEST(Determinism, ExecJson) {
  for (const auto& entry : std::filesystem::directory_iterator(Case("plans"))) {
    const std::string out = Twice({"exec", entry.path().string(), "--json"});
    EXPECT_NE(out.find("\"performance\""), std::string::npos) << entry.path();
  }
  Twice({"exec", Case("plans/sensor_interrupts.mdle"), "--case", Case("worlds/corridor.json"), "--json"});
  ScratchDir dir;
  for (int k = 0; k < 2; ++k)
    ASSERT_EQ(RunCli({"exec", Case("plans/square.mdle"), "--retrace", "--trace", dir / ("t" + std::to_string(k))})
                  .exit_code, 0);
  EXPECT_EQ(ReadAll(dir / "t0"), ReadAll(dir / "t1"));
}

// mdle check/fmt/convert: the canonical forms are the same every time.
TEST(Determinism, LanguageOutputs) {
  for (const std::string plan : {"plans/nested.mdle", "plans/parallel_parking.json"}) {
    Twice({"fmt", Case(plan)});
    Twice({"convert", Case(plan), "--to", "json"});
    Twice({"convert", Case(plan), "--to", "mdle"});
  }
}

// mdle run CASE --json, with seeded sensor noise: identical but for wall_ms and planner_ms.
TEST(Determinism, RunJson) {
  REQUIRE_COMMAND("run");
  for (const std::string c : {Data("case_noisy.json"), Case("worlds/circle.json")}) {
    const CliResult a = RunCli({"run", c, "--json", "--runs", "2"}), b = RunCli({"run", c, "--json", "--runs", "2"});
    ASSERT_EQ(a.exit_code, b.exit_code) << a.err;
    ASSERT_LE(a.exit_code, 1) << a.err;
    auto ja = nlohmann::ordered_json::parse(a.out), jb = nlohmann::ordered_json::parse(b.out);
    ASSERT_TRUE(ja.contains("runs")) << a.out.substr(0, 200);
    DropWallTime(&ja);
    DropWallTime(&jb);
    EXPECT_EQ(ja.dump(), jb.dump()) << c;
  }
}

// mdle run --out: plan.json, plan.mdle, disks.json, certificate.json,
// trajectory.csv and world.svg byte for byte; report.md but for wall time.
TEST(Determinism, RunOutFiles) {
  REQUIRE_COMMAND("run");
  ScratchDir dir;
  const std::string c = Data("case_noisy.json");
  const CliResult a = RunCli({"run", c, "--out", dir / "a"}), b = RunCli({"run", c, "--out", dir / "b"});
  ASSERT_EQ(a.exit_code, b.exit_code) << a.err;
  ASSERT_LE(a.exit_code, 1) << a.err;
  for (const std::string f :
       {"plan.json", "plan.mdle", "disks.json", "certificate.json", "trajectory.csv", "world.svg"}) {
    const auto pa = std::filesystem::path(dir / "a") / f, pb = std::filesystem::path(dir / "b") / f;
    ASSERT_TRUE(std::filesystem::exists(pa)) << f << " not written";
    EXPECT_EQ(ReadAll(pa), ReadAll(pb)) << f << " differs";
  }
  const std::string ra = ReadAll(std::filesystem::path(dir / "a") / "report.md");
  ASSERT_FALSE(ra.empty());
  EXPECT_EQ(WithoutWallColumn(ra), WithoutWallColumn(ReadAll(std::filesystem::path(dir / "b") / "report.md")));
}

// mdle verify -o: the same certificate, twice, for executed and any timing;
// the --json report too.
TEST(Determinism, VerifyCertificate) {
  REQUIRE_COMMAND("verify");
  ScratchDir dir;
  for (const std::string timing : {"executed", "any"}) {
    for (const std::string k : {"0", "1"}) {
      const CliResult r = RunCli({"verify", Data("good.mdle"), "--disks", Data("disks_good.json"), "--timing", timing,
                                  "--initial-box", "0.01,0.01,0.01", "-o", dir / (timing + k)});
      ASSERT_LE(r.exit_code, 3) << r.err;
      ASSERT_NE(r.exit_code, 2) << r.err;
    }
    const std::string cert = ReadAll(dir / (timing + "0"));
    EXPECT_NE(cert.find("mdle-cert/2"), std::string::npos);
    EXPECT_EQ(cert, ReadAll(dir / (timing + "1"))) << timing;
  }
  Twice({"verify", Data("good.mdle"), "--disks", Data("disks_good.json"), "--json"});
  Twice({"recheck", dir / "executed0", "--json"});
}

// mdle compile: the same automaton in JSON and in SpaceEx XML.
TEST(Determinism, Compile) {
  REQUIRE_COMMAND("compile");
  for (const std::string plan : {"plans/nested.mdle", "plans/sensor_interrupts.json"}) {
    const std::string json = Twice({"compile", Case(plan), "--to", "json"});
    EXPECT_NE(json.find("mdle-automaton/1"), std::string::npos);
    Twice({"compile", Case(plan), "--to", "spaceex", "--disks", Data("disks_good.json")});
  }
}

// mdle optimise -o: the same optimised plan twice.
TEST(Determinism, Optimise) {
  REQUIRE_COMMAND("optimise");
  ScratchDir dir;
  for (const std::string k : {"0", "1"}) {
    const CliResult r = RunCli({"optimise", Data("good.mdle"), "--target", "1.5,0.5", "--tolerance", "1e-3",
                                "-o", dir / (k + ".mdle")});
    ASSERT_NE(r.exit_code, 2) << r.err;
  }
  EXPECT_EQ(ReadAll(dir / "0.mdle"), ReadAll(dir / "1.mdle"));
}

}  // namespace
