#include "common/error.h"
#include "common/expression.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

using namespace dupin;

namespace {

const std::string kSource = "design.json:/layers/2/thickness";

double eval(const std::string& text, const std::vector<std::string>& variables = {},
            const std::vector<double>& values = {}) {
  return Expression(text, variables, kSource).evaluate(values);
}

/// Expects `text` to be rejected with an InputError naming kSource and containing every keyword.
void expectRejected(const std::string& text, const std::vector<std::string>& keywords,
                    const std::vector<std::string>& variables = {"x", "y"}) {
  SCOPED_TRACE("text: \"" + text + "\"");
  try {
    Expression e(text, variables, kSource);
    ADD_FAILURE() << "accepted, value " << e.evaluate(std::vector<double>(variables.size(), 1.0));
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), kSource);
    const std::string what = error.what();
    EXPECT_NE(what.find(kSource), std::string::npos) << what;
    for (const std::string& keyword : keywords) EXPECT_NE(what.find(keyword), std::string::npos) << what;
  }
}

std::string repeat(const std::string& s, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out += s;
  return out;
}

} // namespace

TEST(Expression, PrecedenceAndAssociativityMatchHandComputedValues) {
  const std::vector<std::pair<std::string, double>> cases = {
      {"1 + 2 * 3", 1 + 2 * 3},
      {"(1 + 2) * 3", (1 + 2) * 3},
      {"10 - 4 - 3", (10 - 4) - 3},
      {"100 / 10 / 5", (100.0 / 10) / 5},
      {"8 / 2 * 4", (8.0 / 2) * 4},
      {"1 - 2 + 3", (1 - 2) + 3},
      {"2 ^ 3 ^ 2", std::pow(2.0, std::pow(3.0, 2.0))},
      {"-2 ^ 2", -std::pow(2.0, 2.0)},
      {"(-2) ^ 2", std::pow(-2.0, 2.0)},
      {"2 ^ -1", std::pow(2.0, -1.0)},
      {"-2 ^ -2", -std::pow(2.0, -2.0)},
      {"2 ^ -2 ^ 2", std::pow(2.0, -std::pow(2.0, 2.0))},
      {"2 * 3 ^ 2", 2 * std::pow(3.0, 2.0)},
      {"2 ^ 3 * 2", std::pow(2.0, 3.0) * 2},
      {"-3 * -2", -3.0 * -2.0},
      {"1 - -1", 1 - -1},
      {"--5", 5},
      {"+-+5", -5},
      {"-(1 + 2) * 4", -(1 + 2) * 4},
      {"6 / -3 - 1", 6.0 / -3 - 1},
      {"0.05 + 0.02 * 7 / 10", 0.05 + 0.02 * 7 / 10},
      {"1e-3 * 1000", 1e-3 * 1000},
      {".5 + 2.", .5 + 2.},
      {"1.5E+2 - 2e1", 1.5E+2 - 2e1},
      {"  \t3\n*\r4 ", 3 * 4},
      {"2 * pi", 2 * M_PI},
      {"((((7))))", 7},
  };
  for (const auto& [text, expected] : cases) EXPECT_DOUBLE_EQ(eval(text), expected) << text;
}

