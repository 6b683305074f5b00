#include "expression.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace whirl::detail {
namespace {

struct Function {
  std::string_view name;
  double (*fn)(double);
};

const std::array<Function, 10> kFunctions{{
    {"sin", [](double x) { return std::sin(x); }},
    {"cos", [](double x) { return std::cos(x); }},
    {"tan", [](double x) { return std::tan(x); }},
    {"asin", [](double x) { return std::asin(x); }},
    {"acos", [](double x) { return std::acos(x); }},
    {"atan", [](double x) { return std::atan(x); }},
    {"sqrt", [](double x) { return std::sqrt(x); }},
    {"exp", [](double x) { return std::exp(x); }},
    {"log", [](double x) { return std::log(x); }},
    {"abs", [](double x) { return std::fabs(x); }},
}};

// The evaluator's fixed stack (evaluate() allocates nothing) and the parser's recursion
// depth: both bounded at compile time, so no expression can overflow either stack.
constexpr std::size_t kStackSize = 64;
constexpr int kMaxNesting = 200;

}  // namespace

// Recursive descent: expr = term {(+|-) term}; term = unary {(*|/) unary};
// unary = (+|-) unary | power; power = primary [^ unary]; primary = number | name |
// name(expr) | (expr). '^' binds tighter than unary minus on its left: -a^2 = -(a^2).
class Parser {
 public:
  Parser(std::string_view text, const Expression::Resolver& resolve, Expression& out)
      : text_(text), resolve_(resolve), out_(out) {}

  void parse() {
    expression();
    skip_space();
    if (pos_ != text_.size()) fail("unexpected '" + std::string(1, text_[pos_]) + "'");
  }

 private:
  void emit(Expression::Op op, double value = 0.0, int index = 0) {
    out_.program_.push_back({op, value, index});
    // Push and Load grow the evaluation stack, binary operators shrink it, Neg and Call keep it.
    if (op == Expression::Op::Push || op == Expression::Op::Load) {
      if (++stack_ > kStackSize)
        fail("needs more than " + std::to_string(kStackSize) + " intermediate values (nested too deeply)");
    } else if (op != Expression::Op::Neg && op != Expression::Op::Call) {
      --stack_;
    }
  }

  [[noreturn]] void fail(const std::string& what) const {
    // A pathological expression (the fuzzer's 100k-level nestings) is quoted by its start only.
    constexpr std::size_t kQuoted = 80;
    const std::string quoted = text_.size() <= kQuoted ? std::string(text_) : std::string(text_.substr(0, kQuoted)) + "...";
    throw std::invalid_argument("in expression \"" + quoted + "\" at column " + std::to_string(pos_ + 1) + ": " + what);
  }
  void skip_space() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
  }
  bool accept(char c) {
    skip_space();
    if (pos_ < text_.size() && text_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  void expression() {
    term();
    for (;;) {
      if (accept('+')) {
        term();
        emit(Expression::Op::Add);
      } else if (accept('-')) {
        term();
        emit(Expression::Op::Sub);
      } else {
        return;
      }
    }
  }
  void term() {
    unary();
    for (;;) {
      if (accept('*')) {
        unary();
        emit(Expression::Op::Mul);
      } else if (accept('/')) {
        unary();
        emit(Expression::Op::Div);
      } else {
        return;
      }
    }
  }
  // Every recursion of the grammar passes through unary(): its depth bounds the C++ stack.
  void unary() {
    if (++depth_ > kMaxNesting) fail("nested more than " + std::to_string(kMaxNesting) + " levels deep");
    unary_body();
    --depth_;
  }
  void unary_body() {
    if (accept('-')) {
      unary();
      emit(Expression::Op::Neg);
    } else if (accept('+')) {
      unary();
    } else {
      power();
    }
  }
  void power() {
    primary();
    if (accept('^')) {
      unary();
      emit(Expression::Op::Pow);
    }
  }
  void primary() {
    skip_space();
    if (pos_ >= text_.size()) fail("unexpected end of expression");
    const char c = text_[pos_];
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
      char* end = nullptr;
      const std::string copy(text_.substr(pos_));
      const double v = std::strtod(copy.c_str(), &end);
      if (end == copy.c_str()) fail("malformed number");
      pos_ += static_cast<std::size_t>(end - copy.c_str());
      emit(Expression::Op::Push, v);
      return;
    }
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      const std::size_t start = pos_;
      while (pos_ < text_.size() &&
             (std::isalnum(static_cast<unsigned char>(text_[pos_])) || text_[pos_] == '_'))
        ++pos_;
      const std::string_view name = text_.substr(start, pos_ - start);
      if (accept('(')) {
        const auto it = std::find_if(kFunctions.begin(), kFunctions.end(),
                                     [&](const Function& f) { return f.name == name; });
        if (it == kFunctions.end()) fail("unknown function '" + std::string(name) + "'");
        expression();
        if (!accept(')')) fail("expected ')'");
        emit(Expression::Op::Call, 0.0, static_cast<int>(it - kFunctions.begin()));
        return;
      }
      if (name == "pi") {
        emit(Expression::Op::Push, std::numbers::pi);
        return;
      }
      const int index = resolve_(name);
      if (index < 0) {
        pos_ = start;
        fail("unknown parameter '" + std::string(name) + "'");
      }
      emit(Expression::Op::Load, 0.0, index);
      if (std::find(out_.dependencies_.begin(), out_.dependencies_.end(), index) == out_.dependencies_.end())
        out_.dependencies_.push_back(index);
      return;
    }
    if (accept('(')) {
      expression();
      if (!accept(')')) fail("expected ')'");
      return;
    }
    fail("unexpected '" + std::string(1, c) + "'");
  }

  std::string_view text_;
  const Expression::Resolver& resolve_;
  Expression& out_;
  std::size_t pos_ = 0;
  int depth_ = 0;
  std::size_t stack_ = 0;
};

Expression Expression::compile(std::string_view text, const Resolver& resolve) {
  Expression e;
  e.text_ = std::string(text);
  Parser(text, resolve, e).parse();
  return e;
}

Expression Expression::constant(double value) {
  Expression e;
  e.program_.push_back({Op::Push, value, 0});
  e.text_ = std::to_string(value);
  return e;
}

double Expression::evaluate(const std::vector<double>& values) const {
  // Expressions are short: a fixed stack avoids allocation on every parameter change.
  std::array<double, kStackSize> stack{};
  std::size_t top = 0;
  for (const auto& in : program_) {
    switch (in.op) {
      case Op::Push: stack[top++] = in.value; break;
      case Op::Load: stack[top++] = values[static_cast<std::size_t>(in.index)]; break;
      case Op::Add: --top; stack[top - 1] += stack[top]; break;
      case Op::Sub: --top; stack[top - 1] -= stack[top]; break;
      case Op::Mul: --top; stack[top - 1] *= stack[top]; break;
      case Op::Div: --top; stack[top - 1] /= stack[top]; break;
      case Op::Pow: --top; stack[top - 1] = std::pow(stack[top - 1], stack[top]); break;
      case Op::Neg: stack[top - 1] = -stack[top - 1]; break;
      case Op::Call: stack[top - 1] = kFunctions[static_cast<std::size_t>(in.index)].fn(stack[top - 1]); break;
    }
  }
  return stack[0];
}

}  // namespace whirl::detail
