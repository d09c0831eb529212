#include "common/expression.h"

#include "common/error.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <system_error>

namespace dupin {

namespace {

using OpCode = Expression::OpCode;
using Instruction = Expression::Instruction;

/// Stack size of the evaluation loop for expressions that need more than kSmallStack values. The nesting limit keeps
/// every accepted expression far below it (at most about four pending values per nesting level).
constexpr int kStackCapacity = 1024;
constexpr int kSmallStack = 16;

/// A function callable from expression text. min and max take `minArgs` or more (maxArgs < 0).
struct FunctionInfo {
  const char* name;
  OpCode op;
  int minArgs;
  int maxArgs;
};

constexpr FunctionInfo kFunctions[] = {
    {"sin", OpCode::Sin, 1, 1},     {"cos", OpCode::Cos, 1, 1},   {"tan", OpCode::Tan, 1, 1},
    {"asin", OpCode::Asin, 1, 1},   {"acos", OpCode::Acos, 1, 1}, {"atan", OpCode::Atan, 1, 1},
    {"atan2", OpCode::Atan2, 2, 2}, {"exp", OpCode::Exp, 1, 1},   {"log", OpCode::Log, 1, 1},
    {"sqrt", OpCode::Sqrt, 1, 1},   {"abs", OpCode::Abs, 1, 1},   {"floor", OpCode::Floor, 1, 1},
    {"ceil", OpCode::Ceil, 1, 1},   {"pow", OpCode::Pow, 2, 2},   {"clamp", OpCode::Clamp, 3, 3},
    {"min", OpCode::Min, 2, -1},    {"max", OpCode::Max, 2, -1},
};

constexpr const char* kPi = "pi";
constexpr double kPiValue = 3.14159265358979323846;

const FunctionInfo* findFunction(const std::string& name) {
  for (const FunctionInfo& f : kFunctions)
    if (name == f.name) return &f;
  return nullptr;
}

// min and max propagate NaN (std::fmin would hide it from callers who check the result); otherwise they are std::min
// and std::max, which return the first argument when both compare equal (so -0 and +0 keep their order).
inline double minOf(double a, double b) {
  return (std::isnan(b) || b < a) ? b : a;
}
inline double maxOf(double a, double b) {
  return (std::isnan(b) || a < b) ? b : a;
}

/// The evaluation loop. `N` bounds the stack; the compiler guarantees the code never needs more.
template <int N>
double run(const Instruction* code, const Instruction* end, const double* values) {
  double stack[N];
  int top = -1; // index of the top value
  for (; code != end; ++code) {
    switch (code->op) {
    case OpCode::Constant:
      stack[++top] = code->value;
      break;
    case OpCode::Variable:
      stack[++top] = values[code->index];
      break;
    case OpCode::Negate:
      stack[top] = -stack[top];
      break;
    case OpCode::Add:
      --top;
      stack[top] += stack[top + 1];
      break;
    case OpCode::Subtract:
      --top;
      stack[top] -= stack[top + 1];
      break;
    case OpCode::Multiply:
      --top;
      stack[top] *= stack[top + 1];
      break;
    case OpCode::Divide:
      --top;
      stack[top] /= stack[top + 1];
      break;
    case OpCode::Power:
    case OpCode::Pow:
      --top;
      stack[top] = std::pow(stack[top], stack[top + 1]);
      break;
    case OpCode::Sin:
      stack[top] = std::sin(stack[top]);
      break;
    case OpCode::Cos:
      stack[top] = std::cos(stack[top]);
      break;
    case OpCode::Tan:
      stack[top] = std::tan(stack[top]);
      break;
    case OpCode::Asin:
      stack[top] = std::asin(stack[top]);
      break;
    case OpCode::Acos:
      stack[top] = std::acos(stack[top]);
      break;
    case OpCode::Atan:
      stack[top] = std::atan(stack[top]);
      break;
    case OpCode::Exp:
      stack[top] = std::exp(stack[top]);
      break;
    case OpCode::Log:
      stack[top] = std::log(stack[top]);
      break;
    case OpCode::Sqrt:
      stack[top] = std::sqrt(stack[top]);
      break;
    case OpCode::Abs:
      stack[top] = std::fabs(stack[top]);
      break;
    case OpCode::Floor:
      stack[top] = std::floor(stack[top]);
      break;
    case OpCode::Ceil:
      stack[top] = std::ceil(stack[top]);
      break;
    case OpCode::Atan2:
      --top;
      stack[top] = std::atan2(stack[top], stack[top + 1]);
      break;
    case OpCode::Min:
      --top;
      stack[top] = minOf(stack[top], stack[top + 1]);
      break;
    case OpCode::Max:
      --top;
      stack[top] = maxOf(stack[top], stack[top + 1]);
      break;
    case OpCode::Clamp:
      // clamp(x, lo, hi) = min(max(x, lo), hi): hi wins if lo > hi.
      top -= 2;
      stack[top] = minOf(maxOf(stack[top], stack[top + 1]), stack[top + 2]);
      break;
    }
  }
  return stack[0];
}

bool isIdentifierStart(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
}
bool isDigit(char c) {
  return c >= '0' && c <= '9';
}
bool isIdentifierChar(char c) {
  return isIdentifierStart(c) || isDigit(c);
}
bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
}

bool isIdentifier(const std::string& s) {
  return !s.empty() && isIdentifierStart(s[0]) && std::all_of(s.begin(), s.end(), isIdentifierChar);
}

enum class TokenKind { Number, Identifier, Plus, Minus, Star, Slash, Caret, LeftParen, RightParen, Comma, End };

struct Token {
  TokenKind kind = TokenKind::End;
  std::size_t begin = 0; // byte offset in the text
  std::size_t end = 0;
  double number = 0.0;
};

/// Recursive-descent compiler from text to postfix code. Recursion is bounded by Expression::kMaxNesting.
class Compiler {
public:
  Compiler(const std::string& text, const std::vector<std::string>& variables, const std::string& source)
      : text_(text), variables_(variables), source_(source) {}