TEST(Expression, FunctionsMatchCmath) {
  const std::vector<std::string> vars = {"x", "y", "z"};
  for (const double x : {-2.5, -0.7, -0.0, 0.3, 0.999, 1.0, 4.2}) {
    for (const double y : {-1.5, 0.25, 3.0}) {
      const std::vector<double> v = {x, y, 0.5};
      SCOPED_TRACE("x = " + std::to_string(x) + ", y = " + std::to_string(y));
      const auto same = [&](const std::string& text, double expected) {
        const double got = eval(text, vars, v);
        if (std::isnan(expected))
          EXPECT_TRUE(std::isnan(got)) << text << " = " << got;
        else
          EXPECT_DOUBLE_EQ(got, expected) << text;
      };
      same("sin(x)", std::sin(x));
      same("cos(x)", std::cos(x));
      same("tan(x)", std::tan(x));
      same("asin(x)", std::asin(x));
      same("acos(x)", std::acos(x));
      same("atan(x)", std::atan(x));
      same("atan2(y, x)", std::atan2(y, x));
      same("exp(x)", std::exp(x));
      same("log(x)", std::log(x));
      same("sqrt(x)", std::sqrt(x));
      same("abs(x)", std::fabs(x));
      same("floor(x)", std::floor(x));
      same("ceil(x)", std::ceil(x));
      same("pow(x, y)", std::pow(x, y));
      same("x ^ y", std::pow(x, y));
      same("min(x, y)", std::min(x, y));
      same("max(x, y)", std::max(x, y));
      same("min(x, y, z, 0.1)", std::min({x, y, 0.5, 0.1}));
      same("max(z, x, y, -7, 2)", std::max({0.5, x, y, -7.0, 2.0}));
      same("clamp(x, -1, 1)", std::clamp(x, -1.0, 1.0));
      same("clamp(y, 0, z)", std::clamp(y, 0.0, 0.5));
      same("max(0.04, 0.1 - 0.01 * x)", std::max(0.04, 0.1 - 0.01 * x));
      same("sqrt(x*x + y*y) - z", std::sqrt(x * x + y * y) - 0.5);
    }
  }
}

TEST(Expression, VariablesAreBoundByIndex) {
  const Expression e("a - 2*b + 10*c", {"a", "b", "c"}, kSource);
  EXPECT_DOUBLE_EQ(e.evaluate({1.0, 2.0, 3.0}), 1 - 2 * 2 + 10 * 3);
  EXPECT_DOUBLE_EQ(e.evaluate({3.0, 2.0, 1.0}), 3 - 2 * 2 + 10 * 1);
  const double raw[] = {0.5, -1.0, 0.25};
  EXPECT_DOUBLE_EQ(e.evaluate(raw), 0.5 + 2 + 2.5);

  // Same text, different declaration order: the index follows the declaration.
  const Expression swapped("a - 2*b + 10*c", {"c", "b", "a"}, kSource);
  EXPECT_DOUBLE_EQ(swapped.evaluate({1.0, 2.0, 3.0}), 3 - 2 * 2 + 10 * 1);

  // Unused variables are allowed, a variable may repeat, and names with digits and underscores work.
  const Expression thick("0.05 + 0.02 * z_2 / 10 + dist_boundary * dist_boundary", {"unused", "z_2", "dist_boundary"});
  EXPECT_DOUBLE_EQ(thick.evaluate({99.0, 5.0, 0.5}), 0.05 + 0.02 * 5.0 / 10 + 0.25);
  EXPECT_EQ(thick.text(), "0.05 + 0.02 * z_2 / 10 + dist_boundary * dist_boundary");
  EXPECT_EQ(thick.variables().size(), 3u);
}

TEST(Expression, TooFewValuesGiveNaNAndBadArithmeticDoesNotThrow) {
  const Expression e("x + y", {"x", "y"});
  EXPECT_TRUE(std::isnan(e.evaluate(std::vector<double>{1.0})));
  EXPECT_TRUE(std::isinf(eval("1 / 0")));
  EXPECT_TRUE(std::isnan(eval("log(-1)")));
  EXPECT_TRUE(std::isnan(eval("sqrt(x)", {"x"}, {-1.0})));
  EXPECT_TRUE(std::isinf(eval("x * x", {"x"}, {1e300})));
  // min, max and clamp propagate NaN instead of hiding it.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const char* text : {"min(x, 1)", "min(1, x)", "max(x, 1)", "max(1, x, 2)", "clamp(x, 0, 1)", "clamp(0.5, x, 1)"})
    EXPECT_TRUE(std::isnan(eval(text, {"x"}, {nan}))) << text;
}

