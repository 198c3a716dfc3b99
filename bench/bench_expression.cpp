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
//   callable/...                     the same as std::function<double(double, double)>
// Each case evaluates at a new x every call (x moves by 1e-9), so no result is reused.
//
//   bench_expression [--tiny] [google benchmark flags]   (--tiny: one iteration each)
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <string>

#include "expression.hpp"

namespace {

using etopt_sim::Expression;

constexpr double a = 1.3, da = 0.05;

Expression compile(const std::string& text) {
  return Expression::compile(text, Expression::x | Expression::t | Expression::z,
                             {{"a", a}, {"da", da}}, etopt_sim::Loc{}, "bench");
}

void run_expression(benchmark::State& state, const std::string& text) {
  const Expression e = compile(text);
  const std::string who = "bench";
  double x = 0.3, sum = 0.0;
  for (auto _ : state) {
    sum += e.run_value(x, 0.0, 0.01, who);
    x += 1e-9;
  }
  benchmark::DoNotOptimize(sum);
}

void run_two_calls(benchmark::State& state) {
  const Expression p = compile("a*x - 0.2*x^3");
  const std::string who = "bench";
  double x = 0.3, sum = 0.0;
  const double e = 0.01;
  for (auto _ : state) {
    sum += p.run_value(x + e, 0.0, 0.0, who) - p.run_value(x, 0.0, 0.0, who);
    x += 1e-9;
  }
  benchmark::DoNotOptimize(sum);
}

void run_callable(benchmark::State& state, const std::function<double(double, double)>& f) {
  double x = 0.3, sum = 0.0;
  for (auto _ : state) {
    sum += f(x, 0.01);
    x += 1e-9;
  }
  benchmark::DoNotOptimize(sum);
}

double p(double x) {
  return a * x - 0.2 * x * x * x;
}
double dp(double x) {
  return da * x + 0.1 * std::sin(x);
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
  const auto add = [tiny](benchmark::internal::Benchmark* b) {
    if (tiny) b->Iterations(1);
  };
  add(benchmark::RegisterBenchmark("expression/p", run_expression, "a*x - 0.2*x^3"));
  add(benchmark::RegisterBenchmark("expression/dp", run_expression, "da*x + 0.1*sin(x)"));
  add(benchmark::RegisterBenchmark("expression/p+dp", run_expression,
                                   "a*x - 0.2*x^3 + da*x + 0.1*sin(x)"));
  add(benchmark::RegisterBenchmark("expression/increment:fused", run_expression,
                                   "(a*(x + z) - 0.2*(x + z)^3) - (a*x - 0.2*x^3)"));
  add(benchmark::RegisterBenchmark("expression/increment:two_calls", run_two_calls));
  add(benchmark::RegisterBenchmark("expression/cube:variable", run_expression, "x^3"));
  add(benchmark::RegisterBenchmark("expression/cube:sum", run_expression, "(x + z)^3"));
  add(benchmark::RegisterBenchmark("expression/cube:product", run_expression,
                                   "(x + z)*(x + z)*(x + z)"));
  add(benchmark::RegisterBenchmark("callable/p", run_callable,
                                   [](double x, double) { return p(x); }));
  add(benchmark::RegisterBenchmark("callable/p+dp", run_callable,
                                   [](double x, double) { return p(x) + dp(x); }));
  add(benchmark::RegisterBenchmark("callable/increment", run_callable,
                                   [](double x, double e) { return p(x + e) - p(x); }));
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
