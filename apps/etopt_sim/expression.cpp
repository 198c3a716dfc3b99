// expression.cpp - muparser behind Expression.
#include "expression.hpp"

#include <muParser.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <set>

namespace etopt_sim {

namespace {

std::string fmt(double v) {
  if (std::isnan(v)) return "nan";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

}  // namespace

struct Expression::Impl {
  /// The compiled text; null after drop_compiled() until the next evaluation compiles it again.
  std::unique_ptr<mu::Parser> parser;
  double x = 0.0, t = 0.0, z = 0.0;
  std::string text;
  std::string what;
  Loc loc;
  unsigned used = 0;
  unsigned variables = 0;
  Params params;
  bool affine_known = false;  ///< affine_in_x() has run: its result is `affine`
  std::optional<std::pair<double, double>> affine;

  /// A parser for text with the variables and params bound (muparser's exceptions go out).
  void make_parser() {
    parser = std::make_unique<mu::Parser>();
    if (variables & Expression::x) parser->DefineVar("x", &x);
    if (variables & Expression::t) parser->DefineVar("t", &t);
    if (variables & Expression::z) parser->DefineVar("z", &z);
    for (const auto& p : params)
      parser->DefineConst(p.first, p.second);
    parser->SetExpr(text);
  }
  /// The value at (x, t, z); a muparser failure is an input error naming the expression.
  double evaluate(double x_value, double t_value, double z_value) {
    x = x_value;
    t = t_value;
    z = z_value;
    try {
      if (!parser) make_parser();
      return parser->Eval();
    } catch (const mu::Parser::exception_type& err) {
      throw InputError(loc, what + " = \"" + text + "\": cannot evaluate: " + err.GetMsg());
    }
  }
  /// " x = 1, z = 2": the variables the text uses (t only when with_t), for messages.
  std::string used_values(double x_value, double t_value, double z_value, bool with_t) const {
    std::string at;
    const auto add = [&at](const char* name, double v) {
      at += std::string(at.empty() ? " " : ", ") + name + " = " + fmt(v);
    };
    if (used & Expression::x) add("x", x_value);
    if (with_t && (used & Expression::t)) add("t", t_value);
    if (used & Expression::z) add("z", z_value);
    return at;
  }
};

namespace {

std::string variable_list(unsigned variables, const Params& params) {
  std::vector<std::string> names;
  if (variables & Expression::x) names.push_back("x");
  if (variables & Expression::t) names.push_back("t");
  if (variables & Expression::z) names.push_back("z");
  for (const auto& p : params)
    names.push_back(p.first);
  if (names.empty()) return "no variables (numbers and functions only)";
  return (names.size() == 1 ? "the name " : "the names ") + join(names);
}

}  // namespace

bool is_reserved_name(const std::string& name) {
  static const std::set<std::string> reserved = {
      "x",    "t",    "z",     "sin",   "cos",   "tan",  "asin",  "acos", "atan", "sinh",
      "cosh", "tanh", "asinh", "acosh", "atanh", "log2", "log10", "log",  "ln",   "exp",
      "sqrt", "sign", "rint",  "abs",   "min",   "max",  "sum",   "avg",  "_pi",  "_e"};
  return reserved.count(name) != 0;
}

Expression Expression::compile(const std::string& text, unsigned variables, const Params& params,
                               const Loc& loc, const std::string& what) {
  Expression e;
  e.impl_ = std::make_shared<Impl>();
  Impl& im = *e.impl_;
  im.text = text;
  im.what = what;
  im.loc = loc;
  im.variables = variables;
  im.params = params;
  const std::string head = what + " = \"" + text + "\": ";
  if (std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isspace(c); }))
    throw InputError(loc, head + "the expression is empty; expected an expression in " +
                              variable_list(variables, params));
  std::vector<std::string> known;
  if (variables & x) known.push_back("x");
  if (variables & t) known.push_back("t");
  if (variables & z) known.push_back("z");
  for (const auto& p : params)
    known.push_back(p.first);
  try {
    im.make_parser();
    const auto& vars = im.parser->GetUsedVar();
    if (vars.count("x")) im.used |= x;
    if (vars.count("t")) im.used |= t;
    if (vars.count("z")) im.used |= z;
    im.parser->Eval();  // GetUsedVar ignores undefined names: parse for real
    // muparser also knows assignment (x = 3 changes the variable) and comma-separated lists
    // of results (the last one wins): neither is an expression of the documented syntax.
    for (std::size_t i = 0; i < text.size(); ++i)
      if (text[i] == '=' && !(i > 0 && std::strchr("<>!=", text[i - 1])) &&
          !(i + 1 < text.size() && text[i + 1] == '='))
        throw InputError(loc, head + "syntax error: assignment '=' at position " +
                                  std::to_string(i) +
                                  " is not allowed; expected one expression (== compares)");
    if (im.parser->GetNumResults() != 1)
      throw InputError(loc, head + "syntax error: " + std::to_string(im.parser->GetNumResults()) +
                                " comma-separated results; expected one expression");
  } catch (const mu::Parser::exception_type& err) {
    const std::string& token = err.GetToken();
    if (err.GetCode() == mu::ecUNASSIGNABLE_TOKEN && !token.empty()) {
      std::vector<std::string> all = known;
      for (const char* f : {"sin", "cos", "tan", "atan", "sinh", "cosh", "tanh", "exp", "log",
                            "sqrt", "abs", "min", "max"})
        all.push_back(f);
      throw InputError(loc, head + "unknown name '" + token + "'" + did_you_mean(token, all) +
                                "; expected an expression in " + variable_list(variables, params));
    }
    throw InputError(loc, head + "syntax error: " + err.GetMsg());
  }
  return e;
}