TEST(Expression, ConstantSubexpressionsFoldToTheSameValue) {
  const Expression folded("0.05 + 0.02 * 7 / 10 + sin(pi / 6) + max(1, 2, 3)", {"x"});
  EXPECT_TRUE(folded.isConstant());
  EXPECT_DOUBLE_EQ(folded.evaluate(nullptr), 0.05 + 0.02 * 7 / 10 + std::sin(M_PI / 6) + 3);
  EXPECT_FALSE(Expression("2 * x", {"x"}).isConstant());
}

TEST(Expression, LongFlatExpressionsNeedNoDeepStack) {
  // 3000 terms and 3000 min arguments: far beyond the nesting limit, but neither nests.
  std::string sum = "x", minimum = "min(x";
  for (int i = 1; i < 3000; ++i) {
    sum += "+x";
    minimum += "," + std::to_string(i % 9 + 1);
  }
  minimum += ")";
  EXPECT_DOUBLE_EQ(eval(sum, {"x"}, {0.5}), 1500.0);
  EXPECT_DOUBLE_EQ(eval(minimum, {"x"}, {7.5}), 1.0);
  EXPECT_DOUBLE_EQ(eval(minimum, {"x"}, {-7.5}), -7.5);
}

TEST(Expression, ModerateNestingIsAccepted) {
  const int n = Expression::kMaxNesting - 10;
  EXPECT_DOUBLE_EQ(eval(repeat("(", n) + "x" + repeat(")", n), {"x"}, {3.0}), 3.0);
  // Deep nesting with operands pending at every level exercises the large evaluation stack.
  std::string deep = "x";
  for (int i = 0; i < n / 2; ++i) deep = "1 + 2 * clamp(x, -1e9, " + deep + ")";
  const double got = eval(deep, {"x"}, {1.0});
  double expected = 1.0;
  for (int i = 0; i < n / 2; ++i) expected = 1 + 2 * std::clamp(1.0, -1e9, expected);
  EXPECT_DOUBLE_EQ(got, expected);
}

TEST(Expression, SyntaxErrorsNameSourceColumnAndWhatWasExpected) {
  // Unbalanced parentheses.
  expectRejected("(1 + 2", {"expected ')'", "column 7", "'(' from column 1", "end of text"});
  expectRejected("((x) * (y)", {"expected ')'", "'(' from column 1"});
  expectRejected("1 + 2)", {"unmatched ')'", "column 6"});
  expectRejected("min(1, 2))", {"unmatched ')'", "column 10"});
  expectRejected(")", {"column 1"});
  // Trailing and doubled operators, missing operands.
  expectRejected("1 +", {"expected a number, variable, function or '('", "column 4", "end of text"});
  expectRejected("x * / y", {"expected a number", "column 5", "'/'"});
  expectRejected("2 ^", {"column 4", "end of text"});
  expectRejected("()", {"column 2", "')'"});
  expectRejected("min(, 1)", {"column 5", "','"});
  // Missing operators.
  expectRejected("2x", {"expected an operator", "column 2", "'x'"});
  expectRejected("x y", {"expected an operator", "column 3"});
  expectRejected("1.5.3", {"expected an operator", "column 4"});
  expectRejected("min(1 2)", {"expected ',' or ')'", "column 7", "'min'"});
  // Bad numbers.
  expectRejected("1e", {"exponent", "column 2"});
  expectRejected("3 * 1e+", {"exponent", "column 6"});
  expectRejected(". + 1", {"digit", "column 1"});
  expectRejected("1e400", {"out of the range", "column 1"});
  // Garbage characters.
  expectRejected("1 + $", {"unexpected character '$'", "column 5"});
  expectRejected("x # y", {"unexpected character '#'", "column 3"});
  expectRejected("x == 0 ? 1 : 2", {"unexpected character '='", "column 3"});
  expectRejected(std::string("1 +\x01 2"), {"unexpected byte 0x01", "column 4"});
  expectRejected(std::string("1\0", 2), {"byte 0x00", "column 2"});
  expectRejected("x\xc3\xa9", {"byte 0xc3", "column 2"});
}

