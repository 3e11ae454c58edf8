// The .mdle text language: what it reads, its canonical form, its errors.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "automata/plan_io.h"

namespace mdle::automata {
namespace {

Program Parse(const std::string& text) { return ParseProgramText(text, "f.mdle"); }

std::string ErrorOf(const std::string& text) {
  try {
    Parse(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

const char* kParking = R"(# parallel parking
model car(wheelbase = 0.5)
start (0, 0, 0, 0)
lambda 0.1
u_max (1, 0.6)
atom forward  u = (1, 0)          for 2
atom approach u = (0.5, 0) until eye < 0.3 for 10   // a sensor interrupt
atom steer    u = (steer = -2 * (theta - 0.5), v = 1) for 3
behaviour park until ofd < 0.2 for 20 {
   forward(alpha = 1, beta = 1.5)
   { approach  steer(-1) } until x > 2 &&   # a condition over two lines
                                 y < 1 for 5
   wiggle
}
behaviour wiggle { forward(2) forward(-1, 0.5) }
plan until t > 100 { park  park  forward(beta = 2) }
)";

// Everything the text says lands in the program: model parameters, start,
// lambda, u_max, atoms with controls (positional or named in any order),
// interrupts and timers, named and inline nested behaviours, scalings.
TEST(Language, ReadsAProgram) {
  const Program p = Parse(kParking);
  EXPECT_EQ(p.model->name(), "car");
  EXPECT_EQ(p.start, (std::vector<double>{0, 0, 0, 0}));
  EXPECT_EQ(p.lambda, 0.1);
  EXPECT_EQ(p.u_max, (std::vector<double>{1, 0.6}));
  ASSERT_EQ(p.alphabet.size(), 3);
  EXPECT_EQ(p.alphabet[1].name, "approach");
  EXPECT_EQ(p.alphabet[1].interrupt->ToString(), "eye < 0.3");
  EXPECT_EQ(p.alphabet[1].T, 10.0);
  EXPECT_EQ(p.alphabet[2].u[0].ToString(), "1");
  EXPECT_EQ(p.alphabet[2].u[1].ToString(), "-2 * (theta - 0.5)");
  EXPECT_EQ(p.alphabet[2].where.line, 8);
  EXPECT_EQ(p.alphabet[2].where.column, 6);

  ASSERT_EQ(p.plan.behaviours.size(), 3u);
  EXPECT_EQ(p.plan.interrupt->ToString(), "t > 100");
  EXPECT_FALSE(p.plan.T.has_value());
  const Behaviour& park = p.plan.behaviours[0];
  EXPECT_EQ(park.name, "park");
  EXPECT_EQ(park.interrupt->ToString(), "ofd < 0.2");
  EXPECT_EQ(*park.T, 20.0);
  ASSERT_EQ(park.items.size(), 3u);
  EXPECT_EQ(park.items[0].atom.beta, 1.5);
  const Behaviour& inner = *park.items[1].behaviour;
  EXPECT_EQ(inner.interrupt->ToString(), "x > 2 && y < 1");
  EXPECT_EQ(*inner.T, 5.0);
  EXPECT_EQ(inner.items[1].atom.alpha, -1.0);
  const Behaviour& wiggle = *park.items[2].behaviour;
  EXPECT_EQ(wiggle.name, "wiggle");
  EXPECT_EQ(wiggle.items[0].atom.alpha, 2.0);
  EXPECT_EQ(wiggle.items[1].atom.alpha, -1.0);
  EXPECT_EQ(wiggle.items[1].atom.beta, 0.5);
  EXPECT_EQ(p.plan.behaviours[1].name, "park");
  // A lone atom in the plan is a behaviour of one atom.
  EXPECT_EQ(p.plan.behaviours[2].items.size(), 1u);
  EXPECT_EQ(p.plan.behaviours[2].items[0].atom.beta, 2.0);
  EXPECT_EQ(CountAtoms(p.plan), 2 * 5 + 1);
}

// Numbers may be constant expressions; modifiers come in either order.
TEST(Language, ConstantExpressionsAndModifierOrder) {
  const Program p = Parse(
      "model unicycle\nstart (x = 1, theta = pi / 2, y = -2)\nlambda = 2 * 0.05\n"
      "atom turn u = (0, 1) for pi / 2 until theta > 3\nplan { turn(alpha = -1 / 2) }\n");
  EXPECT_EQ(p.start, (std::vector<double>{1, -2, 3.141592653589793 / 2}));
  EXPECT_EQ(p.lambda, 0.1);
  EXPECT_EQ(p.alphabet[0].T, 1.5707963267948966);
  EXPECT_EQ(p.alphabet[0].interrupt->ToString(), "theta > 3");
  EXPECT_EQ(p.plan.behaviours[0].items[0].atom.alpha, -0.5);
}

// The canonical text, exactly: named controls and states, aligned atom
// names, named behaviours defined once before use, one plan entry a line.
TEST(Language, CanonicalText) {
  EXPECT_EQ(FormatProgram(Parse(kParking)),
            R"(model car(wheelbase = 0.5)
start (x = 0, y = 0, theta = 0, phi = 0)
lambda 0.1
u_max (v = 1, steer = 0.6)

atom forward  u = (v = 1, steer = 0) for 2
atom approach u = (v = 0.5, steer = 0) until eye < 0.3 for 10
atom steer    u = (v = 1, steer = -2 * (theta - 0.5)) for 3

behaviour wiggle {
  forward(alpha = 2)
  forward(alpha = -1, beta = 0.5)
}

behaviour park until ofd < 0.2 for 20 {
  forward(beta = 1.5)
  { approach steer(alpha = -1) } until x > 2 && y < 1 for 5
  wiggle
}

plan until t > 100 {
  park
  park
  forward(beta = 2)
}
)");
}

// fmt is idempotent and text -> JSON -> text is the identity on canonical text.
TEST(Language, FormatIsIdempotent) {
  const std::string once = FormatProgram(Parse(kParking));
  EXPECT_EQ(FormatProgram(Parse(once)), once);
  EXPECT_EQ(FormatProgram(ParseProgramJson(FormatProgramJson(Parse(once)), "j")), once);
  EXPECT_EQ(ProgramToJson(Parse(once)), ProgramToJson(Parse(kParking)));
}

// Deep inline nesting prints one entry a line; short blocks stay on one line.
TEST(Language, LongBlocksBreakOverLines) {
  const std::string text = FormatProgram(
      Parse("model unicycle\natom a u = (1, 0) for 1\n"
            "plan { { a { a a } until x > 1 } for 3 { a a } }\n"));
  EXPECT_EQ(text.substr(text.find("plan")),
            "plan {\n  {\n    a\n    { a a } until x > 1\n  } for 3\n  { a a }\n}\n");
}

// The JSON of a text program: named behaviours carry "name"; the plan-level
// interrupt gives the object form.
TEST(Language, JsonMapping) {
  const Program p = Parse(
      "model unicycle\natom go u = (1, 0) until x > 2 for 10\n"
      "behaviour twice for 3 { go go(beta = 0.5) }\nplan for 9 { twice go }\n");
  EXPECT_EQ(ProgramToJson(p).dump(),
            R"({"format":"mdle-plan/1","model":"unicycle","start":[0,0,0],"lambda":0.1,)"
            R"("alphabet":{"go":{"u":["1","0"],"interrupt":"x > 2","T":10}},)"
            R"("plan":{"items":[{"name":"twice","items":[{"atom":"go"},{"atom":"go","beta":0.5}],"T":3},)"
            R"([{"atom":"go"}]],"T":9}})");
}

struct BadText {
  std::string text;
  std::string error;  // exact what()
};

// Each error points at the offending token with file:line:column.
TEST(Language, ErrorsPointAtTheToken) {
  const std::string head = "model unicycle\natom go u = (1, 0) for 1\n";
  const std::vector<BadText> cases = {
      {"", "f.mdle:1:1: empty program: expected 'model NAME' (e.g. 'model unicycle')"},
      {"# hi\n  atom go u = (1, 0) for 1\n",
       "f.mdle:2:3: a program starts with 'model NAME' (e.g. 'model unicycle' or 'model "
       "car(wheelbase = 0.5)')"},
      {"model bicycle\n", "f.mdle:1:7: unknown model 'bicycle' (built in: unicycle, car; declare one with 'model bicycle { ... }' or import it with 'model bicycle from \"FILE.mdle\"')"},
      {"model car(wheelbase = 0.5, wheels = 4)\n",
       "f.mdle:1:28: the car has no parameter 'wheels' (it has: wheelbase)"},
      {"model car(wheelbase = -1)\n", "f.mdle:1:11: wheelbase must be a positive finite number"},
      {head + "plan {\n  go  fly(alpha = 2)\n}\n",
       "f.mdle:4:7: unknown atom or behaviour 'fly' (known: go)"},
      {head + "plan { go }\nmove go\n",
       "f.mdle:4:1: unknown statement 'move' (expected model, start, lambda, u_max, uncertainty, "
       "atom, behaviour or plan)"},
      {"model unicycle\natom go u = (1,\n   2 * z) for 1\nplan { go }\n",
       "f.mdle:3:8: unknown variable 'z' (known: t, x, y, theta, eye, body, tail, ofd)"},
      {"model unicycle\natom go u = (1, 0) until x > for 1\nplan { go }\n",
       "f.mdle:2:29: expression ends where a value was expected"},
      {"model unicycle\natom go u = (1, 0, 0) for 1\nplan { go }\n",
       "f.mdle:2:13: the unicycle has 2 controls (v, omega), atom 'go' has 3"},
      {"model unicycle\natom go u = (v = 1, speed = 0) for 1\nplan { go }\n",
       "f.mdle:2:21: the unicycle has no control 'speed' (it has: v, omega)"},
      {"model unicycle\natom go u = (1, 0)\nplan { go }\n",
       "f.mdle:2:6: atom 'go' needs a timer: 'for SECONDS'"},
      {"model unicycle\natom go u = (1, 0) for -2\nplan { go }\n",
       "f.mdle:2:24: the timer must be a positive number of seconds"},
      {"model unicycle\natom go u = (1, 0) for 1 / 0\nplan { go }\n",
       "f.mdle:2:24: the timer must be a finite number"},
      {head + "plan { go(beta = -1) }\n", "f.mdle:3:18: beta must be positive"},
      {head + "plan { go(gamma = 2) }\n",
       "f.mdle:3:11: unknown argument 'gamma' (a scaled atom takes alpha and beta)"},
      {head + "lambda -0.5\nplan { go }\n", "f.mdle:3:8: lambda must be >= 0 (seconds per atom)"},
      {"model unicycle\nstart (0, 0, 0 / 0)\natom go u = (1, 0) for 1\nplan { go }\n",
       "f.mdle:2:14: start theta must be a finite number"},
      {"model unicycle\nstart (0, 0)\natom go u = (1, 0) for 1\nplan { go }\n",
       "f.mdle:2:7: the unicycle has 3 states (x, y, theta), start has 2"},
      {head + "u_max (1, 0)\nplan { go }\n", "f.mdle:3:7: u_max entries must be positive"},
      {head + "u_max (1)\nplan { go }\n",
       "f.mdle:3:7: the unicycle has 2 controls (v, omega), u_max has 1"},
      {head + "start (0, 0, 0)\nstart (1, 0, 0)\nplan { go }\n",
       "f.mdle:4:1: 'start' given twice (first at 3:1)"},
      {head + "atom go u = (0, 1) for 1\nplan { go }\n", "f.mdle:3:6: 'go' is already an atom"},
      {head + "atom for u = (0, 1) for 1\nplan { go }\n", "f.mdle:3:6: 'for' is a reserved word"},
      {head, "f.mdle:3:1: missing 'plan { ... }'"},
      {head + "plan { }\n", "f.mdle:3:6: the plan is empty"},
      {head + "plan { go {  } }\n", "f.mdle:3:11: empty behaviour"},
      {head + "plan { go { go }\n", "f.mdle:3:6: unclosed '{'"},
      {head + "plan { go(alpha = 1 }\n", "f.mdle:3:21: expected ',' or ')' after 'go', found '}'"},
      {head + "behaviour b { c }\nbehaviour c { b }\nplan { b }\n",
       "f.mdle:4:15: behaviour 'b' contains itself"},
      {head + "behaviour b { go }\nplan { go }\n",
       "f.mdle:3:11: behaviour 'b' is defined but not used (use it or remove it)"},
      {head + "behaviour b { go }\nplan { b(2) }\n",
       "f.mdle:4:8: behaviour 'b' takes no arguments (only atoms are scaled)"},
      {head + "plan { go } until x > 1 until x > 2\n", "f.mdle:3:25: 'until' given twice"},
      {head + "atom back u = (-2, 0) for 3\nplan { go }\n",
       "f.mdle:3:6: atom 'back' is a scaling (alpha = -2, beta = 3) of atom 'go'; an alphabet "
       "holds no scalings: write (alpha, beta) on 'go' instead"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.text);
    EXPECT_EQ(ErrorOf(c.text), c.error);
  }
}

// The uncertainty block: initial_box by state name (missing ones 0) or
// positional, disturbance by control name (model order, unnamed ones left
// out), sensor_error; constant expressions and '=' allowed.
TEST(Language, ReadsUncertainty) {
  const std::string tail = "atom go u = (1, 0) for 1\nplan { go }\n";
  const Program p = Parse("model unicycle\nuncertainty {\n  initial_box (theta = 0.01, x = 0.02)\n"
                          "  disturbance = (omega = 0.01, v = 0.02)\n  sensor_error 1 / 100\n}\n" + tail);
  ASSERT_TRUE(p.uncertainty.has_value());
  EXPECT_EQ(p.uncertainty->initial_box, (std::vector<double>{0.02, 0, 0.01}));
  ASSERT_EQ(p.uncertainty->disturbance.size(), 2u);
  EXPECT_EQ(p.uncertainty->disturbance[0], (std::pair<std::string, double>{"v", 0.02}));
  EXPECT_EQ(p.uncertainty->disturbance[1], (std::pair<std::string, double>{"omega", 0.01}));
  EXPECT_EQ(p.uncertainty->sensor_error, 0.01);

  const Program car = Parse("model car\nuncertainty { initial_box (0.1, 0.1, 0.05, 0.02) "
                            "disturbance (steer = 0.5) }\natom go u = (1, 0) for 1\nplan { go }\n");
  EXPECT_EQ(car.uncertainty->initial_box, (std::vector<double>{0.1, 0.1, 0.05, 0.02}));
  ASSERT_EQ(car.uncertainty->disturbance.size(), 1u);
  EXPECT_EQ(car.uncertainty->disturbance[0].first, "steer");
  EXPECT_FALSE(car.uncertainty->sensor_error.has_value());

  // Every entry is optional; no block, no uncertainty.
  const Program empty = Parse("model unicycle\nuncertainty {}\n" + tail);
  ASSERT_TRUE(empty.uncertainty.has_value());
  EXPECT_TRUE(empty.uncertainty->initial_box.empty());
  EXPECT_TRUE(empty.uncertainty->disturbance.empty());
  EXPECT_FALSE(empty.uncertainty->sensor_error.has_value());
  EXPECT_FALSE(Parse("model unicycle\n" + tail).uncertainty.has_value());
  // Named-but-missing states are 0; an empty tuple is all zeros / no disturbance.
  const Program zeros = Parse("model unicycle\nuncertainty { initial_box () disturbance () }\n" + tail);
  EXPECT_EQ(zeros.uncertainty->initial_box, (std::vector<double>{0, 0, 0}));
  EXPECT_TRUE(zeros.uncertainty->disturbance.empty());
}

// The block prints after u_max, in full and in model order, and survives
// text -> JSON -> text and JSON -> text -> JSON.
TEST(Language, UncertaintyRoundTrips) {
  const std::string text =
      "model car(wheelbase = 0.7)\nlambda 0.2\nu_max (v = 1, steer = 2)\n"
      "uncertainty { sensor_error 0.05 disturbance (steer = 0.25, v = 0) initial_box (y = 0.5) }\n"
      "atom go u = (1, 0) for 1\nplan { go }\n";
  const std::string canonical = FormatProgram(Parse(text));
  EXPECT_EQ(canonical,
            "model car(wheelbase = 0.7)\nstart (x = 0, y = 0, theta = 0, phi = 0)\nlambda 0.2\n"
            "u_max (v = 1, steer = 2)\nuncertainty {\n"
            "  initial_box (x = 0, y = 0.5, theta = 0, phi = 0)\n"
            "  disturbance (v = 0, steer = 0.25)\n  sensor_error 0.05\n}\n\n"
            "atom go u = (v = 1, steer = 0) for 1\n\nplan {\n  go\n}\n");
  EXPECT_EQ(FormatProgram(Parse(canonical)), canonical);
  const std::string json = FormatProgramJson(Parse(canonical));
  EXPECT_EQ(FormatProgram(ParseProgramJson(json, "j")), canonical);
  EXPECT_EQ(FormatProgramJson(ParseProgramJson(json, "j")), json);
  EXPECT_EQ(ProgramToJson(Parse(text))["uncertainty"].dump(),
            R"({"initial_box":[0,0.5,0,0],"disturbance":{"v":0,"steer":0.25},"sensor_error":0.05})");

  // Partial and empty blocks.
  for (const std::string block : {"uncertainty {}\n", "uncertainty {\n  sensor_error 0\n}\n",
                                  "uncertainty {\n  disturbance (omega = 0.001)\n}\n"}) {
    SCOPED_TRACE(block);
    const std::string t = "model unicycle\nstart (x = 0, y = 0, theta = 0)\nlambda 0.1\n" + block +
                          "\natom go u = (v = 1, omega = 0) for 1\n\nplan {\n  go\n}\n";
    EXPECT_EQ(FormatProgram(Parse(t)), t);
    EXPECT_EQ(FormatProgram(ParseProgramJson(FormatProgramJson(Parse(t)), "j")), t);
  }
}

// Each error in the block names file:line:column.
TEST(Language, UncertaintyErrors) {
  const std::string head = "model unicycle\n";
  const std::string tail = "atom go u = (1, 0) for 1\nplan { go }\n";
  const std::vector<BadText> cases = {
      {head + "uncertainty {\n  initial_box (x = 0.1, z = 0.1)\n}\n" + tail,
       "f.mdle:3:25: the unicycle has no state 'z' (it has: x, y, theta)"},
      {head + "uncertainty {\n  initial_box (x = 0.1, x = 0.2)\n}\n" + tail,
       "f.mdle:3:25: state 'x' given twice"},
      {head + "uncertainty {\n  initial_box (x = -0.1)\n}\n" + tail,
       "f.mdle:3:20: initial_box x must be >= 0"},
      {head + "uncertainty {\n  initial_box (0.1, 0.1)\n}\n" + tail,
       "f.mdle:3:15: the unicycle has 3 states (x, y, theta), initial_box has 2 (name them, e.g. x "
       "= ..., to leave the others 0)"},
      {head + "uncertainty {\n  initial_box (x = 0.1, 0.1)\n}\n" + tail,
       "f.mdle:3:25: name every state or none (e.g. x = ...)"},
      {head + "uncertainty {\n  initial_box (x = 1 / 0)\n}\n" + tail,
       "f.mdle:3:20: initial_box x must be a finite number"},
      {head + "uncertainty {\n  disturbance (w = 0.01)\n}\n" + tail,
       "f.mdle:3:16: the unicycle has no control 'w' (it has: v, omega)"},
      {head + "uncertainty {\n  disturbance (v = -0.01)\n}\n" + tail,
       "f.mdle:3:20: disturbance v must be >= 0"},
      {head + "uncertainty {\n  sensor_error -1\n}\n" + tail, "f.mdle:3:16: sensor_error must be >= 0"},
      {head + "uncertainty {\n  sensor_error 0 / 0\n}\n" + tail,
       "f.mdle:3:16: sensor_error must be a finite number"},
      {head + "uncertainty {\n  sensor_error 0.1\n  sensor_error 0.2\n}\n" + tail,
       "f.mdle:4:3: 'sensor_error' given twice (first at 3:3)"},
      {head + "uncertainty {\n  noise 0.1\n}\n" + tail,
       "f.mdle:3:3: unknown entry 'noise' in 'uncertainty' (expected initial_box, disturbance or "
       "sensor_error)"},
      {head + "uncertainty {\n  (x = 1)\n}\n" + tail,
       "f.mdle:3:3: expected initial_box, disturbance, sensor_error or '}', found '('"},
      {head + "uncertainty {\n  sensor_error 0.1\n", "f.mdle:2:13: unclosed '{'"},
      {head + "uncertainty sensor_error 0.1\n" + tail,
       "f.mdle:2:13: expected '{' after 'uncertainty', found 'sensor_error'"},
      {head + "uncertainty {}\nuncertainty {}\n" + tail,
       "f.mdle:3:1: 'uncertainty' given twice (first at 2:1)"},
      {head + "uncertainty { disturbance (v = 1 }\n" + tail,
       "f.mdle:2:34: expected ',' or ')' after 'disturbance', found '}'"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.text);
    EXPECT_EQ(ErrorOf(c.text), c.error);
  }
}

// Behaviours nest 64 deep but not 65, inline or through names.
TEST(Language, NestingLimit) {
  auto nested = [](int depth) {
    std::string s = "go";
    for (int i = 0; i < depth; ++i) s = "{ " + s + " }";
    return "model unicycle\natom go u = (1, 0) for 1\nplan " + s + "\n";
  };
  EXPECT_EQ(ErrorOf(nested(65)), "no error");  // the plan's braces plus 64 behaviours
  EXPECT_EQ(ErrorOf(nested(66)), "f.mdle:3:136: behaviours nested deeper than 64");
  std::string named = "model unicycle\natom go u = (1, 0) for 1\nbehaviour b0 { go }\n";
  for (int i = 1; i < 64; ++i)
    named += "behaviour b" + std::to_string(i) + " { b" + std::to_string(i - 1) + " }\n";
  EXPECT_EQ(ErrorOf(named + "plan { b63 }\n"), "no error");
  const std::string e = ErrorOf(named + "behaviour b64 { b63 }\nplan { b64 }\n");
  EXPECT_NE(e.find("behaviours nested deeper than 64"), std::string::npos) << e;
}

// A plan holds at most 1,000,000 atoms, repeats through names included.
TEST(Language, AtomLimit) {
  std::string text = "model unicycle\natom go u = (1, 0) for 1\n"
                     "behaviour b1 { go go go go go go go go go go }\n";
  for (int i = 2; i <= 6; ++i) {
    text += "behaviour b" + std::to_string(i) + " {";
    for (int k = 0; k < 10; ++k) text += " b" + std::to_string(i - 1);
    text += " }\n";
  }
  const Program p = Parse(text + "plan { b6 }\n");
  EXPECT_EQ(CountAtoms(p.plan), 1000000);
  EXPECT_EQ(ErrorOf(text + "plan { b6 go }\n"), "f.mdle:9:11: more than 1000000 atoms in the plan");
}

// Comments (# and //) may stand anywhere whitespace may, even inside an
// expression; '//' never reads as division.
TEST(Language, Comments) {
  const Program p = Parse(
      "// header\nmodel unicycle # the robot\natom go u = (1 // speed\n, x /# half\n 2) for 1\n"
      "plan { go } // end");
  EXPECT_EQ(p.alphabet[0].u[1].ToString(), "x / 2");
}

// Every program shown in docs/LANGUAGE.md (a code block starting with a
// comment or 'model') parses, and the full example has the shape it describes.
TEST(Language, ExamplesInTheReferenceParse) {
  std::ifstream in(std::string(MDLE_CASES_DIR) + "/../docs/LANGUAGE.md");
  ASSERT_TRUE(in.good());
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string doc = ss.str();
  std::vector<Program> programs;
  std::istringstream lines(doc);
  std::string line, block;
  bool inside = false, plain = false;
  int models = 0;
  while (std::getline(lines, line)) {
    if (line.rfind("```", 0) == 0) {
      if (inside && plain && (block.rfind("# ", 0) == 0 || block.rfind("model ", 0) == 0)) {
        SCOPED_TRACE(block);
        if (IsModelText(block, "LANGUAGE.md")) {
          EXPECT_NE(ParseModelText(block, "LANGUAGE.md"), nullptr);  // a model declaration alone
          ++models;
        } else {
          programs.push_back(ParseProgramText(block, "LANGUAGE.md"));
        }
      }
      plain = !inside && line == "```";
      inside = !inside;
      block.clear();
    } else if (inside) {
      block += line + "\n";
    }
  }
  ASSERT_EQ(programs.size(), 2u);
  EXPECT_EQ(models, 1);
  EXPECT_EQ(programs[0].alphabet[1].T, 1.5707963267948966);
  const Program& parking = programs[1];
  EXPECT_EQ(parking.model->name(), "car");
  ASSERT_EQ(parking.plan.behaviours.size(), 3u);
  EXPECT_EQ(parking.plan.behaviours[1].name, "back_in");
  EXPECT_EQ(parking.plan.behaviours[1].interrupt->ToString(), "tail < 0.15");
  EXPECT_EQ(*parking.plan.behaviours[2].T, 1.0);
}

}  // namespace
}  // namespace mdle::automata