double Expression::operator()(double x_value, double t_value, double z_value) const {
  Impl& im = *impl_;
  const double v = im.evaluate(x_value, t_value, z_value);
  if (!std::isfinite(v)) {
    const std::string at = im.used_values(x_value, t_value, z_value, true);
    throw InputError(im.loc, im.what + " = \"" + im.text + "\" is " + fmt(v) +
                                 (at.empty() ? "" : " at" + at) + "; expected a finite value");
  }
  return v;
}

double Expression::run_value(double x_value, double t_value, double z_value,
                             const std::string& who) const {
  Impl& im = *impl_;
  const double v = im.evaluate(x_value, t_value, z_value);
  if (!std::isfinite(v)) {
    const std::string at = im.used_values(x_value, t_value, z_value, false);
    throw ExpressionFailure(
        im.loc.text() + ": " + im.what + " = \"" + im.text + "\" is " + fmt(v) +
            (at.empty() ? "" : " at" + at) +
            (std::isfinite(t_value) ? (at.empty() ? " at t = " : ", t = ") + fmt(t_value) : "") +
            "; likely cause: the state left the expression's domain or diverges (an unstable "
            "plant the observer cannot hold, eps too large, or y diverging)",
        who, t_value, im.loc);
  }
  return v;
}

namespace {

/// Recursive descent over the expression text, tracking the affine form c0 + c1 x of every
/// subexpression that contains x; subexpressions without x are evaluated by muparser on their
/// own text, so functions and constants need no special handling here.
class AffineAnalysis {
 public:
  AffineAnalysis(const std::string& text, const Params& params) : s_(text), params_(params) {}
  std::optional<std::pair<double, double>> run() {
    try {
      tokenize();
      const Form f = expr();
      if (pos_ != tokens_.size()) return std::nullopt;
      const Form g = value(f);
      return std::make_pair(g.c0, g.c1);
    } catch (const Fail&) {
      return std::nullopt;
    } catch (const mu::Parser::exception_type&) {
      return std::nullopt;
    }
  }

 private:
  struct Fail {};
  struct Token {
    char kind;  // 'n' number, 'i' identifier, or the operator character
    std::string text;
    std::size_t begin, end;
  };
  struct Form {
    bool has_x;
    double c0, c1;
    std::size_t begin, end;
  };

