// End-to-end tests of etopt_sim: the built binary is run on small configs (tests/app/) and its
// exit status, messages and output files are checked against CONFIG.md and the KKT optimum.
//
// - Example1.*: the paper's Example 1 (tests/app/ex1, cost_scale 0.04, t_end 20, physical on)
//   converges to (0.7, 0.3, 0.3, 0.7); variants: continuous baseline, optimisation layer only,
//   timed changes against closed-form optima, the params drawn exactly as CONFIG.md specifies.
// - Outputs.*: CSV columns exactly as CONFIG.md, sample times, output.agents.
// - Determinism.*: two runs (and 1 vs 2 threads) give byte-identical CSV files.
// - Overrides.*: --set on scalars, mappings, list elements by id; a misspelt path.
// - Failure.*: a run killed half way (SIGKILL) and a numerically failing run leave no file
//   that looks complete; summary.json says why.
// - Cli.*: --help, --version, --validate, a missing config.
// - BadInput/*: one file per case in tests/app/bad/, each ending with its expectations:
//     # args: extra arguments (default: a normal run into a scratch folder)
//     # expect-exit: N        (default 2)
//     # expect-loc: LINE:COL  (the message starts with FILE:LINE:COL:)
//     # expect: text          (the message contains text; repeatable)
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "app_test_util.hpp"

