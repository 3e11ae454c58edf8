// `mdle check`, `mdle fmt`, `mdle convert`: exit codes, output, round trips.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "automata/plan_io.h"

namespace mdle::automata {
namespace {

namespace fs = std::filesystem;

struct Outcome {
  int code = -1;
  std::string out, err;
};

std::string Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path Scratch() {
  const fs::path dir = fs::temp_directory_path() /
                       ("mdle_cli_language_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

Outcome Mdle(const std::string& args) {
  const fs::path dir = Scratch();
  const std::string out = (dir / "stdout").string(), err = (dir / "stderr").string();
  const std::string command = std::string("'") + MDLE_CLI_PATH + "' " + args + " >'" + out +
                              "' 2>'" + err + "'";
  const int status = std::system(command.c_str());
  Outcome r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = Slurp(out);
  r.err = Slurp(err);
  return r;
}

std::string Plans() { return std::string(MDLE_CASES_DIR) + "/plans"; }

std::vector<fs::path> PlanFiles() {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(Plans()))
    if (e.path().extension() == ".mdle" || e.path().extension() == ".json") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

// check reads a model file on its own and says its class; a program with a
// declared model says it too; the README's trailer lines run.
TEST(CliLanguage, CheckClassifiesModelFiles) {
  const std::string models = std::string(MDLE_CASES_DIR) + "/models";
  const Outcome t = Mdle("check '" + models + "/trailer.mdle'");
  EXPECT_EQ(t.code, 0) << t.err;
  EXPECT_EQ(t.out, models + "/trailer.mdle: ok (model trailer: 4 states, 2 controls, control-affine, driftless)\n");
  const Outcome d = Mdle("check '" + models + "/dubins.mdle' --json");
  EXPECT_EQ(d.code, 0) << d.err;
  EXPECT_NE(d.out.find(R"("format":"model","model":"dubins","class":"control-affine with drift","states":["x","y","theta"],"controls":["omega"],"parameters":{"speed":1.0})"),
            std::string::npos)
      << d.out;
  const Outcome p = Mdle("check '" + Plans() + "/trailer_align.mdle'");
  EXPECT_EQ(p.code, 0) << p.err;
  EXPECT_NE(p.out.find("ok (trailer, 3 atoms, 3 behaviours; model control-affine, driftless)"), std::string::npos)
      << p.out;
  const Outcome e = Mdle("exec '" + Plans() + "/trailer_align.mdle' --json");
  EXPECT_EQ(e.code, 0) << e.err;
  EXPECT_NE(e.out.find("\"psi\""), std::string::npos) << e.out;
  const Outcome r = Mdle("exec '" + Plans() + "/dubins_turn.mdle' --retrace");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("retrace needs a driftless control-affine model"), std::string::npos) << r.err;
}

// check prints a one-line summary and exits 0.
TEST(CliLanguage, CheckSummarises) {
  const std::string file = Plans() + "/square.mdle";
  const Outcome r = Mdle("check '" + file + "'");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, file + ": ok (unicycle, 2 atoms, 4 behaviours)\n");
  const Outcome j = Mdle("check '" + Plans() + "/parallel_parking.json' --json");
  EXPECT_EQ(j.code, 0) << j.err;
  EXPECT_NE(j.out.find(R"("ok":true,"format":"json","model":"car","class":"control-affine, driftless","atoms":2,"behaviours":3,"plan_atoms":7)"),
            std::string::npos)
      << j.out;
}

// check on a bad file exits 2 with file:line:col: message on stderr.
TEST(CliLanguage, CheckReportsTheLocation) {
  const std::string text = std::string(MDLE_TEST_DATA_DIR) + "/unknown_atom.mdle";
  Outcome r = Mdle("check '" + text + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find(text + ":5:12: unknown atom or behaviour 'fly' (known: forward)"),
            std::string::npos)
      << r.err;
  const std::string json = std::string(MDLE_TEST_DATA_DIR) + "/negative_timer.json";
  r = Mdle("check '" + json + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(json + ": alphabet.go.T: T must be a positive number of seconds"),
            std::string::npos)
      << r.err;
  r = Mdle("check '" + std::string(MDLE_TEST_DATA_DIR) + "/bad_syntax.json'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("bad_syntax.json:4:21: malformed JSON"), std::string::npos) << r.err;
  EXPECT_EQ(Mdle("check /no/such/file.mdle").code, 2);
}

// fmt is idempotent on every bundled plan, in its own form (text stays text,
// JSON stays JSON), and its text is FormatProgram's.
TEST(CliLanguage, FmtIsIdempotentOnEveryPlan) {
  const auto files = PlanFiles();
  ASSERT_GE(files.size(), 16u);
  const fs::path dir = Scratch();
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    const Outcome once = Mdle("fmt '" + f.string() + "'");
    ASSERT_EQ(once.code, 0) << once.err;
    const Program p = LoadProgram(f.string());
    EXPECT_EQ(once.out, f.extension() == ".json" ? FormatProgramJson(p) : FormatProgram(p));
    const fs::path copy = dir / ("once" + f.extension().string());
    { std::ofstream(copy, std::ios::binary) << once.out; }
    const Outcome twice = Mdle("fmt '" + copy.string() + "'");
    ASSERT_EQ(twice.code, 0) << twice.err;
    EXPECT_EQ(twice.out, once.out);
  }
}

// fmt -i rewrites the file in place, -o writes elsewhere; both print nothing.
TEST(CliLanguage, FmtInPlaceAndOutput) {
  const fs::path dir = Scratch();
  const fs::path file = dir / "messy.mdle";
  { std::ofstream(file) << "model unicycle atom go u=(1,0) for 1 plan{go go(beta=2)}"; }
  const std::string canonical = FormatProgram(LoadProgram(file.string()));
  const fs::path out = dir / "out.mdle";
  Outcome r = Mdle("fmt '" + file.string() + "' -o '" + out.string() + "'");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(Slurp(out), canonical);
  r = Mdle("fmt -i '" + file.string() + "'");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(Slurp(file), canonical);
  EXPECT_EQ(Mdle("fmt -i '" + file.string() + "' -o x.mdle").code, 2);
}

// convert goes both ways without loss on every bundled plan.
TEST(CliLanguage, ConvertRoundTrips) {
  const fs::path dir = Scratch();
  for (const auto& f : PlanFiles()) {
    SCOPED_TRACE(f.string());
    const Program p = LoadProgram(f.string());
    const fs::path json = dir / "a.json", text = dir / "b.mdle";
    Outcome r = Mdle("convert '" + f.string() + "' --to json -o '" + json.string() + "'");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(Slurp(json), FormatProgramJson(p));
    r = Mdle("convert '" + json.string() + "' --to mdle -o '" + text.string() + "'");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(Slurp(text), FormatProgram(p));
    EXPECT_EQ(ProgramToJson(LoadProgram(text.string())), ProgramToJson(p));
    r = Mdle("convert '" + text.string() + "' --to mdle");
    EXPECT_EQ(r.out, FormatProgram(p));
  }
}

// Bad usage exits 2, and a bad input leaves no output file behind.
TEST(CliLanguage, BadUsageAndNoPartialOutput) {
  const std::string square = Plans() + "/square.mdle";
  EXPECT_EQ(Mdle("convert '" + square + "'").code, 2);
  EXPECT_EQ(Mdle("convert '" + square + "' --to yaml").code, 2);
  EXPECT_EQ(Mdle("check").code, 2);
  const fs::path out = Scratch() / "never.json";
  fs::remove(out);
  const Outcome r = Mdle("convert '" + std::string(MDLE_TEST_DATA_DIR) + "/unknown_atom.mdle' --to json -o '" +
                     out.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(fs::exists(out));
}

// Each verb's --help shows an example.
TEST(CliLanguage, HelpHasExamples) {
  for (const char* verb : {"check", "fmt", "convert"}) {
    const Outcome r = Mdle(std::string(verb) + " --help");
    EXPECT_EQ(r.code, 0);
    EXPECT_NE(r.out.find(std::string("Example:\n  mdle ") + verb), std::string::npos) << r.out;
  }
}

}  // namespace
}  // namespace mdle::automata