  void tokenize() {
    std::size_t i = 0;
    while (i < s_.size()) {
      const char c = s_[i];
      if (std::isspace(static_cast<unsigned char>(c))) {
        ++i;
      } else if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
        std::size_t j = i;
        while (j < s_.size() && (std::isdigit(static_cast<unsigned char>(s_[j])) || s_[j] == '.'))
          ++j;
        if (j < s_.size() && (s_[j] == 'e' || s_[j] == 'E')) {
          std::size_t k = j + 1;
          if (k < s_.size() && (s_[k] == '+' || s_[k] == '-')) ++k;
          if (k < s_.size() && std::isdigit(static_cast<unsigned char>(s_[k]))) {
            j = k;
            while (j < s_.size() && std::isdigit(static_cast<unsigned char>(s_[j])))
              ++j;
          }
        }
        tokens_.push_back({'n', s_.substr(i, j - i), i, j});
        i = j;
      } else if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
        std::size_t j = i;
        while (j < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[j])) || s_[j] == '_'))
          ++j;
        tokens_.push_back({'i', s_.substr(i, j - i), i, j});
        i = j;
      } else if (std::string("+-*/^(),").find(c) != std::string::npos) {
        tokens_.push_back({c, std::string(1, c), i, i + 1});
        ++i;
      } else {
        throw Fail{};  // comparison, logic, ternary, ...: not analysed
      }
    }
  }
  const Token* peek() const { return pos_ < tokens_.size() ? &tokens_[pos_] : nullptr; }
  bool accept(char kind) {
    if (peek() && peek()->kind == kind) return ++pos_, true;
    return false;
  }
  /// The affine form of f, evaluating it with muparser if it does not contain x. A signed
  /// decimal number (the usual coefficient) is read directly: the value muparser gives it (its
  /// reader is the C library's, the sign exact), without a second muparser per expression,
  /// which cost ~20 us and 6 KB each (a 1e5-agent network reads 2e5 plant coefficients).
  Form value(const Form& f) {
    if (f.has_x) return f;
    const std::string text = s_.substr(f.begin, f.end - f.begin);
    double v;
    if (!number(text, v)) {
      if (!constants_) {
        constants_.emplace();
        for (const auto& p : params_)
          constants_->DefineConst(p.first, p.second);
      }
      constants_->SetExpr(text);
      v = constants_->Eval();
    }
    if (!std::isfinite(v)) throw Fail{};
    return {false, v, 0.0, f.begin, f.end};
  }
  /// True if text is [+-]digits[.digits][e[+-]digits] (at least one digit before the exponent)
  /// and v its value.
  static bool number(const std::string& text, double& v) {
    std::size_t i = 0, digits = 0;
    const auto digit = [&text](std::size_t k) {
      return k < text.size() && std::isdigit(static_cast<unsigned char>(text[k]));
    };
    if (i < text.size() && (text[i] == '+' || text[i] == '-')) ++i;
    for (; digit(i); ++i)
      ++digits;
    if (i < text.size() && text[i] == '.')
      for (++i; digit(i); ++i)
        ++digits;
    if (digits == 0) return false;
    if (i < text.size() && (text[i] == 'e' || text[i] == 'E')) {
      ++i;
      if (i < text.size() && (text[i] == '+' || text[i] == '-')) ++i;
      if (!digit(i)) return false;
      while (digit(i))
        ++i;
    }
    if (i != text.size()) return false;
    char* end = nullptr;
    v = std::strtod(text.c_str(), &end);
    return end == text.c_str() + text.size();
  }
  Form expr() {
    Form f = term();
    while (peek() && (peek()->kind == '+' || peek()->kind == '-')) {
      const char op = tokens_[pos_++].kind;
      Form g = term();
      f = combine(f, g, op);
    }
    return f;
  }
  Form term() {
    Form f = unary();
    while (peek() && (peek()->kind == '*' || peek()->kind == '/')) {
      const char op = tokens_[pos_++].kind;
      Form g = unary();
      f = combine(f, g, op);
    }
    return f;
  }
  Form unary() {
    if (peek() && (peek()->kind == '-' || peek()->kind == '+')) {
      const Token& t = tokens_[pos_++];
      Form f = unary();
      if (f.has_x && t.kind == '-') f.c0 = -f.c0, f.c1 = -f.c1;
      f.begin = t.begin;
      return f;
    }
    return power();
  }
  Form power() {
    Form f = primary();
    if (accept('^')) {
      Form g = unary();
      if (g.has_x) throw Fail{};
      if (!f.has_x) return {false, 0.0, 0.0, f.begin, g.end};
      const double e = value(g).c0;
      if (e != 1.0) throw Fail{};
      f.end = g.end;
    }
    return f;
  }
  Form primary() {
    const Token* t = peek();
    if (!t) throw Fail{};
    ++pos_;
    if (t->kind == 'n') return {false, 0.0, 0.0, t->begin, t->end};
    if (t->kind == '(') {
      Form f = expr();
      const Token* close = peek();
      if (!close || close->kind != ')') throw Fail{};
      ++pos_;
      f.begin = t->begin;
      f.end = close->end;
      return f;
    }
    if (t->kind == 'i') {
      if (t->text == "t" || t->text == "z") throw Fail{};
      if (t->text == "x" && !(peek() && peek()->kind == '('))
        return {true, 0.0, 1.0, t->begin, t->end};
      if (peek() && peek()->kind == '(') {  // a function call: constant unless x is inside
        const std::size_t begin = t->begin;
        int depth = 0;
        std::size_t end;
        do {
          const Token* u = peek();
          if (!u) throw Fail{};
          if (u->kind == '(') ++depth;
          if (u->kind == ')') --depth;
          if (u->kind == 'i' && (u->text == "x" || u->text == "t" || u->text == "z")) throw Fail{};
          end = u->end;
          ++pos_;
        } while (depth > 0);
        return {false, 0.0, 0.0, begin, end};
      }
      return {false, 0.0, 0.0, t->begin, t->end};  // a param or constant
    }
    throw Fail{};
  }
  Form combine(const Form& a0, const Form& b0, char op) {
    const std::size_t begin = a0.begin, end = b0.end;
    if (!a0.has_x && !b0.has_x) return {false, 0.0, 0.0, begin, end};
    const Form a = value(a0), b = value(b0);
    switch (op) {
      case '+':
        return {true, a.c0 + b.c0, a.c1 + b.c1, begin, end};
      case '-':
        return {true, a.c0 - b.c0, a.c1 - b.c1, begin, end};
      case '*':
        if (!a.has_x) return {true, a.c0 * b.c0, a.c0 * b.c1, begin, end};
        if (!b.has_x) return {true, a.c0 * b.c0, a.c1 * b.c0, begin, end};
        throw Fail{};
      case '/':
        if (b.has_x || b.c0 == 0.0) throw Fail{};
        return {true, a.c0 / b.c0, a.c1 / b.c0, begin, end};
    }
    throw Fail{};
  }

  const std::string& s_;
  const Params& params_;
  std::optional<mu::Parser> constants_;  ///< made at the first subexpression that needs it
  std::vector<Token> tokens_;
  std::size_t pos_ = 0;
};

}  // namespace

std::optional<std::pair<double, double>> Expression::affine_in_x() const {
  Impl& im = *impl_;
  if (!im.affine_known) {
    im.affine = affine_form();
    im.affine_known = true;
  }
  return im.affine;
}

std::optional<std::pair<double, double>> Expression::affine_form() const {
  const Impl& im = *impl_;
  if (im.used & (t | z)) return std::nullopt;
  auto form = AffineAnalysis(im.text, im.params).run();
  if (!form) return std::nullopt;
  // Safety net: the form must reproduce muparser's values.
  for (double xv : {-7.25, -0.5, 0.0, 0.375, 3.0, 1234.5}) {
    const double v = (*this)(xv, 0.0, 0.0);
    const double f = form->first + form->second * xv;
    if (!(std::abs(v - f) <= 1e-12 * (1.0 + std::abs(v)))) return std::nullopt;
  }
  return form;
}

void Expression::drop_compiled() const {
  impl_->parser.reset();
}

const std::string& Expression::text() const {
  return impl_->text;
}
bool Expression::uses(Variables v) const {
  return (impl_->used & v) != 0;
}
const Loc& Expression::loc() const {
  return impl_->loc;
}

}  // namespace etopt_sim