namespace {

using namespace app_test;

const std::vector<std::string> agents = {"x11", "x12", "x21", "x22"};
const std::vector<double> kkt = {0.7, 0.3, 0.3, 0.7};

// ---- Example 1 end to end ---------------------------------------------------------------------

TEST(Example1, ConvergesToTheKktOptimum) {
  const auto dir = scratch();
  const auto out = dir / "out";
  const Result r = run({ex1, "--out", out.string()}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("etopt_sim: ok", 0), 0u) << r.out;
  const Json s = summary(out);
  for (const char* key : {"status",
                          "n",
                          "m",
                          "rank",
                          "rho_CtC",
                          "M_lo",
                          "M_hi",
                          "gamma",
                          "r_min",
                          "optimum",
                          "final",
                          "max_abs_y_error",
                          "max_abs_x_error",
                          "broadcasts",
                          "broadcasts_total",
                          "min_interval",
                          "scenario_errors",
                          "rhs_evaluations",
                          "wall_seconds",
                          "warnings"})
    EXPECT_TRUE(s.contains(key)) << "summary.json lacks " << key;
  EXPECT_EQ(s["status"], "ok");
  EXPECT_EQ(s["n"], 4);
  EXPECT_EQ(s["m"], 4);
  EXPECT_EQ(s["rank"], 3);
  EXPECT_NEAR(s["rho_CtC"].get<double>(), 4.0, 1e-12);
  EXPECT_NEAR(s["M_lo"].get<double>(), 0.4, 1e-12);  // 2 * 5 * 0.04
  EXPECT_NEAR(s["M_hi"].get<double>(), 1.6, 1e-12);  // 2 * 20 * 0.04
  for (std::size_t i = 0; i < agents.size(); ++i) {
    EXPECT_NEAR(s["optimum"][agents[i]].get<double>(), kkt[i], 1e-12);
    EXPECT_NEAR(s["final"][agents[i]]["y"].get<double>(), kkt[i], 1e-3);
    EXPECT_NEAR(s["final"][agents[i]]["x"].get<double>(), kkt[i], 1e-3);
  }
  EXPECT_LT(s["max_abs_y_error"].get<double>(), 1e-3);
  EXPECT_LT(s["max_abs_x_error"].get<double>(), 1e-3);
  // The admissible bound by hand: f'' = 2a x cost_scale 0.04 = 0.4, 1.2, 1.6, 0.8, so M_lo = 0.4,
  // M_hi = 1.6 and gamma^2 < min{1/12, 0.16 / (2 (5 + 4.8) (3.6))} = 0.16 / 70.56 = 1/441.
  const double bound = s["gamma_bound"].get<double>();
  EXPECT_NEAR(bound, 1.0 / 21.0, 1e-15);
  // gamma auto = 0.9 x bound for every agent and constraint, r_min = 0.5 x gamma.
  ASSERT_EQ(s["gamma"].size(), 8u);
  ASSERT_EQ(s["r_min"].size(), 8u);
  for (const auto& [id, g] : s["gamma"].items()) {
    EXPECT_NEAR(g.get<double>(), 0.9 * bound, 1e-15) << id;
    EXPECT_NEAR(s["r_min"][id].get<double>(), 0.45 * bound, 1e-15) << id;
  }
  // Counts agree with events.csv.
  const auto ev = lines(out / "events.csv");
  EXPECT_EQ(ev.size() - 1, s["broadcasts_total"].get<std::size_t>());
  std::size_t sum = 0;
  for (const auto& [id, c] : s["broadcasts"].items())
    sum += c.get<std::size_t>();
  EXPECT_EQ(sum, s["broadcasts_total"].get<std::size_t>());
  EXPECT_EQ(s["broadcasts"].size(), 8u);
  ASSERT_EQ(s["min_interval"].size(), 8u);
  for (const auto& [id, mi] : s["min_interval"].items())
    EXPECT_GT(mi.get<double>(), 0.0) << id;
  bool rank_warning = false;
  for (const auto& w : s["warnings"])
    rank_warning = rank_warning || w.get<std::string>().find("rank") == 0;
  EXPECT_TRUE(rank_warning);
  // No partial file left behind.
  for (const char* f :
       {"traces.csv.part", "multipliers.csv.part", "events.csv.part", "summary.json.part"})
    EXPECT_FALSE(fs::exists(out / f)) << f;
}

TEST(Example1, ContinuousBaselineConverges) {
  const auto dir = scratch();
  const auto out = dir / "out";
  const Result r = run(
      {ex1, "--out", out.string(), "--quiet", "--set", "simulation.trigger.rule=continuous"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.out.empty()) << "--quiet prints nothing: " << r.out;
  const Json s = summary(out);
  EXPECT_LT(s["max_abs_y_error"].get<double>(), 1e-3);
  EXPECT_LT(s["max_abs_x_error"].get<double>(), 1e-3);
  EXPECT_EQ(s["gamma"]["x11"].get<double>(), 0.0);
  const auto ev = lines(out / "events.csv");
  ASSERT_EQ(ev.size(), 9u);  // header + one init broadcast per agent and constraint
  for (std::size_t k = 1; k < ev.size(); ++k)
    EXPECT_EQ(split(ev[k], ',')[2], "init");
}

TEST(Example1, OptimisationLayerOnly) {
  const auto dir = scratch();
  const auto out = dir / "out";
  const Result r =
      run({ex1, "--out", out.string(), "-q", "--set", "simulation.physical=false"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto tr = lines(out / "traces.csv");
  ASSERT_GT(tr.size(), 10u);
  for (std::size_t k = 1; k < tr.size(); k += 37) {
    const auto f = split(tr[k], ',');
    ASSERT_EQ(f.size(), 8u);
    EXPECT_EQ(f[2], f[3]) << "x is written equal to y: " << tr[k];
    EXPECT_EQ(f[5], "nan");
    EXPECT_EQ(f[6], "nan");
    EXPECT_EQ(f[7], "nan");
  }
  const Json s = summary(out);
  EXPECT_LT(s["max_abs_y_error"].get<double>(), 1e-3);
  EXPECT_TRUE(s["final"]["x11"]["u"].is_null());
}

TEST(Example1, SteppedAffinePlantsAgreeWithTheClosedForm) {
  // Example 1's plants are exactly linear: closed-form propagation by default; with
  // exact_linear = false the same plants are stepped by odeint, their p(y + e) - p(y) and
  // p + dp evaluated from the affine forms. y does not depend on the physical layer (the same
  // bytes); x agrees with the closed form to the stepper's tolerances.
  const auto dir = scratch();
  const Result exact = run({ex1, "--out", (dir / "exact").string(), "-q"}, dir);
  ASSERT_EQ(exact.code, 0) << exact.err;
  const Result stepped = run({ex1, "--out", (dir / "stepped").string(), "-q", "--set",
                              "simulation.integrator.exact_linear=false"},
                             dir);
  ASSERT_EQ(stepped.code, 0) << stepped.err;
  EXPECT_EQ(summary(dir / "exact")["rhs_evaluations"], 0);
  EXPECT_GT(summary(dir / "stepped")["rhs_evaluations"].get<double>(), 1e4);
  const auto a = lines(dir / "exact" / "traces.csv"), b = lines(dir / "stepped" / "traces.csv");
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 1000u);
  double worst = 0.0;
  for (std::size_t k = 1; k < a.size(); ++k) {
    const auto fa = split(a[k], ','), fb = split(b[k], ',');
    ASSERT_EQ(fa[3], fb[3]) << "y differs: " << a[k] << " | " << b[k];
    worst = std::max(worst, std::abs(std::stod(fa[2]) - std::stod(fb[2])));
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(worst, 0.0) << "the stepped run did not step";
}

TEST(Example1, ParamsAreDrawnAsConfigMdSpecifies) {
  const auto dir = scratch();
  const Result r = run({ex1, "--out", (dir / "out").string(), "-q", "--set", "seed=7"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const Json s = summary(dir / "out");
  // mt19937_64(seed); lo + (hi - lo) * (next() >> 11) * 2^-53; agents in order, within an agent
  // the defaults' keys (dbv) first, then the agent's own new keys (da).
  std::mt19937_64 rng(7);
  auto draw = [&](double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1p-53;
  };
  const double da_bound[] = {1.0, 1.5, 2.0, 2.5};
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const double dbv = draw(-0.2, 0.2);
    const double da = draw(-da_bound[i], da_bound[i]);
    EXPECT_EQ(s["params"][agents[i]]["dbv"].get<double>(), dbv) << agents[i];
    EXPECT_EQ(s["params"][agents[i]]["da"].get<double>(), da) << agents[i];
    const auto keys = s["params"][agents[i]].items().begin().key();
    EXPECT_EQ(keys, "dbv") << "merged order: the defaults' keys first";
  }
}

/// Scenario with closed-form optima: min 5 x11^2 + 15 x12^2 + 20 x21^2 + 10 x22^2 + 1.
TEST(Example1, TimedCostChangeReachesTheNewOptimum) {
  const auto dir = scratch();
  const auto out = dir / "out";
  const Result r =
      run({ex1, "--out", out.string(), "-q", "--set",
           "scenario=[{at: 10, cost: {agent: x11, a: 10}}]", "--set", "simulation.t_end=30"},
          dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const Json s = summary(out);
  // With a = 10 for x11: x12 = x21 = 1 - x11, x22 = x11, 20 x11 + 20 x11 - 70 (1 - x11) = 0.
  const double a = 7.0 / 11.0;
  const std::vector<double> want = {a, 1 - a, 1 - a, a};
  for (std::size_t i = 0; i < agents.size(); ++i)
    EXPECT_NEAR(s["optimum"][agents[i]].get<double>(), want[i], 1e-12) << agents[i];
  EXPECT_LT(s["max_abs_y_error"].get<double>(), 1e-3);
  ASSERT_EQ(s["scenario_errors"].size(), 1u);
  EXPECT_EQ(s["scenario_errors"][0]["at"].get<double>(), 10.0);
  EXPECT_LT(s["scenario_errors"][0]["max_abs_y_error"].get<double>(), 1e-2);  // to the old optimum
  std::size_t scenario_rows = 0;
  for (const auto& l : lines(out / "events.csv"))
    if (l.find(",scenario,") != std::string::npos) {
      ++scenario_rows;
      EXPECT_EQ(l.rfind("10,", 0), 0u) << l;
    }
  EXPECT_EQ(scenario_rows, 8u);  // every agent and constraint once
}

TEST(Example1, TimedRhsChangesAtOneInstant) {
  const auto dir = scratch();
  const auto out = dir / "out";
  // Two changes at t = 10 keep the rank-3 rows consistent: agent1 = task1 = 1.2.
  const Result r = run({ex1, "--out", out.string(), "-q", "--set", "simulation.t_end=30", "--set",
                        "scenario=[{at: 10, rhs: {constraint: agent1, scale: 1.2}}, {at: 10, rhs: "
                        "{constraint: task1, value: 1.2}}]"},
                       dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const Json s = summary(out);
  // x12 = x21 = 1.2 - x11, x22 = x11 - 0.2: 10 x11 - 70 (1.2 - x11) + 20 (x11 - 0.2) = 0.
  const std::vector<double> want = {0.88, 0.32, 0.32, 0.68};
  for (std::size_t i = 0; i < agents.size(); ++i)
    EXPECT_NEAR(s["optimum"][agents[i]].get<double>(), want[i], 1e-12) << agents[i];
  EXPECT_LT(s["max_abs_y_error"].get<double>(), 1e-3);
  EXPECT_EQ(s["scenario_errors"].size(), 1u) << "changes at one time are one instant";
  std::size_t scenario_rows = 0;
  for (const auto& l : lines(out / "events.csv"))
    scenario_rows += l.find(",scenario,") != std::string::npos;
  EXPECT_EQ(scenario_rows, 8u);
}

TEST(Example1, ValidatePrintsTheDerivedQuantitiesAndWritesNothing) {
  const auto dir = scratch();
  const auto out = dir / "out";
  const Result r = run({ex1, "--validate", "--out", out.string()}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* word :
       {"n = 4", "m = 4", "rank(C) = 3", "rho(C^T C) = 4", "M_lo = 0.4", "M_hi = 1.6",
        "admissible gamma bound", "gamma = ", "r_min = ", "KKT optimum", "x11  0.7", "x22  0.7",
        "warnings: ", "rank: C has rank 3"})
    EXPECT_NE(r.out.find(word), std::string::npos) << "missing '" << word << "' in\n" << r.out;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Example1, WarningsOfTheReaderGoToStderrAndSummaryLikeTheModels) {
  const auto dir = scratch();
  const auto out = dir / "out";
  const std::vector<std::string> args = {ex1,
                                         "--out",
                                         out.string(),
                                         "--set",
                                         "simulation.t_end=1",
                                         "--set",
                                         "simulation.trigger.period=0.1",
                                         "--set",
                                         "scenario=[{at: 5, rhs: {constraint: task1, "
                                         "value: 1}}]"};
  const std::string ignored =
                        "simulation.trigger.period is used only by rule periodic; ignored "
                        "with rule decentralized",
                    never = "scenario[0] (t = 5): after t_end = 1; this change never happens",
                    model = "rank: C has rank 3";
  const Result r = run(args, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const Json s = summary(out);
  std::vector<std::string> listed;
  for (const auto& w : s["warnings"])
    listed.push_back(w.get<std::string>());
  for (const auto& w : {ignored, never, model}) {
    EXPECT_NE(r.err.find("etopt_sim: warning: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(w), std::string::npos) << "missing '" << w << "' in\n" << r.err;
    EXPECT_EQ(std::count_if(listed.begin(), listed.end(),
                            [&](const std::string& l) { return l.find(w) != std::string::npos; }),
              1)
        << w << " once in summary.json";
  }
  auto quiet = args;
  quiet.push_back("-q");
  EXPECT_EQ(run(quiet, dir).err, "");
}

TEST(Validate, ALongTriggerTableListsTheGivenValuesAndSummarisesTheAutoOnes) {
  const auto dir = scratch();
  // Example 2: 59 generators + 1 constraint, more than validate's 40-row tables.
  const std::string ex2 = repo_root + "/examples/economic_dispatch_118/config_static.yaml";
  const Result r = run({ex2, "--validate", "--set", "simulation.trigger.gamma={g7: 0.01}"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::size_t at = r.out.find("  gamma in [0.01, ");
  ASSERT_NE(at, std::string::npos) << r.out;
  const std::string table = r.out.substr(at, r.out.find("KKT optimum") - at);
  const std::regex shape(
      "  gamma in \\[0\\.01, ([0-9.]+)\\] \\(60 values\\), given:\n"
      "  g7  0\\.01\n"
      "  auto \\(0\\.9 x bound\\) for the other 59: ([0-9.]+)\n"
      "  r_min in \\[0\\.005, [0-9.]+\\] \\(60 values, all auto: 0\\.5 x gamma\\)\n");
  std::smatch m;
  ASSERT_TRUE(std::regex_match(table, m, shape)) << table;
  EXPECT_EQ(m[1], m[2]) << "the auto value is the top of the range";
  EXPECT_EQ(r.out.find("summary.json"), std::string::npos) << "--validate writes none";
}

TEST(Example1, InconsistentRowsPointAtTheRhsThatASetGave) {
  const auto dir = scratch();
  // agent1's rhs alone breaks agent1 + agent2 = task1 + task2; the row the check names is
  // another, but the location is the override the user typed.
  const std::string set = "problem.constraints.agent1.rhs=1.2";
  const Result r = run({ex1, "--validate", "--set", set}, dir);
  ASSERT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(
      r.err.rfind("etopt_sim: --set " + set + ": constraints are inconsistent: constraint ", 0), 0u)
      << r.err;
  for (const char* word : {"agent1", "agent2", "task1", "task2", "require rhs "})
    EXPECT_NE(r.err.find(word), std::string::npos) << word << " in " << r.err;
}

TEST(Example1, DisconnectedAgentLeavesTheProblem) {
  const auto dir = scratch();
  const auto out = dir / "out";
  const Result r = run({ex1, "--out", out.string(), "-q", "--set", "simulation.t_end=60", "--set",
                        "scenario=[{at: 10, disconnect: [x22]}]"},
                       dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const Json s = summary(out);
  // Without x22 the rows force x21 = 1, x12 = 1 and x11 = 0.
  EXPECT_NEAR(s["optimum"]["x11"].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(s["optimum"]["x12"].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(s["optimum"]["x21"].get<double>(), 1.0, 1e-12);
  EXPECT_TRUE(s["optimum"]["x22"].is_null());
  EXPECT_FALSE(s["final"]["x22"]["active"].get<bool>());
  EXPECT_LT(s["max_abs_y_error"].get<double>(), 1e-2);
  // x22 broadcasts no more after t = 10.
  for (const auto& l : lines(out / "events.csv")) {
    const auto f = split(l, ',');
    if (f.size() == 4 && f[1] == "x22") {
      EXPECT_LE(std::stod(f[0]), 10.0) << l;
    }
  }
}

TEST(Example1, ScenarioThatMakesTheRowsInconsistentNamesItsEntry) {
  const auto dir = scratch();
  const auto out = dir / "out";
  // Example 1's rows have rank 3 (agent1 + agent2 = task1 + task2 as rows), so their right-hand
  // sides must keep d_agent1 + d_agent2 = d_task1 + d_task2; scaling agent1's alone breaks that,
  // found only when the change is applied (t = 5).
  const std::string entry = "scenario=[{at: 5, rhs: {constraint: agent1, scale: 1.2}}]";
  const Result r =
      run({ex1, "--out", out.string(), "-q", "--set", "simulation.t_end=6", "--set", entry}, dir);
  ASSERT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--set " + entry + ": scenario[0] (t = 5): constraints are inconsistent"),
            std::string::npos)
      << r.err;
  const Json s = summary(out);
  EXPECT_EQ(s["status"], "failed");
  EXPECT_EQ(s["exit_code"], 2);
  EXPECT_FALSE(fs::exists(out / "traces.csv"));
}

// ---- expression costs, nonlinear plants, every rule
// ----------------------------------------------

const std::string smooth = (source_dir / "smooth" / "config.yaml").string();

/// Independent optimum of the smooth fixture after its changes (k = 2, sum = 1.5).
std::vector<double> smooth_optimum() {
  auto za = [](double lambda) {  // 0.04 z^3 + 4 z = lambda, increasing in z
    double lo = -100, hi = 100;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      (0.04 * mid * mid * mid + 4 * mid < lambda ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  };
  auto total = [&](double lambda) { return za(lambda) + (lambda + 1) / 3 + lambda / 4; };
  double lo = -100, hi = 100;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (total(mid) < 1.5 ? lo : hi) = mid;
  }
  const double lambda = 0.5 * (lo + hi);
  return {za(lambda), (lambda + 1) / 3, lambda / 4};
}

TEST(SmoothCost, ParamChangeAndRhsScaleReachTheNewOptimum) {
  const auto dir = scratch();
  const auto out = dir / "out";
  const Result r = run({smooth, "--out", out.string(), "-q"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const Json s = summary(out);
  const auto want = smooth_optimum();
  const std::vector<std::string> ids = {"a", "b", "c"};
  for (std::size_t i = 0; i < ids.size(); ++i)
    EXPECT_NEAR(s["optimum"][ids[i]].get<double>(), want[i], 1e-9) << ids[i];
  EXPECT_LT(s["max_abs_y_error"].get<double>(), 1e-2);
  EXPECT_LT(s["max_abs_x_error"].get<double>(), 1e-2);
  ASSERT_EQ(s["scenario_errors"].size(), 2u);
  EXPECT_EQ(s["linear_plants"], 2);  // a has sin(x) and a disturbance
}

TEST(SmoothCost, EveryTriggerRuleRuns) {
  for (const char* rule :
       {"decentralized", "centralized", "continuous", "periodic", "absolute", "mixed"}) {
    const auto dir = scratch(std::string(".") + rule);
    const auto out = dir / "out";
    const Result r = run({smooth, "--out", out.string(), "-q", "--set",
                          std::string("simulation.trigger.rule=") + rule, "--set",
                          "simulation.trigger.threshold=0.001", "--set", "scenario=[]"},
                         dir);
    ASSERT_EQ(r.code, 0) << rule << ": " << r.err;
    const Json s = summary(out);
    EXPECT_EQ(s["rule"], rule);
    EXPECT_LT(s["max_abs_y_error"].get<double>(), 1e-2) << rule;
  }
}

// ---- outputs --------------------------------------------------------------------------------

TEST(Outputs, CsvColumnsAreExactlyAsConfigMd) {
  const auto dir = scratch();
  const auto out = dir / "out";
  ASSERT_EQ(run({ex1, "--out", out.string(), "-q", "--set", "simulation.t_end=1"}, dir).code, 0);
  const auto tr = lines(out / "traces.csv"), mu = lines(out / "multipliers.csv"),
             ev = lines(out / "events.csv");
  ASSERT_FALSE(tr.empty());
  ASSERT_FALSE(mu.empty());
  ASSERT_FALSE(ev.empty());
  EXPECT_EQ(tr[0], "t,agent,x,y,y_tilde,u,e_hat,ebar_hat");
  EXPECT_EQ(mu[0], "t,constraint,mu,mu_tilde");
  EXPECT_EQ(ev[0], "t,agent,cause,value");
  // Sample times k * output_dt, t_end included: 21 samples x 4 agents / 4 constraints.
  EXPECT_EQ(tr.size(), 1u + 21u * 4u);
  EXPECT_EQ(mu.size(), 1u + 21u * 4u);
  EXPECT_EQ(split(tr[1], ',')[0], "0");
  EXPECT_EQ(split(tr.back(), ',')[0], "1");
  for (const auto& l : tr)
    EXPECT_EQ(split(l, ',').size(), 8u) << l;
  for (const auto& l : mu)
    EXPECT_EQ(split(l, ',').size(), 4u) << l;
  const std::vector<std::string> causes = {"init",     "threshold", "sync",
                                           "periodic", "central",   "scenario"};
  for (std::size_t k = 1; k < ev.size(); ++k) {
    const auto f = split(ev[k], ',');
    ASSERT_EQ(f.size(), 4u) << ev[k];
    EXPECT_NE(std::find(causes.begin(), causes.end(), f[2]), causes.end()) << ev[k];
  }
  // Numbers round-trip: every value parses back.
  for (std::size_t k = 1; k < tr.size(); ++k)
    for (std::size_t c : {0u, 2u, 3u, 4u, 5u, 6u, 7u}) {
      const auto f = split(tr[k], ',');
      char* end = nullptr;
      std::strtod(f[c].c_str(), &end);
      EXPECT_EQ(*end, '\0') << tr[k];
    }
}

TEST(Outputs, OutputAgentsSelectsTraces) {
  const auto dir = scratch();
  const auto out = dir / "out";
  ASSERT_EQ(run({ex1, "--out", out.string(), "-q", "--set", "simulation.t_end=1", "--set",
                 "output.agents=[x21]"},
                dir)
                .code,
            0);
  const auto tr = lines(out / "traces.csv");
  ASSERT_EQ(tr.size(), 1u + 21u);
  for (std::size_t k = 1; k < tr.size(); ++k)
    EXPECT_EQ(split(tr[k], ',')[1], "x21");
}

// ---- determinism ------------------------------------------------------------------------------

TEST(Determinism, SameInputSameSeedByteIdenticalCsv) {
  const auto dir = scratch();
  const std::vector<std::string> common = {ex1, "-q", "--set",
                                           "simulation.trigger.gamma={x11: 0.03, x12: 0.025}"};
  auto args = [&](const char* o, const char* threads) {
    std::vector<std::string> a = common;
    a.insert(a.end(),
             {"--out", (dir / o).string(), "--set", std::string("simulation.threads=") + threads});
    return a;
  };
  ASSERT_EQ(run(args("a", "1"), dir).code, 0);
  ASSERT_EQ(run(args("b", "1"), dir).code, 0);
  ASSERT_EQ(run(args("c", "2"), dir).code, 0);
  for (const char* f : {"traces.csv", "multipliers.csv", "events.csv"}) {
    const std::string a = read_file(dir / "a" / f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_EQ(a, read_file(dir / "b" / f)) << f << " differs between two identical runs";
    EXPECT_EQ(a, read_file(dir / "c" / f)) << f << " differs between 1 and 2 threads";
  }
  // Heterogeneous gamma: the synchronisation rule acts.
  EXPECT_NE(read_file(dir / "a" / "events.csv").find(",sync,"), std::string::npos);
}

// ---- --set
// ----------------------------------------------------------------------------------------

TEST(Overrides, ScalarsMappingsAndListElementsById) {
  const auto dir = scratch();
  const auto out = dir / "out";
  const Result r = run({ex1, "--out", out.string(), "-q", "--set", "simulation.t_end=2", "--set",
                        "network.defaults.observer.eps=0.02", "--set", "network.agents.x12.x0=0.25",
                        "--set", "problem.constraints.agent1.rhs=1"},
                       dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const Json s = summary(out);
  EXPECT_EQ(s["t_end"].get<double>(), 2.0);
  EXPECT_EQ(s["config"]["simulation"]["t_end"], 2);
  EXPECT_EQ(s["config"]["network"]["defaults"]["observer"]["eps"].get<double>(), 0.02);
  EXPECT_EQ(s["config"]["network"]["agents"][1]["x0"].get<double>(), 0.25);
  const auto tr = lines(out / "traces.csv");
  EXPECT_EQ(split(tr.back(), ',')[0], "2");
  const auto row = split(tr[2], ',');  // t = 0, x12: x(0) = y(0) = y~(0) = x0
  EXPECT_EQ(row[1], "x12");
  EXPECT_EQ(row[2], "0.25");
  EXPECT_EQ(row[3], "0.25");
  EXPECT_EQ(row[4], "0.25");
}

TEST(Overrides, GammaMapIsShownByValidate) {
  const auto dir = scratch();
  const Result r = run({ex1, "--validate", "--set", "simulation.trigger.gamma={x11: 0.0125}",
                        "--set", "simulation.trigger.r_min=0.005"},
                       dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(std::regex_search(r.out, std::regex("\\n +x11 +0\\.0125\\n"))) << r.out;
  EXPECT_NE(r.out.find("r_min = 0.005 for every agent"), std::string::npos) << r.out;
}

TEST(Input, AFileInUtf16IsNamedAsSuch) {
  const auto dir = scratch();
  const fs::path cfg = dir / "config.yaml";
  {
    // "simulation: {t_end: 1}" in UTF-16LE with its byte-order mark (what some editors save).
    std::ofstream f(cfg, std::ios::binary);
    f << '\xff' << '\xfe';
    for (const char c : std::string("simulation: {t_end: 1}\n"))
      f << c << '\0';
  }
  const Result r = run({cfg.string(), "--validate"}, dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "etopt_sim: " + cfg.string() +
                       ":1:1: the file is UTF-16 (its byte-order mark); expected UTF-8 text (save "
                       "it as UTF-8)\n");
}

TEST(Overrides, MisspeltPathIsAnInputErrorWithASuggestion) {
  const auto dir = scratch();
  const Result r = run({ex1, "--validate", "--set", "simulation.t_edn=3"}, dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--set simulation.t_edn=3"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("did you mean 't_end'"), std::string::npos) << r.err;
  // A longer form of a key (or an abbreviation) is suggested too, when only one key fits.
  const Result e = run({ex1, "--validate", "--set", "network.defaults.observer.epsilon=0.01"}, dir);
  EXPECT_EQ(e.code, 2);
  EXPECT_NE(e.err.find("unknown key 'epsilon' (did you mean 'eps'?)"), std::string::npos) << e.err;
  const Result r2 = run({ex1, "--validate", "--set", "simulation.t_end"}, dir);
  EXPECT_EQ(r2.code, 2);
  EXPECT_NE(r2.err.find("key.path=value"), std::string::npos) << r2.err;
  const Result r3 = run({ex1, "--validate", "--set", "network.agents.x99.x0=1"}, dir);
  EXPECT_EQ(r3.code, 2);
  EXPECT_NE(r3.err.find("no element whose id or name is 'x99'"), std::string::npos) << r3.err;
  // An index too large for any integer type is out of range, not an internal error.
  const Result r4 =
      run({ex1, "--validate", "--set", "network.agents.99999999999999999999.x0=1"}, dir);
  EXPECT_EQ(r4.code, 2) << r4.err;
  EXPECT_NE(r4.err.find("is out of range"), std::string::npos) << r4.err;
}

// ---- failures
// -------------------------------------------------------------------------------------

TEST(Failure, KilledRunLeavesNoCompleteLookingFiles) {
  const auto dir = scratch();
  const auto out = dir / "out";
  const pid_t pid =
      spawn({ex1, "--out", out.string(), "-q", "--force", "--set", "simulation.t_end=1e7", "--set",
             "simulation.output_dt=0.001", "--set", "simulation.integrator.exact_linear=false"},
            dir);
  ASSERT_GT(pid, 0);
  // Wait until the run is well under way: the traces have been flushed at least once.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  std::error_code ec;
  while (std::chrono::steady_clock::now() < deadline) {
    const auto size = fs::file_size(out / "traces.csv.part", ec);
    if (!ec && size > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_GT(fs::file_size(out / "traces.csv.part", ec), 0u) << "the run did not start writing";
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  for (const char* f : {"traces.csv", "multipliers.csv", "events.csv"})
    EXPECT_FALSE(fs::exists(out / f)) << f << " looks complete after a killed run";
  if (fs::exists(out / "summary.json")) {
    EXPECT_NE(summary(out)["status"], "ok");
  }
}

TEST(Failure, NumericalFailureSaysSoInSummary) {
  const auto dir = scratch();
  const auto out = dir / "out";
  // gamma far above the admissible bound at cost_scale 1 (gamma M_hi >> 2): y diverges.
  const Result r = run({ex1, "--out", out.string(), "-q", "--set", "simulation.cost_scale=1",
                        "--set", "simulation.physical=false", "--set",
                        "simulation.trigger.gamma=0.5", "--set", "simulation.t_end=1e4"},
                       dir);
  ASSERT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("numerical failure"), std::string::npos) << r.err;
  const Json s = summary(out);
  EXPECT_EQ(s["status"], "failed");
  EXPECT_NE(s["reason"].get<std::string>().find("numerical failure"), std::string::npos);
  EXPECT_EQ(s["exit_code"], 3);
  for (const char* f : {"traces.csv", "multipliers.csv", "events.csv"})
    EXPECT_FALSE(fs::exists(out / f)) << f;
}

TEST(Failure, AnInputErrorBeforeTheRunKeepsTheOldOutputs) {
  const auto dir = scratch();
  const auto out = dir / "out";
  ASSERT_EQ(run({ex1, "--out", out.string(), "-q", "--set", "simulation.t_end=1"}, dir).code, 0);
  const std::vector<std::string> files = {"traces.csv", "multipliers.csv", "events.csv",
                                          "summary.json"};
  std::vector<std::string> before;
  for (const auto& f : files)
    before.push_back(read_file(out / f));
  // Found while reading (a misspelt key), while building (r_min >= gamma) and by the model
  // (rows that no x satisfies): exit 2 before the run starts, as --validate finds them, so the
  // folder keeps the previous run's files and its summary.json (which names its own config).
  for (const std::string set : {"simulation.trigger.gama=0.01", "simulation.trigger.r_min=0.5",
                                "problem.constraints.task1.rhs=1.2"}) {
    const Result r = run({ex1, "--out", out.string(), "-q", "--set", set}, dir);
    EXPECT_EQ(r.code, 2) << set << ": " << r.err;
    for (std::size_t k = 0; k < files.size(); ++k)
      EXPECT_EQ(read_file(out / files[k]), before[k]) << set << ": " << files[k];
    EXPECT_FALSE(fs::exists(out / "traces.csv.part")) << set;
  }
  // An input error found during the run (a scenario change at t = 0.5) replaces them: the run
  // had started, so summary.json says "failed" and no complete CSV is left.
  const Result r = run({ex1, "--out", out.string(), "-q", "--set", "simulation.t_end=1", "--set",
                        "scenario=[{at: 0.5, rhs: {constraint: agent1, scale: 1.2}}]"},
                       dir);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_FALSE(fs::exists(out / "traces.csv"));
  EXPECT_EQ(summary(out)["status"], "failed");
}

// ---- command line
// ---------------------------------------------------------------------------------

TEST(Cli, HelpVersionAndMissingConfig) {
  const auto dir = scratch();
  const Result help = run({"--help"}, dir);
  EXPECT_EQ(help.code, 0);
  for (const char* w : {"--out", "--set", "--validate", "--quiet", "--version"})
    EXPECT_NE(help.out.find(w), std::string::npos) << w;
  const Result version = run({"--version"}, dir);
  EXPECT_EQ(version.code, 0);
  EXPECT_EQ(version.out.rfind("etopt_sim ", 0), 0u) << version.out;
  EXPECT_EQ(run({}, dir).code, 2);
  EXPECT_EQ(run({ex1, "--frobnicate"}, dir).code, 2);
  const Result missing = run({(dir / "nope.yaml").string()}, dir);
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("cannot open file"), std::string::npos) << missing.err;
}

// ---- bad input, one file per case ---------------------------------------------------------------

struct BadCase {
  std::string name;
  fs::path file;
};

std::vector<BadCase> bad_cases() {
  std::vector<BadCase> v;
  for (const auto& e : fs::directory_iterator(source_dir / "bad"))
    if (e.path().extension() == ".yaml") v.push_back({e.path().stem().string(), e.path()});
  std::sort(v.begin(), v.end(), [](const BadCase& a, const BadCase& b) { return a.name < b.name; });
  return v;
}

void PrintTo(const BadCase& c, std::ostream* os) {
  *os << c.file.filename().string();
}

class BadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadInput, ExitStatusAndMessage) {
  const BadCase& c = GetParam();
  int want_exit = 2;
  std::string loc;
  std::vector<std::string> words, extra;
  for (const auto& l : lines(c.file)) {
    auto value = [&](const std::string& key) -> std::optional<std::string> {
      if (l.rfind(key, 0) != 0) return std::nullopt;
      return l.substr(key.size());
    };
    if (auto v = value("# expect-exit: ")) want_exit = std::stoi(*v);
    if (auto v = value("# expect-loc: ")) loc = *v;
    if (auto v = value("# expect: ")) words.push_back(*v);
    if (auto v = value("# args: ")) {
      std::istringstream in(*v);
      for (std::string a; in >> a;)
        extra.push_back(a);
    }
  }
  ASSERT_FALSE(words.empty()) << c.file << " has no '# expect:' line";
  const auto dir = scratch("." + c.name);
  const auto out = dir / "out";
  std::vector<std::string> args = {c.file.string(), "--out", out.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  const Result r = run(args, dir);
  EXPECT_EQ(r.code, want_exit) << r.err;
  // The words are looked for in the messages without the fixture's own path (its file name
  // would otherwise match words such as "eps" or "k1" whatever the message says).
  std::string text = r.err + r.out;
  for (std::size_t at; (at = text.find(c.file.string())) != std::string::npos;)
    text.erase(at, c.file.string().size());
  if (!loc.empty()) {
    const std::string where = c.file.string() + ":" + loc + ":";
    EXPECT_NE(r.err.find(where), std::string::npos) << "expected the location " << where << " in\n"
                                                    << r.err;
  }
  for (const auto& w : words)
    EXPECT_NE(text.find(w), std::string::npos) << "expected '" << w << "' in\n" << text;
  if (want_exit != 0) {
    for (const char* f : {"traces.csv", "multipliers.csv", "events.csv"})
      EXPECT_FALSE(fs::exists(out / f)) << f;
    if (fs::exists(out / "summary.json")) {
      EXPECT_EQ(summary(out)["status"], "failed");
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, BadInput, ::testing::ValuesIn(bad_cases()),
                         [](const ::testing::TestParamInfo<BadCase>& info) {
                           return info.param.name;
                         });

}  // namespace