TEST(Expression, UnknownNamesAreNamedWithTheAllowedOnes) {
  expectRejected("foo(1)", {"unknown function 'foo'", "column 1", "sqrt", "atan2", "clamp"});
  expectRejected("2 * z + 1", {"unknown variable 'z'", "column 5", "allowed variables: x, y"});
  expectRejected("z", {"unknown variable 'z'", "no variables"}, {});
  expectRejected("Sin(x)", {"unknown function 'Sin'"});
  expectRejected("sin + 1", {"expected '(' after function 'sin'", "column 5"});
  expectRejected("x(2)", {"'x'", "not a function"});
  expectRejected("pi(2)", {"'pi'", "not a function"});
}

TEST(Expression, WrongArgumentCountsAreRejected) {
  expectRejected("atan2(1)", {"'atan2'", "takes 2 arguments", "got 1"});
  expectRejected("1 + sin(1, 2)", {"'sin'", "column 5", "takes 1 argument", "got 2"});
  expectRejected("sqrt()", {"'sqrt'", "got 0"});
  expectRejected("clamp(x, 0, 1, 2)", {"'clamp'", "takes 3 arguments", "got 4"});
  expectRejected("pow(2)", {"'pow'", "takes 2 arguments"});
  expectRejected("min(x)", {"'min'", "at least 2", "got 1"});
  expectRejected("max()", {"'max'", "at least 2", "got 0"});
}

TEST(Expression, EmptyTooLongAndTooDeepAreRejected) {
  expectRejected("", {"empty"});
  expectRejected(" \t\n ", {"empty"});
  expectRejected(repeat("1+", 5000) + "12", {"10002 characters", "limit of 10000"});
  const int n = Expression::kMaxNesting + 1;
  expectRejected(repeat("(", n) + "1" + repeat(")", n), {"nesting deeper than 200", "column 201"});
  expectRejected(repeat("-", 2 * n) + "1", {"nesting deeper"});
  expectRejected("2" + repeat("^2", n), {"nesting deeper"});
  expectRejected(repeat("sin(", n) + "1" + repeat(")", n), {"nesting deeper"});
  // Far beyond the limit (and the length limit is not what catches it).
  expectRejected(repeat("(", 4000) + "1" + repeat(")", 4000), {"nesting deeper"});
}

TEST(Expression, InvalidVariableNamesAreRejected) {
  expectRejected("1", {"invalid variable name '1x'"}, {"1x"});
  expectRejected("1", {"invalid variable name ''"}, {""});
  expectRejected("1", {"invalid variable name 'a b'"}, {"a b"});
  expectRejected("1", {"'sin'", "reserved"}, {"sin"});
  expectRejected("1", {"'pi'", "reserved"}, {"pi"});
  expectRejected("1", {"'a'", "twice"}, {"a", "b", "a"});
}

namespace {

/// A random expression tree with its own recursive evaluation, independent of the compiler under test.
struct Node {
  enum class Kind { Constant, Variable, Negate, Binary, Call } kind;
  double value = 0;
  int variable = 0;
  char op = '+';
  std::string function;
  std::vector<std::unique_ptr<Node>> children;