  void compile(std::vector<Instruction>& code, int& maxStack) {
    if (text_.size() > Expression::kMaxLength)
      fail("expression is " + std::to_string(text_.size()) + " characters long, more than the limit of " +
           std::to_string(Expression::kMaxLength));
    advance();
    if (token_.kind == TokenKind::End) fail("empty expression");
    parseExpression();
    if (token_.kind == TokenKind::RightParen) fail("unmatched ')' at column " + column(token_.begin));
    if (token_.kind != TokenKind::End)
      fail("expected an operator or end of text at column " + column(token_.begin) + ", found " + describe(token_));
    if (maxStack_ > kStackCapacity) fail("expression too complex (needs " + std::to_string(maxStack_) + " values)");
    code = std::move(code_);
    maxStack = maxStack_;
  }

private:
  [[noreturn]] void fail(const std::string& reason) const { throw InputError(source_, reason); }

  std::string column(std::size_t offset) const { return std::to_string(offset + 1); }

  std::string describe(const Token& t) const {
    if (t.kind == TokenKind::End) return "end of text";
    return "'" + text_.substr(t.begin, t.end - t.begin) + "'";
  }

  // --- lexer ---

  void advance() {
    std::size_t i = token_.end;
    while (i < text_.size() && isSpace(text_[i])) ++i;
    token_ = Token{};
    token_.begin = i;
    token_.end = i + 1;
    if (i >= text_.size()) {
      token_.end = i;
      return;
    }
    const char c = text_[i];
    switch (c) {
    case '+':
      token_.kind = TokenKind::Plus;
      return;
    case '-':
      token_.kind = TokenKind::Minus;
      return;
    case '*':
      token_.kind = TokenKind::Star;
      return;
    case '/':
      token_.kind = TokenKind::Slash;
      return;
    case '^':
      token_.kind = TokenKind::Caret;
      return;
    case '(':
      token_.kind = TokenKind::LeftParen;
      return;
    case ')':
      token_.kind = TokenKind::RightParen;
      return;
    case ',':
      token_.kind = TokenKind::Comma;
      return;
    default:
      break;
    }
    if (isIdentifierStart(c)) {
      std::size_t j = i;
      while (j < text_.size() && isIdentifierChar(text_[j])) ++j;
      token_.kind = TokenKind::Identifier;
      token_.end = j;
      return;
    }
    if (isDigit(c) || c == '.') {
      lexNumber(i);
      return;
    }
    const auto byte = static_cast<unsigned char>(c);
    if (byte > 0x20 && byte < 0x7f) fail("unexpected character '" + std::string(1, c) + "' at column " + column(i));
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02x", byte);
    fail("unexpected byte " + std::string(hex) + " at column " + column(i));
  }

