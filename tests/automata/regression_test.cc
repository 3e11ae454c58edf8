// Regressions found by hardening (fuzzing, hostile inputs): each test names
// the input that once hung, ate memory or gave a wrong message.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "automata/error.h"
#include "automata/executor.h"
#include "automata/input_file.h"
#include "automata/plan_io.h"

namespace mdle::automata {
namespace {

std::string MessageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

std::filesystem::path ScratchFile(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / (name + std::to_string(::getpid()));
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// A directory given as an input file is named as such (it once read as "larger than 256 MiB").
TEST(Regression, DirectoryIsNotAFile) {
  const std::string dir = std::filesystem::temp_directory_path().string();
  EXPECT_EQ(MessageOf([&] { (void)ReadInputFile(dir); }), dir + ": is a directory, not a file");
  EXPECT_EQ(MessageOf([&] { (void)LoadProgram(dir); }), dir + ": is a directory, not a file");
}

// An endless stream (/dev/zero) stops at the size limit instead of filling memory.
TEST(Regression, EndlessStreamStopsAtTheLimit) {
  EXPECT_EQ(MessageOf([] { (void)ReadInputFile("/dev/zero", 1 << 20); }),
            "/dev/zero: file larger than 1 MiB (the input size limit)");
  std::istringstream in(std::string(5000, 'x'));
  EXPECT_EQ(MessageOf([&] { (void)ReadInputStream(in, "<stdin>", 4096); }),
            "<stdin>: file larger than 4096 bytes (the input size limit)");
}

// A file of exactly the limit is read whole; one byte more is refused before reading.
TEST(Regression, LimitIsInclusive) {
  const auto path = ScratchFile("mdle_limit_", std::string(1000, 'a'));
  EXPECT_EQ(ReadInputFile(path.string(), 1000).size(), 1000u);
  EXPECT_EQ(MessageOf([&] { (void)ReadInputFile(path.string(), 999); }),
            path.string() + ": file larger than 999 bytes (the input size limit)");
  EXPECT_EQ(kMaxInputBytes, std::size_t{64} << 20);
  std::filesystem::remove(path);
}

// Many atoms, each under max_steps_per_atom, end with a clear error once the
// whole run passes 10 x max_steps_per_atom (it once ran for hours).
TEST(Regression, RunWideStepBudget) {
  // u = 0 with an interrupt that never fires: checked every 0.1 s, 500 checks per atom.
  std::string text =
      "model unicycle\natom wait u = (v = 0, omega = 0) until x > 1 for 50\n"
      "behaviour b { wait wait wait wait wait }\nplan {\n";
  for (int i = 0; i < 5; ++i) text += "  b\n";
  text += "}\n";
  const Program p = ParseProgramText(text, "wait.mdle");
  ExecuteOptions options;
  options.max_steps_per_atom = 600;
  const std::string msg = MessageOf([&] { (void)Execute(p, options); });
  // 12 atoms x 500 checks = 6000 pass; the 13th atom (started at t = 600) crosses 6000.
  EXPECT_EQ(msg, "wait.mdle:2:6: atom 'wait' (started at t = 600): more than 6000 integration steps "
                 "or samples in the whole run (10 x max_steps_per_atom)");
  options.max_steps_per_atom = 499;  // each atom needs 500: one more than allowed
  EXPECT_NE(MessageOf([&] { (void)Execute(p, options); }).find("(max_steps_per_atom)"), std::string::npos);
  options.max_steps_per_atom = 10000;  // 25 x 500 = 12500 < 100000: runs through
  EXPECT_DOUBLE_EQ(Execute(p, options).duration, 25 * 50.0);
}

// Sampling a long run densely stops at 2 000 000 samples instead of taking
// gigabytes (one 1e5 s atom sampled every 0.01 s once took 1.2 GB).
TEST(Regression, TrajectorySampleCap) {
  const Program p = ParseProgramText("model unicycle\natom f u = (1, 0) for 100000\nplan { f }\n", "f.mdle");
  ExecuteOptions options;
  options.sample_dt = 0.01;
  EXPECT_EQ(MessageOf([&] { (void)Execute(p, options); }),
            "f.mdle:2:6: atom 'f' (started at t = 0): more than 2000000 trajectory samples (one every 0.01 s)");
  options.sample_dt = 0.1;  // 1e6 samples: under the cap
  EXPECT_EQ(Execute(p, options).trajectory.size(), 1000001u);
}

}  // namespace
}  // namespace mdle::automata

namespace mdle::automata {
namespace {

// Names are at most 200 characters in both forms: the text once took a longer
// one that its own JSON conversion then refused (convert was not lossless).
TEST(Regression, NameLengthSameInTextAndJson) {
  const std::string ok(200, 'a'), long_name(201, 'a');
  const Program p = ParseProgramText("model unicycle\natom " + ok + " u = (1, 0) for 1\nplan { " + ok + " }\n", "ok.mdle");
  const Program q = ProgramFromJson(ProgramToJson(p), "ok.json");
  EXPECT_EQ(q.alphabet[0].name, ok);
  EXPECT_EQ(MessageOf([&] {
              (void)ParseProgramText("model unicycle\natom " + long_name + " u = (1, 0) for 1\nplan { f }\n", "long.mdle");
            }),
            "long.mdle:2:6: a name is at most 200 characters, this one has 201");
}

}  // namespace
}  // namespace mdle::automata
