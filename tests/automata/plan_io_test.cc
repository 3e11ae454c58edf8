// mdle-plan/1 JSON: reading, writing, round trips and every bad-input error.
#include "automata/plan_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace mdle::automata {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Every program in cases/ (.mdle files and JSON files with "format": "mdle-plan/1").
std::vector<fs::path> CasePrograms() {
  std::vector<fs::path> out;
  for (const auto& entry : fs::recursive_directory_iterator(MDLE_CASES_DIR)) {
    if (!entry.is_regular_file()) continue;
    const fs::path& p = entry.path();
    if (p.parent_path().filename() == "models") continue;  // model files, not programs
    if (p.extension() == ".mdle" ||
        (p.extension() == ".json" && Slurp(p).find("\"mdle-plan/1\"") != std::string::npos))
      out.push_back(p);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string ErrorOf(const std::string& json) {
  try {
    ParseProgramJson(json, "f.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

// A minimal valid document with `extra` spliced in as the last root fields.
std::string Doc(const std::string& alphabet, const std::string& plan,
                const std::string& extra = "") {
  return R"({"format": "mdle-plan/1", "model": "unicycle", "alphabet": )" + alphabet +
         R"(, "plan": )" + plan + extra + "}";
}

const char* kGo = R"({"go": {"u": ["1", "0"], "interrupt": "x > 2", "T": 10}})";

// Every program in cases/ survives JSON -> text -> JSON and text -> JSON -> text
// unchanged, and in cases/plans each name.mdle has a name.json twin with the
// same content.
TEST(PlanIo, EveryCaseRoundTrips) {
  const auto files = CasePrograms();
  ASSERT_GE(files.size(), 16u);
  int twins = 0;
  for (const auto& path : files) {
    SCOPED_TRACE(path.string());
    const Program p = LoadProgram(path.string());
    const auto json = ProgramToJson(p);
    const std::string text = FormatProgram(p);
    EXPECT_EQ(ProgramToJson(ParseProgramText(text, "text")), json);
    EXPECT_EQ(FormatProgram(ParseProgramJson(FormatProgramJson(p), "json")), text);
    EXPECT_EQ(ProgramToJson(ProgramFromJson(json, "json")), json);
    if (path.parent_path().filename() != "plans") continue;
    fs::path twin = path;
    twin.replace_extension(path.extension() == ".mdle" ? ".json" : ".mdle");
    ASSERT_TRUE(fs::exists(twin)) << "no twin " << twin;
    EXPECT_EQ(ProgramToJson(LoadProgram(twin.string())), json);
    ++twins;
  }
  EXPECT_GE(twins, 16);
}

// The alphabet keeps the file's order (nlohmann::json would sort it).
TEST(PlanIo, AlphabetKeepsFileOrder) {
  const Program p = ParseProgramJson(
      Doc(R"({"zeta": {"u": ["1", "0"], "T": 1}, "alpha": {"u": ["0", "1"], "T": 2}})",
          R"([[{"atom": "alpha"}, {"atom": "zeta"}]])"),
      "f.json");
  ASSERT_EQ(p.alphabet.size(), 2);
  EXPECT_EQ(p.alphabet[0].name, "zeta");
  EXPECT_EQ(p.alphabet[1].name, "alpha");
  const auto json = ProgramToJson(p);
  EXPECT_EQ(json["alphabet"].begin().key(), "zeta");
}

// Defaults: start at the origin, lambda 0.1, no u_max, alpha = beta = 1,
// no interrupt; the car's wheelbase 0.5.
TEST(PlanIo, Defaults) {
  const Program p = ParseProgramJson(Doc(R"({"go": {"u": ["1", "0"], "T": 1.5}})",
                                         R"([[{"atom": "go"}]])"),
                                     "f.json");
  EXPECT_EQ(p.start, (std::vector<double>{0, 0, 0}));
  EXPECT_EQ(p.lambda, 0.1);
  EXPECT_TRUE(p.u_max.empty());
  EXPECT_FALSE(p.alphabet[0].interrupt.has_value());
  EXPECT_EQ(p.alphabet[0].T, 1.5);
  const ScaledAtom& s = p.plan.behaviours.at(0).items.at(0).atom;
  EXPECT_EQ(s.alpha, 1.0);
  EXPECT_EQ(s.beta, 1.0);
  const Program car = ParseProgramJson(
      R"({"format": "mdle-plan/1", "model": "car", "alphabet": {"go": {"u": ["1", "0"], "T": 1}},
          "plan": [[{"atom": "go"}]]})",
      "f.json");
  EXPECT_EQ(car.start.size(), 4u);
  EXPECT_EQ(ProgramToJson(car)["model"].dump(), R"({"name":"car","wheelbase":0.5})");
}

// Every field is read as written: model parameters, start, lambda, u_max,
// expressions, alpha and beta, nested and object-form behaviours with their
// interrupt, timer and name, and the plan-level interrupt and timer.
TEST(PlanIo, ReadsEveryField) {
  const Program p = ParseProgramJson(R"J({
    "format": "mdle-plan/1",
    "model": {"name": "car", "wheelbase": 0.7},
    "start": [1, 2, 0.5, -0.25],
    "lambda": 0.3,
    "u_max": [2, 0.8],
    "alphabet": {"go": {"u": ["1", "-2*(theta-0.5)"], "interrupt": "eye < 0.3", "T": 4}},
    "plan": {"items": [
       [{"atom": "go", "alpha": -0.5, "beta": 2}, [{"atom": "go"}]],
       {"name": "twice", "items": [{"atom": "go"}, {"atom": "go"}], "interrupt": "x > 1", "T": 3}
     ], "interrupt": "t > 9", "T": 50}
  })J", "f.json");
  EXPECT_EQ(p.model->name(), "car");
  EXPECT_EQ(p.model->parameters().at(0).second, 0.7);
  EXPECT_EQ(p.start, (std::vector<double>{1, 2, 0.5, -0.25}));
  EXPECT_EQ(p.lambda, 0.3);
  EXPECT_EQ(p.u_max, (std::vector<double>{2, 0.8}));
  EXPECT_EQ(p.alphabet[0].u[1].ToString(), "-2 * (theta - 0.5)");
  EXPECT_EQ(p.alphabet[0].interrupt->ToString(), "eye < 0.3");
  ASSERT_EQ(p.plan.behaviours.size(), 2u);
  const Behaviour& b0 = p.plan.behaviours[0];
  ASSERT_EQ(b0.items.size(), 2u);
  EXPECT_EQ(b0.items[0].atom.alpha, -0.5);
  EXPECT_EQ(b0.items[0].atom.beta, 2.0);
  ASSERT_FALSE(b0.items[1].is_atom());
  EXPECT_EQ(b0.items[1].behaviour->items.size(), 1u);
  const Behaviour& b1 = p.plan.behaviours[1];
  EXPECT_EQ(b1.name, "twice");
  EXPECT_EQ(b1.interrupt->ToString(), "x > 1");
  EXPECT_EQ(*b1.T, 3.0);
  EXPECT_EQ(p.plan.interrupt->ToString(), "t > 9");
  EXPECT_EQ(*p.plan.T, 50.0);
  EXPECT_EQ(CountAtoms(p.plan), 4);
}

// The writer's exact output: fixed key order, integers without ".0", alpha
// and beta only when not 1, list-form behaviours unless they carry a name,
// interrupt or timer, and the list-form plan without a plan-level one.
TEST(PlanIo, WritesCanonicalJson) {
  const Program p = ParseProgramJson(
      Doc(kGo, R"([[{"atom": "go", "beta": 2.5}], {"items": [{"atom": "go", "alpha": -1}], "T": 3}])",
          R"(, "lambda": 0.25, "start": [0, 1, 3.141592653589793])"),
      "f.json");
  EXPECT_EQ(ProgramToJson(p).dump(),
            R"({"format":"mdle-plan/1","model":"unicycle","start":[0,1,3.141592653589793],)"
            R"("lambda":0.25,"alphabet":{"go":{"u":["1","0"],"interrupt":"x > 2","T":10}},)"
            R"("plan":[[{"atom":"go","beta":2.5}],{"items":[{"atom":"go","alpha":-1}],"T":3}]})");
}

// Numbers are written with shortest round-trip precision: 0.1 + 0.2 comes
// back bit for bit.
TEST(PlanIo, NumbersRoundTripExactly) {
  const double v = 0.1 + 0.2;
  std::ostringstream extra;
  extra.precision(17);
  extra << R"(, "lambda": )" << v;
  const Program p = ParseProgramJson(Doc(kGo, R"([[{"atom": "go"}]])", extra.str()), "f.json");
  EXPECT_EQ(p.lambda, v);
  const std::string text = FormatProgramJson(p);
  EXPECT_NE(text.find("\"lambda\": 0.30000000000000004"), std::string::npos);
  EXPECT_EQ(ParseProgramJson(text, "g.json").lambda, v);
}

struct BadCase {
  std::string json;
  std::string error;  // the exact what()
};

// Each bad input gives one error naming the field (or line:column for syntax).
TEST(PlanIo, BadInputNamesTheField) {
  const std::string plan = R"([[{"atom": "go"}]])";
  const std::vector<BadCase> cases = {
      {"{\"format\": \"mdle-plan/1\",\n  \"model\": unicycle}",
       "f.json:2:12: malformed JSON: syntax error while parsing value - invalid literal; last "
       "read: '\"model\": u'"},
      {"{\"format\": \"mdle-plan/1\",\n\n  \"model\": \"unicycle\",}",
       "f.json:3:23: malformed JSON: syntax error while parsing object key - unexpected '}'; "
       "expected string literal"},
      {R"({"format": "mdle-plan/2", "model": "unicycle", "alphabet": {}, "plan": []})",
       "f.json: format: expected \"mdle-plan/1\", got \"mdle-plan/2\""},
      {Doc(kGo, plan, R"(, "modle": 1)"),
       "f.json: modle: unknown key 'modle' (allowed here: format, model, start, lambda, u_max, "
       "uncertainty, alphabet, plan)"},
      {Doc(R"({"go": {"u": ["1", "0"], "interupt": "x > 2", "T": 1}})", plan),
       "f.json: alphabet.go.interupt: unknown key 'interupt' (allowed here: u, interrupt, T)"},
      {Doc(kGo, R"([[{"atom": "go", "alfa": 2}]])"),
       "f.json: plan[0][0].alfa: unknown key 'alfa' (allowed here: atom, alpha, beta)"},
      {Doc(kGo, R"({"items": [[{"atom": "go"}]], "timer": 3})"),
       "f.json: plan.timer: unknown key 'timer' (allowed here: items, interrupt, T)"},
      {R"({"format": "mdle-plan/1", "model": "unicycle", "alphabet": {"go": {"u": ["1", "0"], "T": 1}}})",
       "f.json: plan: missing required key 'plan'"},
      {R"({"model": "unicycle"})", "f.json: format: missing required key 'format'"},
      {Doc(R"({"go": {"u": ["1", "0"]}})", plan), "f.json: alphabet.go.T: missing required key 'T'"},
      {Doc(R"({"go": {"u": ["1", "0"], "T": "2"}})", plan),
       "f.json: alphabet.go.T: expected a number, got a string"},
      {Doc(R"({"go": {"u": "1", "T": 2}})", plan),
       "f.json: alphabet.go.u: expected a list of control expressions, got a string"},
      {Doc(kGo, R"([[{"atom": "go"}, {"atom": "fly"}]])"),
       "f.json: plan[0][1].atom: unknown atom 'fly' (alphabet: go)"},
      {Doc(R"({"go": {"u": ["1", "2 * z"], "T": 1}})", plan),
       "f.json: alphabet.go.u[1]: unknown variable 'z' (known: t, x, y, theta, eye, body, tail, "
       "ofd) (at character 5 of \"2 * z\")"},
      {Doc(R"({"go": {"u": ["1", "0"], "interrupt": "x >", "T": 1}})", plan),
       "f.json: alphabet.go.interrupt: expression ends where a value was expected (at character 4 "
       "of \"x >\")"},
      {Doc(R"({"go": {"u": ["1", "0", "2"], "T": 1}})", plan),
       "f.json: alphabet.go.u: the unicycle takes 2 controls (v, omega), got 3"},
      {Doc(R"({"go": {"u": ["1", "0"], "T": -1}})", plan),
       "f.json: alphabet.go.T: T must be a positive number of seconds"},
      {Doc(R"({"go": {"u": ["1", "0"], "T": 1e999}})", plan),
       "f.json: malformed JSON: number overflow parsing '1e999'"},
      {Doc(kGo, R"([[{"atom": "go", "beta": -2}]])"), "f.json: plan[0][0].beta: beta must be positive"},
      {Doc(kGo, R"([[{"atom": "go", "beta": 0}]])"), "f.json: plan[0][0].beta: beta must be positive"},
      {Doc(kGo, R"([{"items": [{"atom": "go"}], "T": 0}])"),
       "f.json: plan[0].T: T must be a positive number of seconds"},
      {Doc(kGo, plan, R"(, "lambda": -0.1)"), "f.json: lambda: lambda must be >= 0 (seconds per atom)"},
      {Doc(kGo, plan, R"(, "lambda": null)"), "f.json: lambda: expected a number, got null"},
      {Doc(kGo, plan, R"(, "start": [0, 0])"),
       "f.json: start: the unicycle has 3 states (x, y, theta), start has 2"},
      {Doc(kGo, plan, R"(, "start": [0, "a", 0])"), "f.json: start[1]: expected a number, got a string"},
      {Doc(kGo, plan, R"(, "u_max": [1])"),
       "f.json: u_max: the unicycle has 2 controls (v, omega), u_max has 1"},
      {Doc(kGo, plan, R"(, "u_max": [1, 0])"), "f.json: u_max[1]: u_max entries must be positive"},
      {Doc(kGo, "[]"), "f.json: plan: the plan is empty"},
      {Doc(kGo, R"({"items": []})"), "f.json: plan.items: the plan is empty"},
      {Doc(kGo, R"([[{"atom": "go"}], []])"), "f.json: plan[1]: empty behaviour"},
      {Doc(kGo, R"([[{"atom": "go"}, {"items": []}]])"), "f.json: plan[0][1].items: empty behaviour"},
      {Doc(kGo, R"([[5]])"),
       "f.json: plan[0][0]: an item is {\"atom\": NAME, \"alpha\": a, \"beta\": b} or a nested "
       "behaviour, got a number"},
      {Doc("{}", plan), "f.json: alphabet: the alphabet is empty"},
      {Doc(R"({"for": {"u": ["1", "0"], "T": 1}})", plan),
       "f.json: alphabet.for: atom name 'for' must be letters, digits and '_' (not starting with a "
       "digit) and not a reserved word"},
      {R"({"format": "mdle-plan/1", "model": "bicycle", "alphabet": {}, "plan": []})",
       "f.json: model: unknown model 'bicycle' (known: unicycle, car)"},
      {R"({"format": "mdle-plan/1", "model": {"name": "car", "wheel": 1}, "alphabet": {}, "plan": []})",
       "f.json: model.wheel: the car has no parameter 'wheel' (it has: wheelbase)"},
      {Doc(R"({"go": {"u": ["1", "0"], "T": 1, "T": 2}})", plan),
       "f.json: alphabet.go.T: key 'T' appears twice"},
      {Doc(kGo, R"([{"name": "b", "items": [{"atom": "go"}]}, {"name": "b", "items": [{"atom": "go", "beta": 2}]}])"),
       "f.json: plan[1].name: two different behaviours are named 'b' (a name stands for one "
       "behaviour)"},
      {Doc(kGo, R"([{"name": "go", "items": [{"atom": "go"}]}])"),
       "f.json: plan[0].name: behaviour name 'go' is also the name of an atom"},
      {R"([1, 2])", "f.json: an mdle-plan/1 document is a JSON object, got a list"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.json);
    EXPECT_EQ(ErrorOf(c.json), c.error);
  }
}

// The uncertainty object: every key optional, the disturbance read into the
// model's control order, written back as read (JSON -> text -> JSON too).
TEST(PlanIo, ReadsAndWritesUncertainty) {
  const std::string plan = R"([[{"atom": "go"}]])";
  const Program p = ParseProgramJson(
      Doc(kGo, plan,
          R"(, "uncertainty": {"sensor_error": 0.01, "disturbance": {"omega": 0.01, "v": 0.02},
              "initial_box": [0.02, 0.02, 0.01]})"),
      "f.json");
  ASSERT_TRUE(p.uncertainty.has_value());
  EXPECT_EQ(p.uncertainty->initial_box, (std::vector<double>{0.02, 0.02, 0.01}));
  EXPECT_EQ(p.uncertainty->disturbance,
            (std::vector<std::pair<std::string, double>>{{"v", 0.02}, {"omega", 0.01}}));
  EXPECT_EQ(p.uncertainty->sensor_error, 0.01);
  const nlohmann::ordered_json j = ProgramToJson(p);
  EXPECT_EQ(j["uncertainty"].dump(),
            R"({"initial_box":[0.02,0.02,0.01],"disturbance":{"v":0.02,"omega":0.01},"sensor_error":0.01})");
  // The key order of the document: after u_max, before the alphabet.
  std::vector<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"format", "model", "start", "lambda", "uncertainty",
                                            "alphabet", "plan"}));
  const std::string json = FormatProgramJson(p);
  EXPECT_EQ(FormatProgramJson(ParseProgramJson(json, "g.json")), json);
  EXPECT_EQ(FormatProgramJson(ParseProgramText(FormatProgram(p), "g.mdle")), json);

  // Also through the unordered reader (nlohmann::json sorts keys).
  const Program q = ProgramFromJson(ParseJsonText(json, "h.json"), "h.json");
  EXPECT_EQ(q.uncertainty->disturbance, p.uncertainty->disturbance);

  // Partial, empty and absent.
  const Program car = ParseProgramJson(
      R"({"format": "mdle-plan/1", "model": "car", "alphabet": {"go": {"u": ["1", "0"], "T": 1}},
          "plan": [[{"atom": "go"}]], "uncertainty": {"initial_box": [0.1, 0.1, 0, 0.05]}})",
      "f.json");
  EXPECT_EQ(car.uncertainty->initial_box, (std::vector<double>{0.1, 0.1, 0, 0.05}));
  EXPECT_TRUE(car.uncertainty->disturbance.empty());
  EXPECT_FALSE(car.uncertainty->sensor_error.has_value());
  EXPECT_EQ(ProgramToJson(car)["uncertainty"].dump(), R"({"initial_box":[0.1,0.1,0,0.05]})");
  const Program empty = ParseProgramJson(Doc(kGo, plan, R"(, "uncertainty": {})"), "f.json");
  ASSERT_TRUE(empty.uncertainty.has_value());
  EXPECT_EQ(ProgramToJson(empty)["uncertainty"].dump(), "{}");
  const Program none = ParseProgramJson(Doc(kGo, plan), "f.json");
  EXPECT_FALSE(none.uncertainty.has_value());
  EXPECT_FALSE(ProgramToJson(none).contains("uncertainty"));
}

