// `mdle exec` end to end: runs the built binary (MDLE_CLI_PATH) on plans
// written by the test, checks the JSON fields, files and exit codes.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>
#include <random>
#include <string>

namespace {

namespace fs = std::filesystem;

struct Outcome {
  int code = -1;
  std::string out, err;
};

fs::path Dir() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("mdle_cli_exec_test_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

// Removes the scratch directory after the run.
class ScratchCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(Dir(), ec);
  }
};
const auto* const kCleanup = ::testing::AddGlobalTestEnvironment(new ScratchCleanup);

std::string Write(const std::string& name, const std::string& text) {
  const fs::path p = Dir() / name;
  std::ofstream(p) << text;
  return p.string();
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Outcome Mdle(const std::string& args) {
  const std::string err = (Dir() / "stderr.txt").string();
  const std::string cmd = std::string(MDLE_CLI_PATH) + " " + args + " 2>" + err;
  Outcome r;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (pipe == nullptr) return r;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) r.out.append(buf, n);
  const int status = ::pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = Slurp(err);
  return r;
}

// go at 0.5 until x > 1 (2 s), turn for 0.5 s, then go again (skipped: x > 1 holds).
const char* kPlan = R"json({
  "format": "mdle-plan/1", "model": "unicycle", "start": [0, 0, 0], "lambda": 0.2,
  "alphabet": {
    "go": {"u": ["0.5", "0"], "interrupt": "x > 1", "T": 10},
    "turn": {"u": ["0", "1"], "interrupt": null, "T": 1}
  },
  "plan": [[{"atom": "go", "alpha": 1, "beta": 1}, {"atom": "turn", "alpha": 1, "beta": 0.5}],
           [{"atom": "go", "alpha": 1, "beta": 1}]]
})json";

// --json prints the executed atoms, |pi|, T(pi) and Pi with the located interrupt time.
TEST(CliExec, JsonFigures) {
  const std::string plan = Write("plan.json", kPlan);
  const Outcome r = Mdle("exec " + plan + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["final"]["x"].get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(j["final"]["y"].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(j["final"]["theta"].get<double>(), 0.5, 1e-12);
  ASSERT_EQ(j["executed"].size(), 2u);
  EXPECT_EQ(j["executed"][0]["atom"], "go");
  EXPECT_EQ(j["executed"][0]["behaviour"], 0);
  EXPECT_EQ(j["executed"][0]["ended_by"], "interrupt");
  EXPECT_NEAR(j["executed"][0]["duration"].get<double>(), 2.0, 1e-9);
  EXPECT_EQ(j["executed"][1]["ended_by"], "timer");
  EXPECT_DOUBLE_EQ(j["executed"][1]["beta"].get<double>(), 0.5);
  EXPECT_EQ(j["skipped"], 1);
  EXPECT_EQ(j["length"], 2);
  EXPECT_NEAR(j["duration"].get<double>(), 2.5, 1e-9);
  EXPECT_NEAR(j["performance"].get<double>(), 2.5 + 0.2 * 2, 1e-9);
  // The keys, in the documented order.
  std::vector<std::string> keys;
  const auto ordered = nlohmann::ordered_json::parse(r.out);
  for (auto it = ordered.begin(); it != ordered.end(); ++it) keys.push_back(it.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"final", "executed", "skipped", "length", "duration", "performance"}));
}