  void lexNumber(std::size_t i) {
    std::size_t j = i;
    std::size_t digits = 0;
    for (; j < text_.size() && isDigit(text_[j]); ++j) ++digits;
    if (j < text_.size() && text_[j] == '.')
      for (++j; j < text_.size() && isDigit(text_[j]); ++j) ++digits;
    if (digits == 0) fail("expected a digit before or after '.' at column " + column(i));
    if (j < text_.size() && (text_[j] == 'e' || text_[j] == 'E')) {
      const std::size_t e = j++;
      if (j < text_.size() && (text_[j] == '+' || text_[j] == '-')) ++j;
      if (j >= text_.size() || !isDigit(text_[j]))
        fail("expected digits in the exponent of '" + text_.substr(i, j - i) + "' at column " + column(e));
      while (j < text_.size() && isDigit(text_[j])) ++j;
    }
    token_.kind = TokenKind::Number;
    token_.end = j;
    const char* first = text_.data() + i;
    const char* last = text_.data() + j;
    const auto result = std::from_chars(first, last, token_.number, std::chars_format::general);
    if (result.ec != std::errc() || result.ptr != last)
      fail("number '" + text_.substr(i, j - i) + "' at column " + column(i) + " is out of the range of double");
  }

  // --- parser ---

  void parseExpression() {
    parseTerm();
    while (token_.kind == TokenKind::Plus || token_.kind == TokenKind::Minus) {
      const OpCode op = token_.kind == TokenKind::Plus ? OpCode::Add : OpCode::Subtract;
      advance();
      parseTerm();
      emitOperation(op, 2);
    }
  }

  void parseTerm() {
    parseUnary();
    while (token_.kind == TokenKind::Star || token_.kind == TokenKind::Slash) {
      const OpCode op = token_.kind == TokenKind::Star ? OpCode::Multiply : OpCode::Divide;
      advance();
      parseUnary();
      emitOperation(op, 2);
    }
  }

  // Every recursion of the parser passes through here, so this is where nesting is limited.
  void parseUnary() {
    if (++nesting_ > Expression::kMaxNesting)
      fail("nesting deeper than " + std::to_string(Expression::kMaxNesting) + " levels at column " +
           column(token_.begin));
    if (token_.kind == TokenKind::Plus || token_.kind == TokenKind::Minus) {
      const bool negate = token_.kind == TokenKind::Minus;
      advance();
      parseUnary();
      if (negate) emitOperation(OpCode::Negate, 1);
    } else {
      parsePrimary();
      // '^' binds tighter than a sign on its left but accepts one on its right: -2^2 = -4, 2^-1 = 0.5.
      if (token_.kind == TokenKind::Caret) {
        advance();
        parseUnary();
        emitOperation(OpCode::Power, 2);
      }
    }
    --nesting_;
  }

  void parsePrimary() {
    const Token t = token_;
    switch (t.kind) {
    case TokenKind::Number:
      emitConstant(t.number);
      advance();
      return;
    case TokenKind::LeftParen:
      advance();
      parseExpression();
      if (token_.kind != TokenKind::RightParen)
        fail("expected ')' at column " + column(token_.begin) + " to close '(' from column " + column(t.begin) +
             ", found " + describe(token_));
      advance();
      return;
    case TokenKind::Identifier:
      parseIdentifier();
      return;
    default:
      fail("expected a number, variable, function or '(' at column " + column(t.begin) + ", found " + describe(t));
    }
  }

  void parseIdentifier() {
    const Token t = token_;
    const std::string name = text_.substr(t.begin, t.end - t.begin);
    advance();
    const bool call = token_.kind == TokenKind::LeftParen;
    const auto variable = std::find(variables_.begin(), variables_.end(), name);
    if (variable != variables_.end() || name == kPi) {
      if (call) fail("'" + name + "' at column " + column(t.begin) + " is not a function");
      if (name == kPi)
        emitConstant(kPiValue);
      else
        emit({OpCode::Variable, static_cast<std::uint32_t>(variable - variables_.begin()), 0.0}, 0);
      return;
    }
    const FunctionInfo* function = findFunction(name);
    if (!function && call)
      fail("unknown function '" + name + "' at column " + column(t.begin) + "; known functions: " + functionList());
    if (!function) fail("unknown variable '" + name + "' at column " + column(t.begin) + "; " + variableList());
    if (!call)
      fail("expected '(' after function '" + name + "' at column " + column(token_.begin) + ", found " +
           describe(token_));
    parseCall(*function, t);
  }