// Each bad uncertainty field is named by its path.
TEST(PlanIo, BadUncertaintyNamesTheField) {
  const std::string plan = R"([[{"atom": "go"}]])";
  auto with = [&](const std::string& u) { return Doc(kGo, plan, R"(, "uncertainty": )" + u); };
  const std::vector<BadCase> cases = {
      {with("[0.1]"),
       "f.json: uncertainty: expected an object {\"initial_box\": [...], \"disturbance\": {...}, "
       "\"sensor_error\": ...}, got a list"},
      {with(R"({"noise": 1})"),
       "f.json: uncertainty.noise: unknown key 'noise' (allowed here: initial_box, disturbance, "
       "sensor_error)"},
      {with(R"({"initial_box": [0.1, 0.1]})"),
       "f.json: uncertainty.initial_box: the unicycle has 3 states (x, y, theta), initial_box has 2"},
      {with(R"({"initial_box": [0.1, 0.1, 0.1, 0.1]})"),
       "f.json: uncertainty.initial_box: the unicycle has 3 states (x, y, theta), initial_box has 4"},
      {with(R"({"initial_box": [0.1, -0.1, 0.1]})"),
       "f.json: uncertainty.initial_box[1]: initial_box half widths must be >= 0"},
      {with(R"({"initial_box": [0.1, "a", 0.1]})"),
       "f.json: uncertainty.initial_box[1]: expected a number, got a string"},
      {with(R"({"initial_box": 0.1})"),
       "f.json: uncertainty.initial_box: expected a list of numbers, got a number"},
      {with(R"({"initial_box": [1e999, 0, 0]})"),
       "f.json: malformed JSON: number overflow parsing '1e999'"},
      {with(R"({"disturbance": {"w": 0.01}})"),
       "f.json: uncertainty.disturbance.w: the unicycle has no control 'w' (it has: v, omega)"},
      {with(R"({"disturbance": {"v": -0.01}})"),
       "f.json: uncertainty.disturbance.v: disturbance bounds must be >= 0"},
      {with(R"({"disturbance": {"v": null}})"),
       "f.json: uncertainty.disturbance.v: expected a number, got null"},
      {with(R"({"disturbance": [0.01, 0.01]})"),
       "f.json: uncertainty.disturbance: expected an object {\"CONTROL\": bound, ...}, got a list"},
      {with(R"({"disturbance": {"v": 0.1, "v": 0.2}})"),
       "f.json: uncertainty.disturbance.v: key 'v' appears twice"},
      {with(R"({"sensor_error": -0.5})"), "f.json: uncertainty.sensor_error: sensor_error must be >= 0"},
      {with(R"({"sensor_error": "0.5"})"),
       "f.json: uncertainty.sensor_error: expected a number, got a string"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.json);
    EXPECT_EQ(ErrorOf(c.json), c.error);
  }
  // The car's controls are v and steer.
  EXPECT_EQ(ErrorOf(R"({"format": "mdle-plan/1", "model": "car", "alphabet": {"go": {"u": ["1", "0"], "T": 1}},
                        "plan": [[{"atom": "go"}]], "uncertainty": {"disturbance": {"omega": 1}}})"),
            "f.json: uncertainty.disturbance.omega: the car has no control 'omega' (it has: v, steer)");
}