// --retrace reports the state after the retrace (back at the start) and after the plan.
TEST(CliExec, RetraceReturnsToStart) {
  const std::string plan = Write("plan_retrace.json", kPlan);
  const Outcome r = Mdle("exec " + plan + " --retrace --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* s : {"x", "y", "theta"}) EXPECT_NEAR(j["final"][s].get<double>(), 0.0, 1e-9) << s;
  EXPECT_NEAR(j["plan_final"]["x"].get<double>(), 1.0, 1e-9);
  EXPECT_EQ(j["retrace"]["length"], 2);
  EXPECT_NEAR(j["retrace"]["duration"].get<double>(), 2.5, 1e-9);
  EXPECT_EQ(j["retrace"]["executed"][0]["atom"], "turn");
  EXPECT_DOUBLE_EQ(j["retrace"]["executed"][0]["alpha"].get<double>(), -1.0);
}

// The retrace replays the recorded controls: open-loop, state feedback and
// (with no world, every sensor at +infinity) sensor feedback return to the
// start with no warning; in a world, a sensor-feedback retrace that misses by
// more than 1e-9 m says so.
TEST(CliExec, RetraceReplaysRecordedControls) {
  // The retrace's JSON and stderr for a program of these atoms and plan.
  auto retrace = [](const std::string& name, const std::string& start, const std::string& atoms,
                    const std::string& plan, const std::string& extra) {
    const std::string path = Write(name, "model unicycle\nstart " + start + "\n" + atoms + "plan {\n" + plan + "}\n");
    const Outcome r = Mdle("exec " + path + " --retrace --json" + extra);
    EXPECT_EQ(r.code, 0) << r.err;
    return std::make_pair(nlohmann::json::parse(r.out)["retrace"], r.err);
  };
  const auto [blind, blind_err] = retrace("plan_sensing.mdle", "(x = 0, y = 0, theta = 0)",
                                          "atom cruise u = (v = min(1, ofd), omega = 0) for 2\n", "  cruise\n", "");
  EXPECT_TRUE(blind["exact"].get<bool>());
  EXPECT_NEAR(blind["miss"].get<double>(), 0.0, 1e-12);
  const auto [feedback, feedback_err] = retrace(
      "plan_feedback.mdle", "(x = 0, y = 0, theta = 0)",
      "atom slow u = (v = 0.2 + 0.8 * min(1, max(0, 6 - x)), omega = 0) until x >= 7 for 20\n"
      "atom go u = (v = 1, omega = 0) for 5\n",
      "  slow\n  go\n", "");
  EXPECT_TRUE(feedback["exact"].get<bool>());
  EXPECT_NEAR(feedback["miss"].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(feedback["final"]["x"].get<double>(), 0.0, 1e-9);
  EXPECT_EQ(feedback_err.find("warning"), std::string::npos) << feedback_err;
  // The bundled sensor plan in the paper's figure-6 world, from its start:
  // it ended 4.3 m from the start before the recorded replay.
  std::ifstream in(std::string(MDLE_CASES_DIR) + "/plans/sensor_interrupts.mdle");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const std::string from = "start (x = 0, y = 0, theta = 0)";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), "start (x = 1, y = 5, theta = 0)");
  const Outcome r = Mdle("exec " + Write("plan_world.mdle", text) + " --retrace --json --case " +
                         std::string(MDLE_CASES_DIR) + "/paper_fig6.json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto world = nlohmann::json::parse(r.out)["retrace"];
  // Each recorded forward step is inverted (an interrupt inside a step
  // re-takes that step to the hit), so the retrace lands on the start to
  // rounding: it was 2.7e-7 m while the steps were integrated backwards.
  EXPECT_LT(world["miss"].get<double>(), 1e-9);
  EXPECT_TRUE(world["exact"].get<bool>());
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
}

// The same from 10 random starts in the figure-6 world: every sensor-feedback
// retrace returns within 1e-9 m, checked against the start the test wrote.
TEST(CliExec, SensorRetraceReturnsFromRandomStarts) {
  std::ifstream in(std::string(MDLE_CASES_DIR) + "/plans/sensor_interrupts.mdle");
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  const std::string from = "start (x = 0, y = 0, theta = 0)";
  ASSERT_NE(text.find(from), std::string::npos);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> X(0.5, 4.5), Y(0.5, 9.5), T(-3.1, 3.1);
  double worst = 0;
  for (int k = 0; k < 10; ++k) {
    const double x0 = X(rng), y0 = Y(rng), th = T(rng);
    std::string plan = text;
    char start[160];
    std::snprintf(start, sizeof start, "start (x = %.17g, y = %.17g, theta = %.17g)", x0, y0, th);
    plan.replace(plan.find(from), from.size(), start);
    const Outcome r = Mdle("exec " + Write("plan_random_start.mdle", plan) + " --retrace --json --case " +
                           std::string(MDLE_CASES_DIR) + "/paper_fig6.json");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto back = nlohmann::json::parse(r.out)["retrace"]["final"];
    const double miss = std::hypot(back["x"].get<double>() - x0, back["y"].get<double>() - y0);
    worst = std::max(worst, miss);
  }
  EXPECT_LT(worst, 1e-9);
}

// --trace writes t,<state names>,atom every 0.01 s and at both ends of each atom; --svg a picture.
TEST(CliExec, TraceAndSvgFiles) {
  const std::string plan = Write("plan_trace.json", kPlan);
  const fs::path csv = Dir() / "trace.csv", svg = Dir() / "trace.svg";
  const Outcome r = Mdle("exec " + plan + " --trace " + csv.string() + " --svg " + svg.string());
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "t,x,y,theta,atom");
  std::vector<double> times;
  std::string last;
  int go_rows = 0;
  while (std::getline(in, line)) {
    times.push_back(std::stod(line.substr(0, line.find(','))));
    if (line.ends_with(",go")) ++go_rows;
    last = line;
  }
  // 2.5 s at 0.01 s: 249 grid rows strictly inside plus 2 rows per atom (+-1 at the switch).
  EXPECT_GE(times.size(), 251u);
  EXPECT_LE(times.size(), 254u);
  for (std::size_t i = 1; i < times.size(); ++i) EXPECT_LE(times[i - 1], times[i] + 1e-12);
  EXPECT_NEAR(times.front(), 0.0, 1e-15);
  EXPECT_NEAR(times.back(), 2.5, 1e-9);
  EXPECT_TRUE(last.ends_with(",turn")) << last;
  EXPECT_GE(go_rows, 201);
  // Row at t = 1: x = 0.5.
  const std::string text = Slurp(csv);
  EXPECT_NE(text.find("\n1,0.5,0,0,go\n"), std::string::npos);
  EXPECT_NE(Slurp(svg).find("<svg"), std::string::npos);
  EXPECT_NE(Slurp(svg).find("<polyline"), std::string::npos);
}

