#include "automata/plan.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace mdle::automata {
namespace {

Atom MakeAtom(const std::string& name, const std::vector<std::string>& u, const std::string& interrupt,
              double T, const Model& model = Unicycle()) {
  const PlanSlots slots(model);
  Atom a;
  a.name = name;
  for (const auto& text : u) a.u.push_back(Expression::Parse(text, slots.table));
  if (!interrupt.empty()) a.interrupt = Expression::Parse(interrupt, slots.table);
  a.T = T;
  return a;
}

std::string AddError(Alphabet& alphabet, Atom atom) {
  try {
    alphabet.Add(std::move(atom));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// The slot layout is [t, state..., eye, body, tail, ofd].
TEST(PlanSlots, LayoutForBothModels) {
  const PlanSlots u{Unicycle()};
  EXPECT_EQ(u.t, 0);
  EXPECT_EQ(u.state, 1);
  EXPECT_EQ(u.num_states, 3);
  EXPECT_EQ(u.eye, 4);
  EXPECT_EQ(u.ofd, 7);
  EXPECT_EQ(u.size, 8);
  EXPECT_EQ(u.table.names(),
            (std::vector<std::string>{"t", "x", "y", "theta", "eye", "body", "tail", "ofd"}));
  const PlanSlots c{Car()};
  EXPECT_EQ(c.table.Find("phi"), 4);
  EXPECT_EQ(c.eye, 5);
  EXPECT_EQ(c.size, 9);
  EXPECT_TRUE(c.UsesSensors(Expression::Parse("ofd < 1 && x > 0", c.table)));
  EXPECT_FALSE(c.UsesSensors(Expression::Parse("phi + t", c.table)));
  EXPECT_TRUE(c.UsesState(Expression::Parse("phi + t", c.table)));
}

// The alphabet rejects a scaling: same interrupt, U_j = a U_i (any a != 0), T_j = b T_i.
TEST(Alphabet, RejectsScalings) {
  Alphabet alphabet;
  alphabet.Add(MakeAtom("fwd", {"1", "0.5"}, "eye < 0.3", 2.0));
  // Constant factor, negative, written as a division, different T.
  for (const auto& u : std::vector<std::vector<std::string>>{
           {"2", "1"}, {"-1", "-0.5"}, {"0.5 / 0.25", "1 / 1"}, {"3 * 1", "1.5"}}) {
    const std::string error = AddError(alphabet, MakeAtom("copy", u, "eye < 0.3", 7.0));
    EXPECT_NE(error.find("is a scaling"), std::string::npos) << u[0] << ": " << error;
    EXPECT_NE(error.find("'fwd'"), std::string::npos) << error;
  }
  EXPECT_NE(AddError(alphabet, MakeAtom("copy", {"2", "1"}, "eye < 0.3", 1.0)).find("alpha = 2, beta = 0.5"),
            std::string::npos);
  // Not scalings: another interrupt, another direction in control space.
  EXPECT_EQ(AddError(alphabet, MakeAtom("fwd_far", {"2", "1"}, "eye < 0.6", 1.0)), "");
  EXPECT_EQ(AddError(alphabet, MakeAtom("curve", {"1", "0.6"}, "eye < 0.3", 1.0)), "");
  EXPECT_EQ(AddError(alphabet, MakeAtom("free", {"1", "0.5"}, "", 1.0)), "");
  EXPECT_EQ(alphabet.size(), 4);
}

// Feedback controls: a scaling is decided on the expressions (constant *
// the same core), never by sampling; what cannot be shown is accepted.
TEST(Alphabet, FeedbackScalingsAreDecidedOnTheExpressions) {
  Alphabet alphabet;
  alphabet.Add(MakeAtom("track", {"x + y", "-sin(theta) * t"}, "", 1.0));
  EXPECT_NE(AddError(alphabet, MakeAtom("t2", {"2 * (x + y)", "-2 * (sin(theta) * t)"}, "", 3.0))
                .find("alpha = 2"),
            std::string::npos);
  EXPECT_NE(AddError(alphabet, MakeAtom("t3", {"(x + y) / -4", "sin(theta) * t / 4"}, "", 3.0))
                .find("is a scaling"),
            std::string::npos);
  EXPECT_EQ(AddError(alphabet, MakeAtom("t4", {"x + y", "sin(theta) * t"}, "", 1.0)), "");
  EXPECT_EQ(AddError(alphabet, MakeAtom("t5", {"x + y", "-sin(theta) * ofd"}, "", 1.0)), "");
  // Equal up to a factor, but not as constant * the same expression: undecided, accepted.
  EXPECT_EQ(AddError(alphabet, MakeAtom("t6", {"2 * x + 2 * y", "-2 * (t * sin(theta))"}, "", 3.0)), "");
  EXPECT_EQ(AddError(alphabet, MakeAtom("t7", {"y + x", "-sin(theta) * t"}, "", 3.0)), "");
  EXPECT_TRUE(IsScalingOf(MakeAtom("a", {"ofd", "eye"}, "", 1), MakeAtom("b", {"ofd * 3", "3 * eye"}, "", 4)));
  EXPECT_FALSE(IsScalingOf(MakeAtom("a", {"ofd", "eye"}, "", 1), MakeAtom("b", {"ofd * 3", "0"}, "", 4)));
  // alpha = 0 is no scaling.
  EXPECT_FALSE(IsScalingOf(MakeAtom("a", {"1", "1"}, "", 1), MakeAtom("b", {"0", "0"}, "", 1)));
  // Decimal constants compare as written; a ratio off by 1e-13 is another atom.
  EXPECT_TRUE(IsScalingOf(MakeAtom("a", {"1", "0.1"}, "", 1), MakeAtom("b", {"3", "0.3"}, "", 1)));
  EXPECT_FALSE(IsScalingOf(MakeAtom("a", {"1", "1"}, "", 1), MakeAtom("b", {"1", "1.0000000000001"}, "", 1)));
}

// Against a second, constructive oracle: b is built from a's cores either as
// c * core (in one of several spellings, a true scaling) or with one core or
// one factor changed (not a scaling); IsScalingOf must say which, on
// thousands of random pairs.
TEST(Alphabet, ScalingAgreesWithConstruction) {
  const std::vector<std::string> cores = {"x",         "theta - 1", "sin(theta) * t", "min(1, max(0, 6 - x))",
                                          "eye / (1 + ofd)", "abs(y) + x * x", "cos(t)", "exp(-x)"};
  std::mt19937 rng(15);
  std::uniform_int_distribution<int> pick(0, static_cast<int>(cores.size()) - 1), form(0, 4), coin(0, 1);
  std::uniform_int_distribution<int> num(-9, 9);
  int yes = 0, no = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const int c0 = pick(rng), c1 = pick(rng);
    int k = num(rng);
    if (k == 0) k = 2;
    const double ca = 1 + 0.5 * std::abs(num(rng));
    const std::string a0 = FormatNumber(ca) + " * (" + cores[c0] + ")", a1 = "(" + cores[c1] + ")";
    auto scaled = [&](const std::string& e, int f) {
      const std::string kk = std::to_string(k);
      switch (f) {
        case 0: return kk + " * " + e;
        case 1: return e + " * " + kk;
        case 2: return e + " / (1 / " + kk + ")";
        case 3: return "-(" + e + ") * " + std::to_string(-k);
        default: return "(" + kk + " * 2) * " + e + " / 2";
      }
    };
    std::string b0 = scaled(a0, form(rng)), b1 = scaled(a1, form(rng));
    const bool scaling = coin(rng) == 1;
    if (!scaling) {
      if (coin(rng)) {
        b1 = scaled("(" + cores[(c1 + 1) % cores.size()] + ")", form(rng));  // another core
      } else {
        b1 = std::to_string(k + 1) + " * " + a1;  // another factor
      }
    }
    SCOPED_TRACE(a0 + " ; " + a1 + "  vs  " + b0 + " ; " + b1);
    const Atom a = MakeAtom("a", {a0, a1}, "", 1.0), b = MakeAtom("b", {b0, b1}, "", 2.0);
    EXPECT_EQ(IsScalingOf(a, b), scaling);
    (scaling ? yes : no)++;
  }
  EXPECT_GT(yes, 1000);
  EXPECT_GT(no, 1000);
}

// Controls that agree near the origin and differ far from it are no
// scalings (a numerical test once sampled the state in [-3, 3] only);
// constant * the same control still is.
TEST(Alphabet, ThresholdsFarFromTheOriginAreSeen) {
  for (const char* slow : {"0.2 + 0.8 * min(1, max(0, 6 - x))", "0.2 + 0.8 * min(1, max(0, 60 - x))",
                           "1 + min(1, max(0, x - 25))", "1 + min(1, max(0, abs(theta) - 10))",
                           "1 - 0.5 * min(1, max(0, t - 50))", "1 + min(1, max(0, -200 - y))"}) {
    Alphabet alphabet;
    alphabet.Add(MakeAtom("go", {"1", "0"}, "", 5.0));
    EXPECT_EQ(AddError(alphabet, MakeAtom("slow", {slow, "0"}, "", 10.0)), "") << slow;
  }
  Alphabet alphabet;
  alphabet.Add(MakeAtom("go", {"1 + x * x", "0"}, "", 5.0));
  EXPECT_NE(AddError(alphabet, MakeAtom("fast", {"2 * (1 + x * x)", "0"}, "", 10.0)).find("alpha = 2"),
            std::string::npos);
  EXPECT_NE(AddError(alphabet, MakeAtom("far", {"(1 + x * x) * -1e3", "0"}, "", 1.0)).find("is a scaling"),
            std::string::npos);
}

// Names are unique, timers positive and finite; Find looks atoms up by name.
TEST(Alphabet, NamesAndTimers) {
  Alphabet alphabet;
  EXPECT_EQ(alphabet.Add(MakeAtom("a", {"1", "0"}, "", 1.0)), 0);
  EXPECT_NE(AddError(alphabet, MakeAtom("a", {"0", "1"}, "", 1.0)).find("defined twice"), std::string::npos);
  EXPECT_NE(AddError(alphabet, MakeAtom("b", {"0", "1"}, "", 0.0)).find("positive and finite"),
            std::string::npos);
  EXPECT_NE(AddError(alphabet, MakeAtom("b", {"0", "1"}, "", -1.0)).find("positive"), std::string::npos);
  EXPECT_NE(AddError(alphabet, MakeAtom("b", {"0", "1"}, "", std::nan(""))).find("positive"),
            std::string::npos);
  EXPECT_EQ(alphabet.Find("a"), 0);
  EXPECT_EQ(alphabet.Find("b"), -1);
}

Program SmallProgram() {
  Program p;
  p.model = std::make_shared<Unicycle>();
  p.start = {0, 0, 0};
  p.file = "p.json";
  p.alphabet.Add(MakeAtom("go", {"1", "0"}, "", 1.0));
  Behaviour b;
  BehaviourItem item;
  item.atom.atom = 0;
  b.items.push_back(item);
  p.plan.behaviours.push_back(b);
  return p;
}

std::string ValidateError(const Program& p) {
  try {
    Validate(p);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Validate names the field of each bad value.
TEST(Validate, NamesTheBadField) {
  EXPECT_EQ(ValidateError(SmallProgram()), "");
  Program p = SmallProgram();
  p.start = {0, 0};
  EXPECT_NE(ValidateError(p).find("start"), std::string::npos);
  p = SmallProgram();
  p.start[1] = std::nan("");
  EXPECT_NE(ValidateError(p).find("start[1]"), std::string::npos);
  p = SmallProgram();
  p.lambda = -0.1;
  EXPECT_NE(ValidateError(p).find("lambda"), std::string::npos);
  p = SmallProgram();
  p.plan.behaviours[0].items[0].atom.beta = 0;
  EXPECT_NE(ValidateError(p).find("beta"), std::string::npos);
  p = SmallProgram();
  p.plan.behaviours[0].items[0].atom.alpha = std::numeric_limits<double>::infinity();
  EXPECT_NE(ValidateError(p).find("alpha"), std::string::npos);
  p = SmallProgram();
  p.plan.behaviours[0].items[0].atom.atom = 3;
  EXPECT_NE(ValidateError(p).find("unknown atom"), std::string::npos);
  p = SmallProgram();
  p.plan.behaviours.clear();
  EXPECT_NE(ValidateError(p).find("empty plan"), std::string::npos);
  p = SmallProgram();
  p.plan.behaviours[0].T = -2.0;
  EXPECT_NE(ValidateError(p).find("plan[0].T"), std::string::npos);
  p = SmallProgram();
  p.u_max = {1.0};
  EXPECT_NE(ValidateError(p).find("u_max"), std::string::npos);
  // One control per model input: a car atom on a unicycle has too many.
  p = SmallProgram();
  Atom three = MakeAtom("three", {"1", "0"}, "", 1.0);
  three.u.push_back(Expression::Constant(1));
  p.alphabet.Add(three);
  EXPECT_NE(ValidateError(p).find("has 3 controls"), std::string::npos);
  // An expression read against another model's variables.
  p = SmallProgram();
  p.alphabet.Add(MakeAtom("steer", {"phi", "0"}, "", 1.0, Car()));
  EXPECT_NE(ValidateError(p).find("variables the model does not have"), std::string::npos);
}

// |pi| as written counts nested atoms.
TEST(Plan, CountAtomsWithNesting) {
  Program p = SmallProgram();
  Behaviour inner = p.plan.behaviours[0];
  inner.items.push_back(inner.items[0]);
  BehaviourItem nested;
  nested.behaviour = std::make_shared<Behaviour>(inner);
  p.plan.behaviours[0].items.push_back(nested);
  p.plan.behaviours.push_back(inner);
  EXPECT_EQ(CountAtoms(p.plan), 1 + 2 + 2);
  EXPECT_EQ(ValidateError(p), "");
}

}  // namespace
}  // namespace mdle::automata
