// expression.hpp - plant and cost expressions, compiled once with muparser.
//
// Syntax: the usual infix operators (+ - * / ^), parentheses, the functions sin cos tan asin
// acos atan sinh cosh tanh exp log ln log10 sqrt abs sign min max, the constants _pi and _e,
// the variables the context allows (x and t for plant dynamics, t for a disturbance, z for a
// cost) and the agent's params (constants). An unknown name, a syntax error or a non-finite
// value is an InputError that names the agent, the key and the text.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "etopt/error.hpp"
#include "tree.hpp"

namespace etopt_sim {

/// Named constants usable in an agent's expressions, in file order.
using Params = std::vector<std::pair<std::string, double>>;

class Expression {
 public:
  /// The variables an expression may use (a bit set).
  enum Variables : unsigned { none = 0, x = 1, t = 2, z = 4 };

  Expression() = default;
  /// Compiles text. `what` names it in messages, e.g. "agent x11: plant.p".
  static Expression compile(const std::string& text, unsigned variables, const Params& params,
                            const Loc& loc, const std::string& what);

  /// The value at (x, t, z); unused variables are ignored. Throws InputError if not finite.
  double operator()(double x_value, double t_value, double z_value = 0.0) const;
  /// The same during a run: a non-finite value is a numerical failure of agent `who` at time
  /// t_value (ExpressionFailure), not an input error - the state has left the expression's
  /// domain or diverged.
  double run_value(double x_value, double t_value, double z_value, const std::string& who) const;
  /// The value of an expression with no variables.
  double constant() const { return (*this)(0.0, 0.0, 0.0); }

  bool valid() const noexcept { return impl_ != nullptr; }
  const std::string& text() const;
  /// (c0, c1) such that the value is c0 + c1 x for every x, if the text is affine in x
  /// (sums, products with constants, division by constants) and uses neither t nor z.
  /// nullopt when that cannot be shown; used to recognise exactly linear plants. Worked out
  /// once per expression (copies share it).
  std::optional<std::pair<double, double>> affine_in_x() const;
  /// Frees the compiled form (a muparser object, ~6 KB); the next evaluation compiles the text
  /// again. For expressions the run does not evaluate (affine ones, used as c0 + c1 x): a
  /// 1e5-agent network has 3e5 of them (p, dp, w). Not while another thread may evaluate it.
  void drop_compiled() const;
  /// True iff the text uses the variable.
  bool uses(Variables v) const;
  const Loc& loc() const;

 private:
  std::optional<std::pair<double, double>> affine_form() const;
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

/// A non-finite value of an expression during a run (exit status 3). loc() is the expression's.
class ExpressionFailure : public etopt::numerical_failure {
 public:
  ExpressionFailure(const std::string& message, std::string who, double time, Loc loc)
      : etopt::numerical_failure(message, std::move(who), time), loc_(std::move(loc)) {}
  const Loc& loc() const noexcept { return loc_; }

 private:
  Loc loc_;
};

/// Names that cannot be params: the variables and muparser's functions and constants.
bool is_reserved_name(const std::string& name);

}  // namespace etopt_sim