// The plain-text run is a readable table with |pi|, T(pi) and Pi.
TEST(CliExec, TextTable) {
  const std::string plan = Write("plan_text.json", kPlan);
  const Outcome r = Mdle("exec " + plan);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("ended by"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("skipped"), std::string::npos);
  EXPECT_NE(r.out.find("|pi| = 2 atoms (1 skipped)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Pi = T + lambda |pi| = 2.9"), std::string::npos) << r.out;
}

// Bad input exits 2 with the location, and writes no output file.
TEST(CliExec, BadInputExitsTwo) {
  const fs::path csv = Dir() / "never.csv";
  Outcome r = Mdle("exec " + (Dir() / "missing.json").string() + " --trace " + csv.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(fs::exists(csv));
  r = Mdle("exec " + Write("broken.json", "{\"format\": \"mdle-plan/1\",\n  \"model\": }") + " --json");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("broken.json:2:"), std::string::npos) << r.err;
  std::string bad = kPlan;
  bad.replace(bad.find("\"beta\": 0.5"), 11, "\"beta\": -1");
  r = Mdle("exec " + Write("negative_beta.json", bad) + " --trace " + csv.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("beta"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(csv));
  r = Mdle("exec " + Write("plan_ok.json", kPlan) + " --case " + (Dir() / "nocase.json").string());
  EXPECT_EQ(r.code, 2);
  r = Mdle("exec");
  EXPECT_EQ(r.code, 2);
}

// An atom that blows up is an error naming it (exit 2), not a hang.
TEST(CliExec, BlowUpNamesTheAtom) {
  const std::string plan = Write("blowup.json", R"json({
    "format": "mdle-plan/1", "model": "unicycle", "start": [0, 0, 0],
    "alphabet": {"runaway": {"u": ["1 / (1 - x)", "0"], "interrupt": null, "T": 3}},
    "plan": [[{"atom": "runaway", "alpha": 1, "beta": 1}]]})json");
  const Outcome r = Mdle("exec " + plan + " --json");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("runaway"), std::string::npos) << r.err;
}

// --case senses in the case's world: the front fan sees the wall at x = 10.
TEST(CliExec, CaseSensesTheWorld) {
  const std::string world = Write("box.json", R"json({"format": "mdle-case/1",
    "world": {"bounds": [0, 0, 10, 4], "obstacles": []},
    "start": {"x": 1, "y": 2, "theta": 0}, "goal": {"x": 9, "y": 2}})json");
  const std::string plan = Write("approach.json", R"json({
    "format": "mdle-plan/1", "model": "unicycle", "start": [1, 2, 0],
    "alphabet": {"approach": {"u": ["1", "0"], "interrupt": "eye < 0.5", "T": 20}},
    "plan": [[{"atom": "approach", "alpha": 0.5, "beta": 1}]]})json");
  const Outcome r = Mdle("exec " + plan + " --case " + world + " --json");
  if (r.code == 2 && r.err.find("geometry library") != std::string::npos) GTEST_SKIP() << r.err;
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["final"]["x"].get<double>(), 9.5, 1e-6);
  EXPECT_NEAR(j["executed"][0]["duration"].get<double>(), 8.5 / 0.5, 1e-5);
  EXPECT_EQ(j["executed"][0]["ended_by"], "interrupt");
  // Without the case the sensors read +infinity and the timer ends the atom.
  const auto k = nlohmann::json::parse(Mdle("exec " + plan + " --json").out);
  EXPECT_EQ(k["executed"][0]["ended_by"], "timer");
}

}  // namespace
