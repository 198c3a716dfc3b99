// bench/bench_expression.cpp - what one evaluation of a plant expression costs in etopt_sim
// (apps/etopt_sim/expression.hpp: muparser behind Expression::run_value, the call its plants
// make in every right-hand side), next to the same function as a C++ callable
// (std::function, what etopt::FunctionPlant holds). The expressions are the nonlinear plant of
// bench/app_per_kink.sh (p = a x - 0.2 x^3, dp = da x + 0.1 sin(x)) and the forms etopt_sim
// could evaluate them in:
//   expression/p, expression/dp      p and dp each on its own
//   expression/p+dp                  their sum as one expression (what etopt_sim evaluates)
//   expression/increment:fused       p(x + z) - p(x) as one expression
//   expression/increment:two_calls   p(x + z) - p(x) as two evaluations of p (what it does)
//   expression/cube:{variable,sum,product}   x^3, (x + z)^3 and (x + z)*(x + z)*(x + z): why
//                                    the fused increment is slower than two calls
//   callable/...                     the same functions from bench_nonlinear.cpp's CubicPlant
//                                    (workloads.hpp), as std::function<double(double, double)>
// Each case evaluates at a new x every call (x moves by 1e-9), so no result is reused.
// Before timing, each expression that has a callable twin is checked against it at three x
// (exit 1 if they differ), so the two sides compute the same function.
//
//   bench_expression [--tiny] [google benchmark flags]   (--tiny: one iteration each)
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>

#include "expression.hpp"
#include "workloads.hpp"

namespace {

using etopt_sim::Expression;

/// bench_nonlinear.cpp's plant (workloads.hpp) with one agent's coefficients; the expressions
/// below are its nominal p and its model error dp as etopt_sim input (bench_run --write-config
/// writes them so), and z (the callables' second argument) stands for the observer's e.
constexpr double a = 1.3, da = 0.05, e = 0.01;
const etopt_bench::CubicPlant plant{a, 1.0, da, 0.0};
constexpr const char* p_text = "a*x - 0.2*x^3";
constexpr const char* dp_text = "da*x + 0.1*sin(x)";
const std::string sum_text = std::string(p_text) + " + " + dp_text;
constexpr const char* fused_text = "(a*(x + z) - 0.2*(x + z)^3) - (a*x - 0.2*x^3)";

double cpp_p(double x, double) {
  return plant.nominal(x, 0.0);
}
double cpp_sum(double x, double) {
  return plant.rate(x, 0.0, 0.0);
}
double cpp_increment(double x, double z) {
  return plant.nominal(x + z, 0.0) - plant.nominal(x, 0.0);
}

Expression compile(const std::string& text) {
  return Expression::compile(text, Expression::x | Expression::t | Expression::z,
                             {{"a", a}, {"da", da}}, etopt_sim::Loc{}, "bench");
}

void run_expression(benchmark::State& state, const std::string& text) {
  const Expression expr = compile(text);
  const std::string who = "bench";
  double x = 0.3, sum = 0.0;
  for (auto _ : state) {
    sum += expr.run_value(x, 0.0, e, who);
    x += 1e-9;
  }
  benchmark::DoNotOptimize(sum);
}

void run_two_calls(benchmark::State& state) {
  const Expression p = compile(p_text);
  const std::string who = "bench";
  double x = 0.3, sum = 0.0;
  for (auto _ : state) {
    sum += p.run_value(x + e, 0.0, 0.0, who) - p.run_value(x, 0.0, 0.0, who);
    x += 1e-9;
  }
  benchmark::DoNotOptimize(sum);
}

/// True iff the expression computes the callable's function (else their times compare nothing).
bool agree(const std::string& text, double (*f)(double, double)) {
  const Expression expr = compile(text);
  for (double x : {-1.3, 0.3, 2.0}) {
    const double v = expr(x, 0.0, e), w = f(x, e);
    if (!(std::abs(v - w) <= 1e-12 * (1.0 + std::abs(w)))) {
      std::fprintf(stderr, "bench_expression: \"%s\" = %.17g at x = %g, its callable %.17g\n",
                   text.c_str(), v, x, w);
      return false;
    }
  }
  return true;
}

void run_callable(benchmark::State& state, const std::function<double(double, double)>& f) {
  double x = 0.3, sum = 0.0;
  for (auto _ : state) {
    sum += f(x, e);
    x += 1e-9;
  }
  benchmark::DoNotOptimize(sum);
}

}  // namespace

int main(int argc, char** argv) {
  bool tiny = false;
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--tiny") == 0)
      tiny = true;
    else
      argv[kept++] = argv[i];
  }
  argc = kept;
  if (!agree(p_text, cpp_p) || !agree(sum_text, cpp_sum) || !agree(fused_text, cpp_increment))
    return 1;
  const auto add = [tiny](benchmark::internal::Benchmark* b) {
    if (tiny) b->Iterations(1);
  };
  add(benchmark::RegisterBenchmark("expression/p", run_expression, p_text));
  add(benchmark::RegisterBenchmark("expression/dp", run_expression, dp_text));
  add(benchmark::RegisterBenchmark("expression/p+dp", run_expression, sum_text));
  add(benchmark::RegisterBenchmark("expression/increment:fused", run_expression, fused_text));
  add(benchmark::RegisterBenchmark("expression/increment:two_calls", run_two_calls));
  add(benchmark::RegisterBenchmark("expression/cube:variable", run_expression, "x^3"));
  add(benchmark::RegisterBenchmark("expression/cube:sum", run_expression, "(x + z)^3"));
  add(benchmark::RegisterBenchmark("expression/cube:product", run_expression,
                                   "(x + z)*(x + z)*(x + z)"));
  add(benchmark::RegisterBenchmark("callable/p", run_callable, cpp_p));
  add(benchmark::RegisterBenchmark("callable/p+dp", run_callable, cpp_sum));
  add(benchmark::RegisterBenchmark("callable/increment", run_callable, cpp_increment));
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