  void parseCall(const FunctionInfo& function, const Token& name) {
    const std::size_t open = token_.begin;
    advance();
    int count = 0;
    if (token_.kind != TokenKind::RightParen) {
      for (;;) {
        parseExpression();
        ++count;
        // min and max fold pairwise so that many arguments do not pile up on the stack.
        if (function.maxArgs < 0 && count >= 2) emitOperation(function.op, 2);
        if (token_.kind == TokenKind::RightParen) break;
        if (token_.kind != TokenKind::Comma)
          fail("expected ',' or ')' at column " + column(token_.begin) + " in the call to '" + function.name +
               "' opened at column " + column(open) + ", found " + describe(token_));
        advance();
      }
    }
    if (count < function.minArgs || (function.maxArgs >= 0 && count > function.maxArgs)) {
      std::string expected = std::to_string(function.minArgs);
      if (function.maxArgs < 0) expected = "at least " + expected;
      expected += function.minArgs == 1 && function.maxArgs == 1 ? " argument" : " arguments";
      fail("function '" + std::string(function.name) + "' at column " + column(name.begin) + " takes " + expected +
           ", got " + std::to_string(count));
    }
    advance();
    if (function.maxArgs >= 0) emitOperation(function.op, count);
  }

  std::string functionList() const {
    std::string list;
    for (const FunctionInfo& f : kFunctions) list += std::string(list.empty() ? "" : ", ") + f.name;
    return list + "; constant: pi";
  }

  std::string variableList() const {
    if (variables_.empty()) return "no variables are allowed here (constant: pi)";
    std::string list;
    for (const std::string& v : variables_) list += (list.empty() ? "" : ", ") + v;
    return "allowed variables: " + list + " (constant: pi)";
  }

  // --- code generation ---

  void emit(const Instruction& instruction, int pops) {
    code_.push_back(instruction);
    depth_ += 1 - pops;
    maxStack_ = std::max(maxStack_, depth_);
  }

  void emitConstant(double value) { emit({OpCode::Constant, 0, value}, 0); }

  // Emits an operation on the top `arity` values, folding it if they are all constants: the last `arity` instructions
  // are then exactly the pushes of its operands. Folding runs the same evaluation loop, so results cannot differ.
  void emitOperation(OpCode op, int arity) {
    emit({op, 0, 0.0}, arity);
    const std::size_t n = code_.size();
    for (std::size_t k = n - 1 - arity; k < n - 1; ++k)
      if (code_[k].op != OpCode::Constant) return;
    const double value = run<kSmallStack>(code_.data() + (n - 1 - arity), code_.data() + n, nullptr);
    code_.resize(n - arity);
    code_.back() = {OpCode::Constant, 0, value};
  }

  const std::string& text_;
  const std::vector<std::string>& variables_;
  const std::string& source_;
  Token token_;
  int nesting_ = 0;
  std::vector<Instruction> code_;
  int depth_ = 0;
  int maxStack_ = 0;
};

} // namespace

Expression::Expression(const std::string& text, const std::vector<std::string>& variables, const std::string& source)
    : text_(text), variables_(variables) {
  for (std::size_t i = 0; i < variables_.size(); ++i) {
    const std::string& name = variables_[i];
    if (!isIdentifier(name)) throw InputError(source, "invalid variable name '" + name + "'");
    if (name == kPi || findFunction(name))
      throw InputError(source, "variable name '" + name + "' is reserved for a function or constant");
    if (std::find(variables_.begin(), variables_.begin() + i, name) != variables_.begin() + i)
      throw InputError(source, "variable '" + name + "' is listed twice");
  }
  Compiler(text_, variables_, source).compile(code_, maxStack_);
}

double Expression::evaluate(const double* values) const {
  const Instruction* begin = code_.data();
  const Instruction* end = begin + code_.size();
  if (maxStack_ <= kSmallStack) return run<kSmallStack>(begin, end, values);
  return run<kStackCapacity>(begin, end, values);
}

double Expression::evaluate(const std::vector<double>& values) const {
  if (values.size() < variables_.size()) return std::numeric_limits<double>::quiet_NaN();
  return evaluate(values.data());
}

} // namespace dupin
