#pragma once
/// A small, safe arithmetic expression language for per-vertex fields in design files, e.g. a layer
/// thickness "0.05 + 0.02 * z / 10" or "max(0.04, 0.1 - 0.01 * dist_boundary)".
///
/// Grammar (whitespace between tokens is ignored):
///   expr    := term (('+' | '-') term)*
///   term    := unary (('*' | '/') unary)*
///   unary   := ('+' | '-') unary | power
///   power   := primary ('^' unary)?          right-associative, binds tighter than unary minus:
///                                            -2^2 = -4, 2^3^2 = 512, 2^-1 = 0.5
///   primary := number | variable | 'pi' | function '(' expr (',' expr)* ')' | '(' expr ')'
///   number  := digits ['.' [digits]] [exponent] | '.' digits [exponent];  exponent := ('e' | 'E') ['+' | '-'] digits
/// Functions: sin cos tan asin acos atan exp log sqrt abs floor ceil (1 argument), atan2(y, x), pow(a, b),
/// clamp(x, lo, hi) (3 arguments), min and max (2 or more arguments). Angles are in radians, log is natural.
/// There are no comparisons, conditionals or assignments, and nothing can loop: evaluation time is linear in the
/// length of the text.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace dupin {

/// A compiled expression over named variables.
///
/// The text is compiled once into flat postfix code (constant sub-expressions folded); evaluate() is a loop over that
/// code with a fixed-size stack whose required depth is computed at compile time, so it is cheap enough to call once
/// per vertex of a large mesh. Evaluation follows IEEE arithmetic: division by zero, log(-1), 1e300 * 1e300 give
/// inf or NaN, which the caller checks.
class Expression {
public:
  /// Longest accepted text, in bytes.
  static constexpr std::size_t kMaxLength = 10000;
  /// Deepest accepted nesting of parentheses, function calls, unary signs and '^' chains.
  static constexpr int kMaxNesting = 200;

  /// Parses `text`; `variables` are the allowed variable names (their order defines the index used by evaluate()).
  /// Variable names must be identifiers ([A-Za-z_][A-Za-z0-9_]*), distinct, and not a function name or `pi`.
  /// Throws InputError(source, reason) for syntax errors with the 1-based column and what was expected, unknown
  /// variables or functions (naming them and listing the allowed ones), wrong argument counts, empty text, text
  /// longer than kMaxLength, nesting deeper than kMaxNesting, numbers out of the range of double, and invalid
  /// variable names.
  Expression(const std::string& text, const std::vector<std::string>& variables,
             const std::string& source = "<expression>");

  /// Value for the given variable values (same order as `variables`; `values` may be null if there are none).
  /// Never throws; may return NaN or inf (callers check).
  double evaluate(const double* values) const;
  /// As above; returns NaN if `values` has fewer entries than there are variables.
  double evaluate(const std::vector<double>& values) const;

  /// The text this expression was compiled from.
  const std::string& text() const { return text_; }
  /// The allowed variable names, in index order.
  const std::vector<std::string>& variables() const { return variables_; }
  /// True if the value does not depend on any variable (the whole expression folded to a constant).
  bool isConstant() const { return code_.size() == 1 && code_[0].op == OpCode::Constant; }

  /// Postfix operations. Public only so that the implementation's free helpers can name them.
  enum class OpCode : std::uint8_t {
    Constant, // push value
    Variable, // push values[index]
    Negate,
    Add,
    Subtract,
    Multiply,
    Divide,
    Power,
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Exp,
    Log,
    Sqrt,
    Abs,
    Floor,
    Ceil,
    Atan2,
    Pow,
    Min, // binary; min(a, b, c) compiles to min(min(a, b), c)
    Max,
    Clamp,
  };

  /// One postfix instruction.
  struct Instruction {
    OpCode op;
    std::uint32_t index; // variable index for Variable
    double value;        // constant for Constant
  };

private:
  std::string text_;
  std::vector<std::string> variables_;
  std::vector<Instruction> code_;
  int maxStack_ = 0; // largest number of values on the evaluation stack
};

} // namespace dupin
