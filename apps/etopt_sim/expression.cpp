// expression.cpp - muparser behind Expression.
#include "expression.hpp"

#include <muParser.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <set>

namespace etopt_sim {

struct Expression::Impl {
  mu::Parser parser;
  double x = 0.0, t = 0.0, z = 0.0;
  std::string text;
  std::string what;
  Loc loc;
  unsigned used = 0;
  unsigned variables = 0;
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

std::string fmt(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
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
  const std::string head = what + " = \"" + text + "\": ";
  if (std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isspace(c); }))
    throw InputError(loc, head + "the expression is empty; expected an expression in " +
                              variable_list(variables, params));
  std::vector<std::string> known;
  try {
    if (variables & x) im.parser.DefineVar("x", &im.x), known.push_back("x");
    if (variables & t) im.parser.DefineVar("t", &im.t), known.push_back("t");
    if (variables & z) im.parser.DefineVar("z", &im.z), known.push_back("z");
    for (const auto& p : params) {
      im.parser.DefineConst(p.first, p.second);
      known.push_back(p.first);
    }
    im.parser.SetExpr(text);
    const auto& vars = im.parser.GetUsedVar();
    if (vars.count("x")) im.used |= x;
    if (vars.count("t")) im.used |= t;
    if (vars.count("z")) im.used |= z;
  } catch (const mu::Parser::exception_type& err) {
    const std::string token = err.GetToken();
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
  im.x = x_value;
  im.t = t_value;
  im.z = z_value;
  double v;
  try {
    v = im.parser.Eval();
  } catch (const mu::Parser::exception_type& err) {
    throw InputError(im.loc, im.what + " = \"" + im.text + "\": cannot evaluate: " + err.GetMsg());
  }
  if (!std::isfinite(v)) {
    std::string at;
    if (im.used & x) at += " x = " + fmt(x_value);
    if (im.used & t) at += std::string(at.empty() ? "" : ",") + " t = " + fmt(t_value);
    if (im.used & z) at += std::string(at.empty() ? "" : ",") + " z = " + fmt(z_value);
    throw InputError(im.loc, im.what + " = \"" + im.text + "\" is " + fmt(v) +
                                 (at.empty() ? "" : " at" + at) + "; expected a finite value");
  }
  return v;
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