  double evaluate(const std::vector<double>& v) const {
    std::vector<double> a;
    for (const auto& c : children) a.push_back(c->evaluate(v));
    switch (kind) {
    case Kind::Constant:
      return value;
    case Kind::Variable:
      return v[variable];
    case Kind::Negate:
      return -a[0];
    case Kind::Binary:
      switch (op) {
      case '+':
        return a[0] + a[1];
      case '-':
        return a[0] - a[1];
      case '*':
        return a[0] * a[1];
      case '/':
        return a[0] / a[1];
      default:
        return std::pow(a[0], a[1]);
      }
    case Kind::Call:
      break;
    }
    // The documented NaN rule for min, max and clamp; otherwise they are std::min and std::max.
    if ((function == "min" || function == "max" || function == "clamp") &&
        std::any_of(a.begin(), a.end(), [](double x) { return std::isnan(x); }))
      return std::numeric_limits<double>::quiet_NaN();
    const std::map<std::string, std::function<double(const std::vector<double>&)>> functions = {
        {"sin", [](auto& a) { return std::sin(a[0]); }},
        {"cos", [](auto& a) { return std::cos(a[0]); }},
        {"tan", [](auto& a) { return std::tan(a[0]); }},
        {"asin", [](auto& a) { return std::asin(a[0]); }},
        {"acos", [](auto& a) { return std::acos(a[0]); }},
        {"atan", [](auto& a) { return std::atan(a[0]); }},
        {"exp", [](auto& a) { return std::exp(a[0]); }},
        {"log", [](auto& a) { return std::log(a[0]); }},
        {"sqrt", [](auto& a) { return std::sqrt(a[0]); }},
        {"abs", [](auto& a) { return std::abs(a[0]); }},
        {"floor", [](auto& a) { return std::floor(a[0]); }},
        {"ceil", [](auto& a) { return std::ceil(a[0]); }},
        {"atan2", [](auto& a) { return std::atan2(a[0], a[1]); }},
        {"pow", [](auto& a) { return std::pow(a[0], a[1]); }},
        {"clamp", [](auto& a) { return std::min(std::max(a[0], a[1]), a[2]); }},
        {"min", [](auto& a) { return *std::min_element(a.begin(), a.end()); }},
        {"max", [](auto& a) { return *std::max_element(a.begin(), a.end()); }},
    };
    return functions.at(function)(a);
  }

  /// Fully parenthesized text with random spacing.
  std::string print(std::mt19937& gen) const {
    const auto space = [&] { return std::uniform_int_distribution<int>(0, 3)(gen) == 0 ? " " : ""; };
    switch (kind) {
    case Kind::Constant: {
      char buffer[40];
      std::snprintf(buffer, sizeof buffer, "%.17g", value);
      return buffer;
    }
    case Kind::Variable:
      return std::string(1, static_cast<char>('a' + variable));
    case Kind::Negate:
      return "(-" + std::string(space()) + children[0]->print(gen) + ")";
    case Kind::Binary:
      return "(" + children[0]->print(gen) + space() + op + space() + children[1]->print(gen) + ")";
    case Kind::Call:
      break;
    }
    std::string text = function + "(";
    for (std::size_t i = 0; i < children.size(); ++i)
      text += (i ? "," + std::string(space()) : "") + children[i]->print(gen);
    return text + ")";
  }
};

std::unique_ptr<Node> randomTree(std::mt19937& gen, int depth, int variableCount) {
  auto node = std::make_unique<Node>();
  const auto pick = [&](int n) { return std::uniform_int_distribution<int>(0, n - 1)(gen); };
  const int choice = depth <= 0 ? pick(2) : pick(10);
  if (choice == 0) {
    node->kind = Node::Kind::Constant;
    // Integers, plain decimals and tiny or huge magnitudes.
    switch (pick(3)) {
    case 0:
      node->value = pick(10);
      break;
    case 1:
      node->value = std::uniform_real_distribution<double>(0, 5)(gen);
      break;
    default:
      node->value = std::pow(10.0, std::uniform_real_distribution<double>(-30, 30)(gen));
    }
  } else if (choice == 1) {
    node->kind = Node::Kind::Variable;
    node->variable = pick(variableCount);
  } else if (choice == 2) {
    node->kind = Node::Kind::Negate;
    node->children.push_back(randomTree(gen, depth - 1, variableCount));
  } else if (choice <= 6) {
    node->kind = Node::Kind::Binary;
    node->op = "+-*/^"[pick(5)];
    for (int i = 0; i < 2; ++i) node->children.push_back(randomTree(gen, depth - 1, variableCount));
  } else {
    node->kind = Node::Kind::Call;
    static const std::vector<std::pair<std::string, int>> functions = {
        {"sin", 1},   {"cos", 1}, {"tan", 1},   {"asin", 1}, {"acos", 1},  {"atan", 1},
        {"exp", 1},   {"log", 1}, {"sqrt", 1},  {"abs", 1},  {"floor", 1}, {"ceil", 1},
        {"atan2", 2}, {"pow", 2}, {"clamp", 3}, {"min", 2},  {"max", 2}};
    const auto& [name, arity] = functions[pick(static_cast<int>(functions.size()))];
    node->function = name;
    const int count = (name == "min" || name == "max") ? 2 + pick(4) : arity;
    for (int i = 0; i < count; ++i) node->children.push_back(randomTree(gen, depth - 1, variableCount));
  }
  return node;
}

} // namespace

