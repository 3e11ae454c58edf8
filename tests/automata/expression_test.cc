#include "automata/expression.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace mdle::automata {
namespace {

const VariableTable& Table() {
  static const VariableTable table({"t", "x", "y", "theta", "eye"});
  return table;
}

double Eval(const std::string& text, std::vector<double> values = {0.5, 2.0, -3.0, 0.25, 1.5}) {
  return Expression::Parse(text, Table()).Evaluate<double>(values);
}

InputError ParseError(const std::string& text, const SourceLocation& origin) {
  try {
    Expression::Parse(text, Table(), origin);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for " << text;
  return InputError({}, "");
}

// Operators, precedence and functions evaluate as DESIGN.md lists them.
TEST(Expression, EvaluatesWithPrecedence) {
  EXPECT_DOUBLE_EQ(Eval("1 + 2 * 3"), 7);
  EXPECT_DOUBLE_EQ(Eval("(1 + 2) * 3"), 9);
  EXPECT_DOUBLE_EQ(Eval("2 ^ 3 ^ 2"), 512);    // right-associative
  EXPECT_DOUBLE_EQ(Eval("-x ^ 2"), -4);        // -(x^2)
  EXPECT_DOUBLE_EQ(Eval("x - y - 1"), 4);      // left-associative
  EXPECT_DOUBLE_EQ(Eval("x / 4 / 2"), 0.25);
  EXPECT_DOUBLE_EQ(Eval("x > 1 && y < 0"), 1);
  EXPECT_DOUBLE_EQ(Eval("x > 3 || !(y < 0)"), 0);
  EXPECT_DOUBLE_EQ(Eval("x == 2 && x != 3 && x >= 2 && x <= 2"), 1);
  EXPECT_DOUBLE_EQ(Eval("hypot(3, 4) + min(x, y) + max(x, y) + abs(y)"), 5 - 3 + 2 + 3);
  EXPECT_DOUBLE_EQ(Eval("atan2(1, 1)"), std::numbers::pi / 4);
  EXPECT_DOUBLE_EQ(Eval("sqrt(16) + exp(0) + log(1) + pow(2, 5)"), 4 + 1 + 0 + 32);
  EXPECT_DOUBLE_EQ(Eval("sin(pi / 2) + cos(0) + tan(0)"), 2);
  EXPECT_DOUBLE_EQ(Eval("t * eye + theta"), 0.5 * 1.5 + 0.25);
  EXPECT_DOUBLE_EQ(Eval("true + false"), 1);
}

// Parse errors carry the line and column inside the source file.
TEST(Expression, ParseErrorsCarryLineAndColumn) {
  const SourceLocation origin{"plan.mdle", 3, 5, ""};
  InputError e = ParseError("x + * y", origin);
  EXPECT_EQ(e.where().line, 3);
  EXPECT_EQ(e.where().column, 9);
  EXPECT_EQ(std::string(e.what()).rfind("plan.mdle:3:9: ", 0), 0u) << e.what();
  e = ParseError("x +\n  speed", origin);
  EXPECT_EQ(e.where().line, 4);
  EXPECT_EQ(e.where().column, 3);
  EXPECT_NE(e.message().find("unknown variable 'speed'"), std::string::npos) << e.message();
  e = ParseError("sin(x, y)", origin);
  EXPECT_NE(e.message().find("sin takes 1 argument, got 2"), std::string::npos) << e.message();
  e = ParseError("foo(x)", origin);
  EXPECT_NE(e.message().find("unknown function 'foo'"), std::string::npos);
  e = ParseError("(x + 1", origin);
  EXPECT_EQ(e.where().column, 5);
  EXPECT_NE(e.message().find("unclosed"), std::string::npos);
  e = ParseError("x = 1", origin);
  EXPECT_NE(e.message().find("'=='"), std::string::npos);
  e = ParseError("", origin);
  EXPECT_NE(e.message().find("empty"), std::string::npos);
  // Without a line (a JSON field) the error points inside the text.
  e = ParseError("x & y", SourceLocation{"p.json", 0, 0, "alphabet.a.interrupt"});
  EXPECT_NE(std::string(e.what()).find("p.json: alphabet.a.interrupt"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("character 3"), std::string::npos) << e.what();
  // Nesting beyond the limit is an error, not a stack overflow.
  EXPECT_THROW(Expression::Parse(std::string(1000, '(') + "x" + std::string(1000, ')'), Table()),
               InputError);
}

// A random fully parenthesised expression over the whole grammar.
std::string RandomText(std::mt19937& rng, int depth) {
  std::uniform_int_distribution<int> pick(0, 99);
  const int r = pick(rng);
  if (depth <= 0 || r < 20) {
    static const char* leaves[] = {"t", "x", "y", "theta", "eye", "2", "0.5", "1e-07",
                                   "(-3)", "1e+20", "0.1", "pi"};
    return leaves[std::uniform_int_distribution<int>(0, 11)(rng)];
  }
  if (r < 30) return std::string(r % 2 ? "-" : "!") + "(" + RandomText(rng, depth - 1) + ")";
  if (r < 45) {
    static const char* f1[] = {"sin", "cos", "tan", "sqrt", "abs", "exp", "log"};
    static const char* f2[] = {"atan2", "min", "max", "hypot", "pow"};
    if (r % 2) return std::string(f1[r % 7]) + "(" + RandomText(rng, depth - 1) + ")";
    return std::string(f2[r % 5]) + "(" + RandomText(rng, depth - 1) + ", " + RandomText(rng, depth - 1) + ")";
  }
  static const char* ops[] = {"+", "-", "*", "/", "^", "<", "<=", ">", ">=", "==", "!=", "&&", "||"};
  return "(" + RandomText(rng, depth - 1) + ") " + ops[r % 13] + " (" + RandomText(rng, depth - 1) + ")";
}

bool SameTree(const Expression& a, int i, const Expression& b, int j) {
  const auto& n = a.nodes()[i];
  const auto& m = b.nodes()[j];
  if (n.op != m.op) return false;
  if (n.op == Op::kConstant) return n.value == m.value && std::signbit(n.value) == std::signbit(m.value);
  if (n.op == Op::kVariable) return n.slot == m.slot;
  if ((n.a >= 0) != (m.a >= 0) || (n.b >= 0) != (m.b >= 0)) return false;
  if (n.a >= 0 && !SameTree(a, n.a, b, m.a)) return false;
  return n.b < 0 || SameTree(a, n.b, b, m.b);
}

// Printing round trip: Parse(ToString(e)) is the same AST as e, for random ASTs.
TEST(Expression, PrintingRoundTripsRandomTrees) {
  std::mt19937 rng(2024);
  const std::vector<double> values{0.3, 1.1, -0.7, 2.0, 0.9};
  for (int k = 0; k < 3000; ++k) {
    const std::string text = RandomText(rng, 1 + k % 6);
    const Expression e = Expression::Parse(text, Table());
    const std::string printed = e.ToString();
    const Expression back = Expression::Parse(printed, Table());
    ASSERT_TRUE(SameTree(e, e.root(), back, back.root())) << text << "\n printed: " << printed
                                                          << "\n reprinted: " << back.ToString();
    EXPECT_EQ(back.ToString(), printed);
    EXPECT_TRUE(back == e);
    const double v1 = e.Evaluate<double>(values), v2 = back.Evaluate<double>(values);
    EXPECT_TRUE(v1 == v2 || (std::isnan(v1) && std::isnan(v2))) << text;
  }
}

// Canonical text has minimal parentheses.
TEST(Expression, CanonicalText) {
  auto canon = [](const std::string& s) { return Expression::Parse(s, Table()).ToString(); };
  EXPECT_EQ(canon("((x)+(y*2))"), "x + y * 2");
  EXPECT_EQ(canon("x-(y-1)"), "x - (y - 1)");
  EXPECT_EQ(canon("(x^y)^2"), "(x ^ y) ^ 2");
  EXPECT_EQ(canon("x^(y^2)"), "x ^ y ^ 2");
  EXPECT_EQ(canon("-(x*y)"), "-(x * y)");
  EXPECT_EQ(canon("(-2)^2"), "(-2) ^ 2");
  EXPECT_EQ(canon("!(x<1)&&eye>=0.3"), "!(x < 1) && eye >= 0.3");
  EXPECT_EQ(canon("ln(fabs(x))"), "log(abs(x))");
}

// The margin of a condition: positive where it holds, its zero crossing where it starts to.
TEST(Expression, MarginOfConditions) {
  const std::vector<double> v{0.0, 2.0, -3.0, 0.25, 1.5};
  auto margin = [&](const std::string& s) { return Expression::Parse(s, Table()).Margin<double>(v); };
  EXPECT_DOUBLE_EQ(margin("x > 1.5"), 0.5);
  EXPECT_DOUBLE_EQ(margin("x < 1.5"), -0.5);
  EXPECT_DOUBLE_EQ(margin("eye <= 1"), -0.5);
  EXPECT_DOUBLE_EQ(margin("x > 1 && y > -4"), 1.0);
  EXPECT_DOUBLE_EQ(margin("x > 5 || y > -3.5"), 0.5);
  EXPECT_DOUBLE_EQ(margin("!(x > 1)"), -1.0);
  EXPECT_DOUBLE_EQ(margin("x == 2.5"), -0.5);
  EXPECT_LT(Expression().Margin<double>(v), 0.0);  // no interrupt never holds
}

// Uses, UsesAny, IsConstant and IsCondition read the AST.
TEST(Expression, VariableUse) {
  const Expression e = Expression::Parse("x * sin(t) < eye", Table());
  EXPECT_TRUE(e.Uses(0));
  EXPECT_TRUE(e.Uses(4));
  EXPECT_FALSE(e.Uses(2));
  EXPECT_TRUE(e.UsesAny(1, 3));
  EXPECT_FALSE(e.UsesAny(2, 4));
  EXPECT_TRUE(e.IsCondition());
  EXPECT_FALSE(e.IsConstant());
  const Expression c = Expression::Parse("2 * pi - 1", Table());
  EXPECT_TRUE(c.IsConstant());
  EXPECT_FALSE(c.IsCondition());
  EXPECT_DOUBLE_EQ(Expression::Constant(4.5).Evaluate<double>({}), 4.5);
}

}  // namespace
}  // namespace mdle::automata