// An atom that is a scaling of another is refused at its field.
TEST(PlanIo, ScalingInAlphabetIsRefused) {
  const std::string e = ErrorOf(
      Doc(R"({"go": {"u": ["1", "0"], "T": 1}, "back": {"u": ["-2", "0"], "T": 3}})",
          R"([[{"atom": "go"}]])"));
  EXPECT_EQ(e.rfind("f.json: alphabet.back: ", 0), 0u) << e;
  EXPECT_NE(e.find("scaling"), std::string::npos) << e;
}

std::string Nested(int depth) {
  std::string s = R"({"atom": "go"})";
  for (int i = 0; i < depth; ++i) s = "[" + s + "]";
  return s;
}

// Behaviours nest 64 deep but not 65.
TEST(PlanIo, NestingLimit) {
  EXPECT_EQ(ErrorOf(Doc(kGo, "[" + Nested(64) + "]")), "no error");
  const std::string e = ErrorOf(Doc(kGo, "[" + Nested(65) + "]"));
  EXPECT_NE(e.find("behaviours nested deeper than 64"), std::string::npos) << e;
  EXPECT_EQ(e.rfind("f.json: plan[0]", 0), 0u) << e;
}

// A plan holds at most 1,000,000 atoms.
TEST(PlanIo, AtomLimit) {
  std::string items;
  items.reserve(17000000);
  for (int i = 0; i < 1000001; ++i) items += i ? R"(,{"atom":"go"})" : R"({"atom":"go"})";
  EXPECT_EQ(ErrorOf(Doc(kGo, "[[" + items + "]]")),
            "f.json: plan[0][1000000]: more than 1000000 atoms in the plan");
}

// A JSON syntax error in a file names the file, line and column.
TEST(PlanIo, LoadProgramNamesTheFile) {
  const std::string path = std::string(MDLE_TEST_DATA_DIR) + "/bad_syntax.json";
  try {
    LoadProgram(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, path);
    EXPECT_EQ(e.where().line, 4);
    EXPECT_EQ(e.where().column, 21);  // the "{" where ":" belongs
  }
  EXPECT_THROW(LoadProgram(std::string(MDLE_TEST_DATA_DIR) + "/no_such_file.json"), InputError);
}

// JSON sniffing goes by the first non-blank character.
TEST(PlanIo, LooksLikeJson) {
  EXPECT_TRUE(LooksLikeJson("  \n {\"format\": 1}"));
  EXPECT_FALSE(LooksLikeJson("# comment\nmodel unicycle"));
  EXPECT_FALSE(LooksLikeJson(""));
}

}  // namespace
}  // namespace mdle::automata
