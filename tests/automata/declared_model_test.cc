// Models declared in the language (issue 15): parsing, classification, the
// f(x) + B(x) U split, the built-ins against their declarations, closed-form
// poses and located interrupts, retrace, the JSON form and bad input.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "automata/executor.h"
#include "automata/hybrid.h"
#include "automata/plan_io.h"

namespace mdle::automata {
namespace {

namespace fs = std::filesystem;

const fs::path kCases = MDLE_CASES_DIR;
const fs::path kModels = fs::path(MDLE_CASES_DIR) / ".." / "models";

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::shared_ptr<const DeclaredModel> Declared(const std::string& text) {
  auto m = ParseModelText(text, "m.mdle");
  auto d = std::dynamic_pointer_cast<const DeclaredModel>(m);
  EXPECT_NE(d, nullptr);
  return d;
}

std::string ErrorOf(const std::string& text) {
  try {
    ParseProgramText(text, "p.mdle");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// dx/dt of the written flow, evaluated directly (states, controls, parameters).
std::vector<double> Written(const DeclaredModel& m, const std::vector<double>& x,
                            const std::vector<double>& u) {
  std::vector<double> v = x;
  v.insert(v.end(), u.begin(), u.end());
  for (const auto& [k, value] : m.parameters()) v.push_back(value);
  std::vector<double> out;
  for (const auto& e : m.written_flow()) out.push_back(e.Evaluate<double>(v));
  return out;
}

// A test-only classical RK4 of the written flow with constant controls.
std::vector<double> Rk4(const DeclaredModel& m, std::vector<double> x, const std::vector<double>& u,
                        double T, int steps) {
  const double h = T / steps;
  const std::size_t n = x.size();
  for (int s = 0; s < steps; ++s) {
    auto k1 = Written(m, x, u);
    std::vector<double> y(n);
    for (std::size_t i = 0; i < n; ++i) y[i] = x[i] + h / 2 * k1[i];
    auto k2 = Written(m, y, u);
    for (std::size_t i = 0; i < n; ++i) y[i] = x[i] + h / 2 * k2[i];
    auto k3 = Written(m, y, u);
    for (std::size_t i = 0; i < n; ++i) y[i] = x[i] + h * k3[i];
    auto k4 = Written(m, y, u);
    for (std::size_t i = 0; i < n; ++i) x[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  }
  return x;
}

TEST(DeclaredModel, ClassifiesFromTheExpressions) {
  struct Row {
    const char* flows;
    ModelClass want;
  };
  const Row rows[] = {
      {"x' = v * cos(theta)\n y' = v * sin(theta)\n theta' = omega", ModelClass::kDriftless},
      {"x' = (v + omega) * cos(theta)\n y' = -v / (1 + x^2)\n theta' = 2 * omega - v", ModelClass::kDriftless},
      {"x' = cos(theta) * v * 3\n y' = 0\n theta' = omega / 2", ModelClass::kDriftless},
      {"x' = v * cos(theta) + 0.1\n y' = v * sin(theta)\n theta' = omega", ModelClass::kAffineWithDrift},
      {"x' = v * cos(theta)\n y' = y\n theta' = omega", ModelClass::kAffineWithDrift},
      {"x' = v * cos(theta) + x - x\n y' = 0\n theta' = omega", ModelClass::kAffineWithDrift},  // syntactic
      {"x' = v^2\n y' = v\n theta' = omega", ModelClass::kGeneral},
      {"x' = v * omega\n y' = v\n theta' = omega", ModelClass::kGeneral},
      {"x' = sin(v)\n y' = v\n theta' = omega", ModelClass::kGeneral},
      {"x' = x / v\n y' = v\n theta' = omega", ModelClass::kGeneral},
      {"x' = min(v, 1)\n y' = v\n theta' = omega", ModelClass::kGeneral},
  };
  for (const Row& r : rows) {
    SCOPED_TRACE(r.flows);
    const auto m = Declared(std::string("model m {\n state x, y, theta\n controls v, omega\n ") + r.flows + "\n}\n");
    EXPECT_EQ(m->classification(), r.want) << to_string(m->classification());
  }
  EXPECT_EQ(Declared(Slurp(kCases / "models" / "trailer.mdle"))->classification(), ModelClass::kDriftless);
  EXPECT_EQ(Declared(Slurp(kCases / "models" / "diffdrive.mdle"))->classification(), ModelClass::kDriftless);
  EXPECT_EQ(Declared(Slurp(kCases / "models" / "dubins.mdle"))->classification(), ModelClass::kAffineWithDrift);
  EXPECT_EQ(Declared(Slurp(kCases / "models" / "unicycle2.mdle"))->classification(),
            ModelClass::kAffineWithDrift);
}

// A random right-hand side: a sum of terms, each a product of state factors
// and (in affine models) at most one control, or (in general models) any
// control expression.
std::string RandomTerm(std::mt19937& rng, bool general) {
  static const char* kFactors[] = {"cos(theta)", "sin(theta)", "x", "(1 + y^2)", "exp(-x^2)", "2.5", "-0.5",
                                   "tan(theta / 4)", "sqrt(1 + x^2)"};
  static const char* kControls[] = {"v", "omega", "1"};
  std::uniform_int_distribution<int> f(0, 8), c(0, 2), k(1, 3);
  std::string t = kControls[c(rng)];
  for (int i = k(rng); i > 0; --i) t = (i % 2 ? "(" + t + ") * " : "") + std::string(kFactors[f(rng)]) + (i % 2 ? "" : " * (" + t + ")");
  if (general && c(rng) == 0) t = "sin(" + t + " * v)";
  if (c(rng) == 1) t = "(" + t + ") / (2 + cos(x))";
  return t;
}

TEST(DeclaredModel, SplitAgreesWithTheWrittenFlowOnRandomModels) {
  std::mt19937 rng(15);
  std::uniform_real_distribution<double> d(-2, 2);
  int general = 0, affine = 0;
  for (int trial = 0; trial < 600; ++trial) {
    const bool g = trial % 3 == 0;
    std::string text = "model r(p = 0.7) {\n state x, y, theta\n controls v, omega\n";
    const char* names[] = {"x", "y", "theta"};
    for (const char* s : names) {
      std::string rhs = RandomTerm(rng, g);
      for (int k = std::uniform_int_distribution<int>(0, 2)(rng); k > 0; --k) rhs += " - p * " + RandomTerm(rng, g);
      text += std::string(" ") + s + "' = " + rhs + "\n";
    }
    text += "}\n";
    std::shared_ptr<const DeclaredModel> m;
    try {
      m = Declared(text);
    } catch (const InputError& e) {
      // A control that no random flow uses: a clear error, and skip.
      ASSERT_NE(std::string(e.what()).find("is used by no flow"), std::string::npos) << e.what();
      continue;
    }
    (m->classification() == ModelClass::kGeneral ? general : affine)++;
    SCOPED_TRACE(text);
    EXPECT_TRUE(CheckModelConformance(*m).empty());
    for (int k = 0; k < 20; ++k) {
      const std::vector<double> x{d(rng), d(rng), d(rng)}, u{d(rng), d(rng)};
      const auto want = Written(*m, x, u);
      std::vector<double> got(3), fast(3);
      EvaluateVectorField<double>(*m, x, u, got);
      m->Derivative(x, u, fast);
      for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(got[i], want[i], 1e-9 * (1 + std::abs(want[i])));
        EXPECT_NEAR(fast[i], want[i], 1e-12 * (1 + std::abs(want[i])));
      }
    }
  }
  EXPECT_GT(general, 100);
  EXPECT_GT(affine, 300);
}

// The two programs run alike: same atoms, how they ended, durations and final
// state to 1e-9.
void ExpectSameRun(const Program& p, const Program& q) {
  const ExecutionResult a = Execute(p), b = Execute(q);
  ASSERT_EQ(a.atoms.size(), b.atoms.size());
  for (std::size_t k = 0; k < a.atoms.size(); ++k) {
    EXPECT_EQ(a.atoms[k].ended_by, b.atoms[k].ended_by) << k;
    EXPECT_NEAR(a.atoms[k].duration, b.atoms[k].duration, 1e-9) << k;
  }
  for (std::size_t i = 0; i < a.final_state.size(); ++i) EXPECT_NEAR(a.final_state[i], b.final_state[i], 1e-9);
}

// Every bundled unicycle and car plan runs the same through the shipped
// declarations (models/*.mdle, integrated) as through the built-ins (closed
// forms where they exist): final states and atom durations to 1e-9.
TEST(DeclaredModel, BuiltinsAgreeWithTheirDeclarations) {
  int compared = 0;
  for (const auto& entry : fs::directory_iterator(kCases / "plans")) {
    if (entry.path().extension() != ".mdle") continue;
    const Program p = LoadProgram(entry.path().string());
    const std::string name = p.model->name();
    if (p.model->is_declared()) continue;
    SCOPED_TRACE(entry.path().string());
    auto declared = std::dynamic_pointer_cast<const DeclaredModel>(
        ParseModelText(Slurp(kModels / (name + ".mdle")), name + ".mdle"));
    ASSERT_NE(declared, nullptr);
    Program q = p;
    q.model = declared->WithParameters(p.model->parameters(), {});
    ExpectSameRun(p, q);
    ++compared;
  }
  EXPECT_GE(compared, 8);
}

// The same on random constant-control and feedback atoms for both models.
TEST(DeclaredModel, BuiltinsAgreeWithTheirDeclarationsOnRandomPlans) {
  std::mt19937 rng(1995);
  std::uniform_real_distribution<double> d(-1, 1), T(0.2, 2);
  const auto uni = ParseModelText(Slurp(kModels / "unicycle.mdle"), "unicycle.mdle");
  const auto car = ParseModelText(Slurp(kModels / "car.mdle"), "car.mdle");
  for (int trial = 0; trial < 200; ++trial) {
    const bool is_car = trial % 2 == 1;
    std::ostringstream t;
    t.precision(17);
    t << (is_car ? "model car\nstart (0.1, -0.2, 0.3, 0.1)\n" : "model unicycle\nstart (0.1, -0.2, 0.3)\n");
    const char* second = is_car ? "steer" : "omega";
    t << "atom a u = (v = " << d(rng) << ", " << second << " = " << (is_car ? 0.0 : d(rng)) << ") for " << T(rng)
      << "\n";
    t << "atom b u = (v = " << d(rng) << ", " << second << " = " << 0.3 * d(rng) << ") for " << T(rng) << "\n";
    t << "atom c u = (v = 0.5 - 0.2 * y, " << second << " = -0.4 * theta) until x * x + y * y >= " << 0.5 + T(rng)
      << " for " << T(rng) << "\n";
    t << "plan { a b(" << (d(rng) > 0 ? 1 : -1) << ", 1) c a(1, 0.5) }\n";
    SCOPED_TRACE(t.str());
    const Program p = ParseProgramText(t.str(), "r.mdle");
    Program q = p;
    q.model = is_car ? car : uni;
    ExpectSameRun(p, q);
  }
}

// A declared model named like a built-in runs its own flow, never the
// built-in's closed form; and a model holds at most 64 states and controls.
TEST(DeclaredModel, SharesNoClosedFormWithABuiltinOfTheSameName) {
  const Program p = ParseProgramText(
      "model car(wheelbase = 0.5) {\n state x, y, theta, phi\n controls v, steer\n x' = v * cos(theta)\n"
      " y' = v * sin(theta)\n theta' = v * sin(phi) / wheelbase\n phi' = steer\n}\n"
      "start (0, 0, 0, 0.5)\natom a u = (v = 1, steer = 0) for 2\nplan { a }\n",
      "c.mdle");
  const double w = std::sin(0.5) / 0.5;  // theta' = sin(phi) / L, not tan(phi) / L
  const ExecutionResult r = Execute(p);
  EXPECT_NEAR(r.final_state[2], 2 * w, 1e-9);
  EXPECT_NEAR(r.final_state[0], std::sin(2 * w) / w, 1e-9);
  std::string many = "model big {\n state ";
  for (int i = 0; i < 64; ++i) many += (i ? ", s" : "s") + std::to_string(i);
  many += "\n controls v\n";
  for (int i = 0; i < 64; ++i) many += " s" + std::to_string(i) + "' = v\n";
  many += "}\n";
  EXPECT_NE(ErrorOf(many + "atom a u = (v = 1) for 1\nplan { a }\n").find("at most 64 states and controls"),
            std::string::npos);
}

TEST(DeclaredModel, DubinsTurnHasClosedFormPoses) {
  const Program p = LoadProgram((kCases / "plans" / "dubins_turn.mdle").string());
  const ExecutionResult r = Execute(p);
  ASSERT_EQ(r.atoms.size(), 3u);
  // Left quarter turn of radius 1 to (1, 1) facing north, 3 m north, then a
  // right turn about (2, 4): x = 2 - cos(s) reaches 2.5 at s = 2 pi / 3.
  EXPECT_NEAR(r.atoms[0].x_end[0], 1.0, 1e-9);
  EXPECT_NEAR(r.atoms[0].x_end[1], 1.0, 1e-9);
  EXPECT_NEAR(r.atoms[1].x_end[1], 4.0, 1e-9);
  EXPECT_EQ(r.atoms[2].ended_by, EndedBy::kInterrupt);
  EXPECT_NEAR(r.atoms[2].duration, 2 * std::numbers::pi / 3, 1e-9);
  EXPECT_NEAR(r.final_state[0], 2.5, 1e-9);
  EXPECT_NEAR(r.final_state[1], 4 + std::sqrt(3.0) / 2, 1e-9);
  EXPECT_NEAR(r.final_state[2], -std::numbers::pi / 6, 1e-9);
}

TEST(DeclaredModel, SecondOrderUnicycleCruisesAndBrakes) {
  const Program p = LoadProgram((kCases / "plans" / "unicycle2_cruise.mdle").string());
  const ExecutionResult r = Execute(p);
  ASSERT_EQ(r.atoms.size(), 3u);
  // x = t^2 / 2 to 0.5 at v = 1, cruise to x = 3 (2.5 s), brake over 0.5 m.
  EXPECT_NEAR(r.atoms[1].duration, 2.5, 1e-9);
  EXPECT_EQ(r.atoms[1].ended_by, EndedBy::kInterrupt);
  EXPECT_NEAR(r.final_state[0], 3.5, 1e-9);
  EXPECT_NEAR(r.final_state[3], 0.0, 1e-9);
}

TEST(DeclaredModel, DiffDriveSquareCloses) {
  const Program p = LoadProgram((kCases / "plans" / "diffdrive_square.mdle").string());
  const ExecutionResult r = Execute(p);
  EXPECT_NEAR(r.atoms[0].x_end[0], 1.0, 1e-9);  // r / 2 (wl + wr) = 1 m/s for 1 s
  EXPECT_NEAR(r.final_state[0], 0.0, 1e-9);
  EXPECT_NEAR(r.final_state[1], 0.0, 1e-9);
  EXPECT_NEAR(r.final_state[2], 2 * std::numbers::pi, 1e-9);
}

TEST(DeclaredModel, TrailerAlignsWhereTheClosedFormSays) {
  const Program p = LoadProgram((kCases / "plans" / "trailer_align.mdle").string());
  const auto& m = static_cast<const DeclaredModel&>(*p.model);
  EXPECT_EQ(m.parameters()[0].second, 0.8);  // overridden in the importing program
  const ExecutionResult r = Execute(p);
  ASSERT_EQ(r.atoms.size(), 3u);
  // Straight from psi = theta: the trailer stays in line.
  EXPECT_NEAR(r.atoms[0].x_end[3], 0.0, 1e-12);
  // The arc against an independent RK4 of the written flow.
  const auto arc = Rk4(m, r.atoms[1].x_start, {1.0, 0.5}, 2.0, 4000);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(r.atoms[1].x_end[i], arc[i], 1e-9) << i;
  // At fixed theta, e = theta - psi obeys e' = -(v / d) sin(e): tan(e / 2)
  // decays as exp(-v t / d), so e reaches 0.05 at t = d ln(tan(e0 / 2) / tan(0.025)).
  const double e0 = r.atoms[2].x_start[2] - r.atoms[2].x_start[3];
  const double t = 0.8 * std::log(std::tan(e0 / 2) / std::tan(0.025));
  EXPECT_EQ(r.atoms[2].ended_by, EndedBy::kInterrupt);
  EXPECT_NEAR(r.atoms[2].duration, t, 1e-8);
  EXPECT_NEAR(r.final_state[2] - r.final_state[3], 0.05, 1e-8);
}

TEST(DeclaredModel, RetraceReturnsADriftlessModelAndRefusesDrift) {
  {
    const Program p = LoadProgram((kCases / "plans" / "trailer_align.mdle").string());
    const ExecutionResult r = Execute(p, ForRetrace({}));
    const ExecutionResult back = Execute(Retrace(p, r), RetraceOptions({}));
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(back.final_state[i], p.start[i], 1e-9) << i;
  }
  for (const char* plan : {"dubins_turn.mdle", "unicycle2_cruise.mdle"}) {
    const Program p = LoadProgram((kCases / "plans" / plan).string());
    const ExecutionResult r = Execute(p);
    try {
      Retrace(p, r);
      ADD_FAILURE() << plan << ": retrace accepted a model with drift";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("control-affine with drift"), std::string::npos) << e.what();
    }
  }
  const Program g = ParseProgramText(
      "model g {\n state x, y, theta\n controls v, omega\n x' = v^3\n y' = 0\n theta' = omega\n}\n"
      "atom a u = (v = 1, omega = 0) for 1\nplan { a }\n",
      "g.mdle");
  const ExecutionResult r = Execute(g);
  EXPECT_NEAR(r.final_state[0], 1.0, 1e-9);
  EXPECT_THROW(Retrace(g, r), InputError);
}

// Retrace as the paper means it: the recorded controls reversed in time and
// negated. State feedback, time-varying controls, the car and a declared
// four-state model return to the start within 1e-9; atoms stay separate.
TEST(Retrace, RecordedControlsReturnToTheStart) {
  struct Row {
    std::string name, text;
  };
  const std::vector<Row> rows = {
      {"state feedback", Slurp(kCases / "plans" / "heading_feedback.mdle")},
      {"car", Slurp(kCases / "plans" / "car_alphabet.mdle")},
      {"declared trailer", Slurp(kCases / "plans" / "trailer_align.mdle")},
      {"time-varying",
       "model unicycle\natom wave u = (v = 1 + 0.5 * sin(3 * t), omega = cos(t) - 0.3 * theta) for 4\n"
       "atom spiral u = (v = 0.2 * t, omega = 1 / (1 + x * x)) until y > 1.5 for 6\nplan { wave spiral wave(-0.5, 0.7) }\n"},
      {"declared feedback",
       "model trailer(d = 0.6) from \"" + (kCases / "models" / "trailer.mdle").string() + "\"\n"
       "atom steer u = (v = 1, omega = -1.5 * (theta - 0.8) + 0.5 * sin(psi)) until abs(theta - psi) < 0.1 for 8\n"
       "atom back u = (v = -0.5, omega = 0.3 * psi) for 2\nplan { steer back steer(1, 0.5) }\n"},
  };
  for (const Row& row : rows) {
    SCOPED_TRACE(row.name);
    const Program p = ParseProgramText(row.text, (kCases / "plans" / "x.mdle").string());
    const ExecutionResult forward = Execute(p, ForRetrace({}));
    const Program back = Retrace(p, forward);
    int ran = 0;
    for (const auto& a : forward.atoms) ran += a.duration > 0;
    ASSERT_EQ(back.plan.behaviours.size(), 1u);
    EXPECT_EQ(static_cast<int>(back.plan.behaviours[0].items.size()), ran);  // atoms stay separate
    const ExecutionResult r = Execute(back, RetraceOptions({}));
    for (std::size_t i = 0; i < p.start.size(); ++i) EXPECT_NEAR(r.final_state[i], p.start[i], 1e-9) << i;
  }
}

TEST(DeclaredModel, JsonAndTextRoundTrip) {
  const Program p = LoadProgram((kCases / "plans" / "trailer_align.mdle").string());
  const auto json = ProgramToJson(p);
  EXPECT_EQ(json["model"]["name"], "trailer");
  EXPECT_EQ(json["model"]["parameters"]["d"], 0.8);
  EXPECT_EQ(json["model"]["flow"]["psi"], "v / d * sin(theta - psi)");
  const Program q = ProgramFromJson(json, "j.json");
  EXPECT_EQ(FormatProgram(q), FormatProgram(p));
  EXPECT_EQ(ProgramToJson(ParseProgramText(FormatProgram(p), "t.mdle")), json);
  // Position and heading survive too.
  const std::string text =
      "model pt {\n  state a, b\n  controls u, w\n  position b, a\n  a' = u\n  b' = w\n}\n"
      "atom go u = (u = 1, w = 0) for 1\nplan { go }\n";
  const Program r = ParseProgramText(text, "pt.mdle");
  EXPECT_EQ(r.model->position().value()[0], 1);
  EXPECT_EQ(r.model->heading(), -1);
  EXPECT_EQ(ProgramToJson(ProgramFromJson(ProgramToJson(r), "x.json")), ProgramToJson(r));
  EXPECT_NE(FormatProgram(r).find("position b, a"), std::string::npos);
}

TEST(DeclaredModel, CompileWritesTheDeclaredFlows) {
  const Program p = LoadProgram((kCases / "plans" / "trailer_align.mdle").string());
  const auto j = AutomatonToJson(CompilePlan(p));
  const std::string flow = j["locations"][0]["flow"]["psi"];
  EXPECT_EQ(flow, "1 / 0.8 * sin(theta - psi)");
  const Program g = ParseProgramText(
      "model g {\n state x, y, theta\n controls v, omega\n x' = v^2 * cos(theta)\n y' = v^2 * sin(theta)\n"
      " theta' = omega\n}\natom a u = (v = 2, omega = 0.5 * x) for 1\nplan { a(0.5, 1) }\n",
      "g.mdle");
  const auto k = AutomatonToJson(CompilePlan(g));
  EXPECT_EQ(std::string(k["locations"][0]["flow"]["x"]), "1 ^ 2 * cos(theta)");
  EXPECT_EQ(std::string(k["locations"][0]["flow"]["theta"]), "0.5 * (0.5 * x)");
}

TEST(DeclaredModel, BadDeclarationsNameTheirPlace) {
  const std::string head = "model m {\n  state x, y, theta\n  controls v, omega\n";
  const std::string tail = "}\natom a u = (v = 1, omega = 0) for 1\nplan { a }\n";
  struct Row {
    std::string text, want;
  };
  const std::vector<Row> rows = {
      {head + "  x' = v\n  y' = 0\n  theta' = omega\n  q' = 1\n" + tail,
       "p.mdle:7:3: 'q' is not a state of model m"},
      {head + "  x' = v\n  theta' = omega\n" + tail, "p.mdle:2:12: state 'y' has no flow"},
      {"model m {\n  state x, y, x\n  controls v\n  x' = v\n  y' = 0\n}\n" + tail.substr(2),
       "p.mdle:2:15: 'x' used twice"},
      {head + "  x' = v\n  y' = 0\n  theta' = 0\n" + tail, "p.mdle:3:15: control 'omega' is used by no flow"},
      {head + "  x' = v * cosh(theta)\n  y' = 0\n  theta' = omega\n" + tail, "p.mdle:4:12: unknown function 'cosh'"},
      {head + "  x' = v * k\n  y' = 0\n  theta' = omega\n" + tail, "p.mdle:4:12: unknown variable 'k'"},
      {head + "  x' = v / x\n  y' = 0\n  theta' = omega\n" + tail,
       "p.mdle:4:8: the flow of x divides by x, which is 0 at the start state"},
      {head + "  x' = v\n  x' = v\n  y' = 0\n  theta' = omega\n" + tail, "p.mdle:5:3: the flow of 'x' given twice"},
      {"model m {\n  state t, y\n  controls v\n  t' = v\n  y' = 0\n}\n", "p.mdle:2:9: 't' is reserved"},
      {head + "  x' = v\n  y' = 0\n  theta' = omega\n  heading psi\n" + tail,
       "p.mdle:7:3: the heading 'psi' is not a state of model m"},
      {head + "  x' = v\n  y' = 0\n  theta' = omega\n" + "atom a u = (v = 1, omega = 0) for 1\nplan { a }\n",
       "p.mdle:7:1: expected '}' closing model m (opened at 1:9) before 'atom'"},
      {"model m from \"no_such_model.mdle\"\natom a u = (v = 1) for 1\nplan { a }\n",
       "p.mdle:1:14: model file 'no_such_model.mdle' does not exist"},
      {"model m(d = 1) {\n  state x\n  controls v\n  x' = v\n}\natom a u = (v = 1) for 1\nplan { a }\n", ""},
      {"model m(k = 1) from \"x.mdle\"\n", "p.mdle:1:21: model file 'x.mdle' does not exist"},
  };
  for (const Row& r : rows) {
    SCOPED_TRACE(r.text);
    const std::string got = ErrorOf(r.text);
    if (r.want.empty()) {
      EXPECT_EQ(got, "(no error)");
    } else {
      EXPECT_EQ(got.rfind(r.want, 0), 0u) << "got: " << got;
    }
  }
}

TEST(DeclaredModel, ModelFilesImportAndRefuseToIncludeThemselves) {
  const fs::path dir = fs::temp_directory_path() / ("mdle_models_" + std::to_string(::getpid()));
  fs::create_directories(dir / "sub");
  std::ofstream(dir / "sub" / "bot.mdle") << "model bot(k = 2) {\n state x, y\n controls v\n x' = k * v\n y' = 0\n}\n";
  std::ofstream(dir / "alias.mdle") << "model bot(k = 3) from \"sub/bot.mdle\"\n";
  std::ofstream(dir / "self.mdle") << "model s from \"self.mdle\"\n";
  std::ofstream(dir / "a.mdle") << "model s from \"b.mdle\"\n";
  std::ofstream(dir / "b.mdle") << "model s from \"a.mdle\"\n";
  std::ofstream(dir / "wrong.mdle") << "model other {\n state x\n controls v\n x' = v\n}\n";
  const std::string plan = "atom a u = (v = 1) for 1\nplan { a }\n";
  const std::string prog = (dir / "prog.mdle").string();
  const Program p = ParseProgramText("model bot from \"alias.mdle\"\n" + plan, prog);
  EXPECT_NEAR(Execute(p).final_state[0], 3.0, 1e-12);
  const Program q = ParseProgramText("model bot(k = 0.5) from \"alias.mdle\"\n" + plan, prog);
  EXPECT_NEAR(Execute(q).final_state[0], 0.5, 1e-12);
  auto error = [&](const std::string& text) {
    try {
      ParseProgramText(text, prog);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(error("model s from \"self.mdle\"\n" + plan).find("self.mdle:1:14: model file 'self.mdle' includes itself"),
            std::string::npos);
  EXPECT_NE(error("model s from \"a.mdle\"\n" + plan).find("includes itself"), std::string::npos);
  EXPECT_NE(error("model bot from \"wrong.mdle\"\n" + plan).find("declares model 'other', not 'bot'"),
            std::string::npos);
  EXPECT_NE(error("model bot(q = 1) from \"alias.mdle\"\n" + plan).find("prog.mdle:1:11: model bot has no parameter 'q'"),
            std::string::npos);
  EXPECT_TRUE(IsModelText(Slurp(dir / "sub" / "bot.mdle"), "bot.mdle"));
  EXPECT_FALSE(IsModelText("model bot from \"alias.mdle\"\n" + plan, prog));
  fs::remove_all(dir);
}

TEST(DeclaredModel, JsonBadInputNamesTheField) {
  auto error = [](const std::string& model) {
    try {
      ParseProgramJson(R"({"format": "mdle-plan/1", "model": )" + model +
                           R"(, "alphabet": {"a": {"u": ["1"], "T": 1}}, "plan": [[{"atom": "a"}]]})",
                       "f.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(error(R"({"name": "m", "state": ["x"], "controls": ["v"], "flow": {"x": "v"}})"), "(no error)");
  EXPECT_NE(error(R"({"name": "m", "state": ["x"], "controls": ["v"], "flow": {"x": "v", "q": "1"}})")
                .find("f.json: model.flow.q: 'q' is not a state of model m"),
            std::string::npos);
  EXPECT_NE(error(R"({"name": "m", "state": ["x"], "controls": ["v"], "flow": {}})")
                .find("f.json: model.flow: state 'x' has no flow"),
            std::string::npos);
  EXPECT_NE(error(R"({"name": "m", "state": ["x"], "controls": ["v"], "flow": {"x": "v * k"}})")
                .find("f.json: model.flow.x"),
            std::string::npos);
  EXPECT_NE(error(R"({"name": "m", "state": ["x", "x"], "controls": ["v"], "flow": {"x": "v"}})")
                .find("f.json: model.state[1]: 'x' used twice"),
            std::string::npos);
  EXPECT_NE(error(R"({"name": "m", "state": ["x"], "controls": ["v"], "flow": {"x": "v"}, "wings": 2})")
                .find("wings"),
            std::string::npos);
}

}  // namespace
}  // namespace mdle::automata