TEST(Expression, RandomTreesRoundTripThroughText) {
  std::mt19937 gen(7);
  const std::vector<std::string> names = {"a", "b", "c", "d"};
  int compared = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const auto tree = randomTree(gen, 1 + trial % 7, static_cast<int>(names.size()));
    const std::string text = tree->print(gen);
    if (text.size() > Expression::kMaxLength) continue; // a rare bushy tree
    SCOPED_TRACE(text);
    const Expression e(text, names, kSource);
    for (int sample = 0; sample < 5; ++sample) {
      std::vector<double> values;
      for (std::size_t i = 0; i < names.size(); ++i)
        values.push_back(std::uniform_real_distribution<double>(-3, 3)(gen));
      const double expected = tree->evaluate(values);
      if (!std::isfinite(expected)) continue;
      const double got = e.evaluate(values);
      ASSERT_LE(std::abs(got - expected), 1e-12 * std::abs(expected)) << "got " << got << ", expected " << expected;
      ++compared;
    }
  }
  EXPECT_GT(compared, 5000);
}

TEST(Expression, RandomTextEitherParsesOrThrowsInputError) {
  std::mt19937 gen(20240611);
  const std::vector<std::string> pieces = {"x",  "y",     "1",   "2.5", ".5",  "1e3", "e",    "+",   "-",    "*",
                                           "/",  "^",     "(",   ")",   ",",   " ",   "min",  "max", "sin",  "atan2",
                                           "pi", "clamp", "pow", "2.",  "1e-", "$",   "\x01", "__",  "sqrt", "(("};
  int parsed = 0, rejected = 0;
  for (int trial = 0; trial < 40000; ++trial) {
    std::string text;
    const int length = std::uniform_int_distribution<int>(0, 30)(gen);
    const auto piece = [&] { return pieces[std::uniform_int_distribution<std::size_t>(0, pieces.size() - 1)(gen)]; };
    if (trial % 3 == 0) {
      // Raw bytes, including NUL and high bytes.
      for (int i = 0; i < length; ++i) text += static_cast<char>(std::uniform_int_distribution<int>(0, 255)(gen));
    } else if (trial % 3 == 1) {
      // Token soup.
      for (int i = 0; i < length; ++i) text += piece();
    } else {
      // A valid expression with up to three edits (delete, replace or insert), so that a fair share parses.
      text = randomTree(gen, 1 + trial % 5, 2)->print(gen);
      for (int edits = std::uniform_int_distribution<int>(0, 3)(gen); edits > 0 && !text.empty(); --edits) {
        const std::size_t at = std::uniform_int_distribution<std::size_t>(0, text.size() - 1)(gen);
        switch (std::uniform_int_distribution<int>(0, 2)(gen)) {
        case 0:
          text.erase(at, 1);
          break;
        case 1:
          text.replace(at, 1, piece());
          break;
        default:
          text.insert(at, piece());
        }
      }
    }
    try {
      const Expression e(text, {"a", "b"}, kSource);
      const double values[] = {0.3, -1.7};
      (void)e.evaluate(values);
      ++parsed;
    } catch (const InputError& error) {
      EXPECT_NE(std::string(error.what()).find(kSource), std::string::npos);
      ++rejected;
    } catch (...) {
      ADD_FAILURE() << "unexpected exception type for \"" << text << "\"";
    }
  }
  EXPECT_GT(parsed, 1000);
  EXPECT_GT(rejected, 1000);
}
