#pragma once
// Arithmetic expressions of model parameters ("P * n_piston * pi * (R_po^2 - R_pi^2)"),
// compiled once against a symbol table and evaluated many times (every parameter
// change re-evaluates them, so evaluation is a flat loop over a postfix program).

#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace whirl::detail {

/// A compiled expression: a postfix program over numbered symbols.
class Expression {
 public:
  /// Resolves a name to a symbol index; returns -1 when the name is unknown.
  using Resolver = std::function<int(std::string_view)>;

  /// Compile `text`; throws std::invalid_argument with the position and the
  /// offending token for a syntax error or an unknown name.
  static Expression compile(std::string_view text, const Resolver& resolve);
  /// A constant.
  static Expression constant(double value);

  /// Value with symbol i taking values[i].
  [[nodiscard]] double evaluate(const std::vector<double>& values) const;
  /// Symbols this expression reads.
  [[nodiscard]] const std::vector<int>& dependencies() const { return dependencies_; }
  [[nodiscard]] const std::string& text() const { return text_; }

 private:
  enum class Op : unsigned char { Push, Load, Add, Sub, Mul, Div, Pow, Neg, Call };
  struct Instruction {
    Op op;
    double value = 0.0;  // Push
    int index = 0;       // Load: symbol; Call: function id
  };
  friend class Parser;
  std::vector<Instruction> program_;
  std::vector<int> dependencies_;
  std::string text_;
};

}  // namespace whirl::detail
