// The parameter-expression evaluator of model files (src/model/expression.cpp):
// the grammar its doc comment documents,
//   expr = term {(+|-) term}; term = unary {(*|/) unary}; unary = (+|-) unary | power;
//   power = primary [^ unary]   ('^' right-associative, binds tighter than a leading minus),
// the functions and the constant pi, against values computed here by hand or by <cmath>;
// the same expressions through a model file's [derived] table; and the errors.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "../../src/model/expression.hpp"
#include "whirl/model.hpp"

namespace {

using whirl::detail::Expression;

constexpr double kPi = std::numbers::pi;
// Every case is a handful of correctly rounded operations: a few ulps.
constexpr double kUlps = 4e-16;

/// Symbols a = 3, b = -0.5, long_name_2 = 10.
const std::vector<double> kValues{3.0, -0.5, 10.0};
int resolve(std::string_view name) {
  if (name == "a") return 0;
  if (name == "b") return 1;
  if (name == "long_name_2") return 2;
  return -1;
}

double eval(const std::string& text) { return Expression::compile(text, resolve).evaluate(kValues); }

struct Case {
  const char* text;
  double expected;
};

TEST(Expression, PrecedenceAndAssociativity) {
  const Case cases[] = {
      {"1 + 2 * 3", 7.0},      {"(1 + 2) * 3", 9.0},  {"1 - 2 - 3", -4.0},     {"8 / 2 / 2", 2.0},
      {"2 * 3 + 4 * 5", 26.0}, {"-2^2", -4.0},        {"(-2)^2", 4.0},        {"2^3^2", 512.0},
      {"(2^3)^2", 64.0},       {"2^-1", 0.5},         {"-2^-2", -0.25},       {"2 * -3", -6.0},
      {"- -3", 3.0},           {"+3", 3.0},           {"2 * 3^2", 18.0},      {"2^2 * 3", 12.0},
      {"-a^2", -9.0},          {"a^b", std::pow(3.0, -0.5)}, {"6 / 3 * 2", 4.0}, {"1 - -1", 2.0},
      {"  7  ", 7.0},          {"1e3", 1000.0},       {"1.5e-3 * 2", 3e-3},   {".5 + 0.25", 0.75},
  };
  for (const auto& c : cases) EXPECT_NEAR(eval(c.text), c.expected, kUlps * std::abs(c.expected)) << c.text;
}

TEST(Expression, FunctionsAndPi) {
  const Case cases[] = {
      {"pi", kPi},
      {"2 * pi", 2.0 * kPi},
      {"sin(pi / 2)", 1.0},
      {"cos(pi)", -1.0},
      {"tan(pi / 4)", std::tan(kPi / 4)},
      {"asin(1)", kPi / 2},
      {"acos(0.5)", std::acos(0.5)},
      {"4 * atan(1)", kPi},
      {"sqrt(16)", 4.0},
      {"sqrt(abs(-16))", 4.0},
      {"exp(log(3))", std::exp(std::log(3.0))},
      {"abs(b)", 0.5},
      {"log(exp(2))", 2.0},
      {"sin(a)^2 + cos(a)^2", std::pow(std::sin(3.0), 2) + std::pow(std::cos(3.0), 2)},
      {"-sqrt(4)^2", -4.0},
  };
  for (const auto& c : cases) EXPECT_NEAR(eval(c.text), c.expected, 4 * kUlps * std::abs(c.expected)) << c.text;
}

TEST(Expression, SymbolsAndDependencies) {
  const Expression e = Expression::compile("a * a + long_name_2 / b", resolve);
  EXPECT_DOUBLE_EQ(e.evaluate(kValues), 9.0 - 20.0);
  EXPECT_EQ(e.dependencies(), (std::vector<int>{0, 2, 1}));  // each symbol once, in order of appearance
  EXPECT_EQ(e.text(), "a * a + long_name_2 / b");
  EXPECT_DOUBLE_EQ(e.evaluate({-1.0, 2.0, 4.0}), 1.0 + 2.0);  // re-evaluation with new values
  EXPECT_TRUE(Expression::compile("2 * pi", resolve).dependencies().empty());
  EXPECT_DOUBLE_EQ(Expression::constant(-3.25).evaluate({}), -3.25);
}

/// The message of the std::invalid_argument thrown by compiling `text`.
std::string compile_error(const std::string& text) {
  try {
    (void)Expression::compile(text, resolve);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  ADD_FAILURE() << "'" << text << "' compiled";
  return {};
}

TEST(Expression, SyntaxErrorsNameTheColumnAndTheToken) {
  struct Bad {
    const char* text;
    const char* fragment;
  };
  const Bad cases[] = {
      {"a + c", "unknown parameter 'c'"},
      {"a + c", "column 5"},
      {"foo(1)", "unknown function 'foo'"},
      {"a(2)", "unknown function 'a'"},
      {"1 +", "unexpected end of expression"},
      {"", "unexpected end of expression"},
      {"(1 + 2", "expected ')'"},
      {"sqrt(2", "expected ')'"},
      {"1 2", "unexpected '2'"},
      {"2 $ 3", "unexpected '$'"},
      {"2 ** 3", "unexpected '*'"},
      {")", "unexpected ')'"},
  };
  for (const auto& c : cases) {
    const std::string what = compile_error(c.text);
    EXPECT_NE(what.find(c.fragment), std::string::npos) << "'" << c.text << "': " << what;
    EXPECT_NE(what.find(std::string("\"") + c.text + "\""), std::string::npos) << what;  // quotes the expression
  }
}

TEST(Expression, DeepNestingThrowsInsteadOfOverflowing) {
  // The evaluator's stack has 64 slots: a right-nested sum needs one per level, and
  // compile() says so (evaluate() then never overruns it).
  std::string text;
  for (int k = 0; k < 100; ++k) text += "1 + (";
  text += "1";
  for (int k = 0; k < 100; ++k) text += ")";
  EXPECT_NE(compile_error(text).find("intermediate values"), std::string::npos);
  // a long but flat expression is fine, and so are 150 nested parentheses
  std::string flat = "1";
  for (int k = 0; k < 200; ++k) flat += " + 1";
  EXPECT_DOUBLE_EQ(eval(flat), 201.0);
  EXPECT_DOUBLE_EQ(eval(std::string(150, '(') + "a" + std::string(150, ')')), 3.0);
}

TEST(Expression, NestingDepthIsBoundedAtOneHundredThousandLevels) {
  // Each of these overflowed the recursive-descent parser's C++ stack (SIGSEGV at 24k
  // levels in Release, 2-5k under AddressSanitizer) before its depth was limited.
  constexpr int kLevels = 100000;
  std::string sqrt_chain, power_chain;
  for (int k = 0; k < kLevels; ++k) sqrt_chain += "sqrt(", power_chain += "a^-";
  sqrt_chain += "a" + std::string(kLevels, ')');
  power_chain += "a";
  for (const std::string& text : {std::string(kLevels, '-') + "a", std::string(kLevels, '(') + "a" + std::string(kLevels, ')'),
                                  sqrt_chain, power_chain}) {
    const std::string what = compile_error(text);
    EXPECT_NE(what.find("nested"), std::string::npos) << what.substr(0, 200);
    EXPECT_LT(what.size(), 300u) << "the message quotes the start of the expression only";
  }
  EXPECT_DOUBLE_EQ(eval(std::string(198, '-') + "a"), 3.0);  // 199 levels (198 signs and the operand) are allowed
  EXPECT_NE(compile_error(std::string(200, '-') + "a").find("nested more than 200 levels deep"), std::string::npos);
}

TEST(Expression, ThroughAModelFile) {
  const whirl::Model m = whirl::Model::from_string(R"toml(dofs = [ { name = "x", inertia = "mass" } ]
[parameters]
mass = 2.0
R_o = 0.076
R_i = 0.024
[derived]
A2 = "pi * (R_o^2 - R_i^2)"
neg = "-2^2"
tower = "2^3^2"
ratio = "A2 / mass"
trig = "cos(pi / 3)"
[[spring]]
dofs = ["x"]
stiffness = "ratio * 1e6"
)toml",
                                                   "expr.toml");
  EXPECT_NEAR(m.parameter("A2"), kPi * (0.076 * 0.076 - 0.024 * 0.024), kUlps * 0.02);
  EXPECT_EQ(m.parameter("neg"), -4.0);
  EXPECT_EQ(m.parameter("tower"), 512.0);
  EXPECT_NEAR(m.parameter("ratio"), m.parameter("A2") / 2.0, kUlps);
  EXPECT_NEAR(m.parameter("trig"), 0.5, kUlps);
  EXPECT_NEAR(m.assemble().stiffness(0, 0), m.parameter("A2") / 2.0 * 1e6, 1e-9);
  // a syntax error inside a file names the file, the line, the item and the column
  try {
    (void)whirl::Model::from_string("dofs = [ { name = \"x\", inertia = \"2 *\" } ]\n[parameters]\nk = 1.0\n",
                                    "expr.toml");
    FAIL() << "expected ModelError";
  } catch (const whirl::ModelError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("expr.toml:1"), std::string::npos) << what;
    EXPECT_NE(what.find("dof 'x'"), std::string::npos) << what;
    EXPECT_NE(what.find("unexpected end of expression"), std::string::npos) << what;
  }
}

}  // namespace
