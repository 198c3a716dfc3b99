// Reliability tests of etopt_sim (issue 6): the built binary under faults.
//
// - Numerical.*: a non-finite state, an exploding state (the automatic bound and
//   simulation.state_bound), a stepper that cannot make progress (eps too small, tolerances
//   too tight), a trigger that fires too often (absolute rule with a tiny threshold, and
//   simulation.max_broadcast_rate) each end the run with exit 3, a message naming the agent,
//   the time and the likely cause, summary.json "failed" with the reason, and no NaN / inf in
//   the partial files.
// - Limits.*: outputs above the size limit, a YAML file above the input limit (1e7 agents) are
//   refused before the run with the estimate and --force; --force lifts them.
// - Interrupt.*: SIGINT / SIGTERM during a run (also between the driver's callbacks) flush the
//   partial files, mark summary.json "interrupted" with the time reached, exit 130 / 143.
// - OutputIntegrity.*: a full disk (a 64 kB tmpfs when mount works, and a file-size limit,
//   RLIMIT_FSIZE, which needs no privileges), an output folder that cannot be created: exit 1,
//   the error named, nothing that looks complete.
// - Determinism.*: byte-identical outputs across runs and thread counts on 118 agents with a
//   stepped physical layer and timed changes, and on the nonlinear fixture.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "app_test_util.hpp"

namespace {

using namespace app_test;

const fs::path fault_dir = source_dir / "fault";

bool contains(const std::string& text, const std::string& word) {
  return text.find(word) != std::string::npos;
}

/// Every field of every row of the CSV files (final or .part) in out is a finite number, an
/// id or a cause word: no nan, no inf.
void expect_no_non_finite(const fs::path& out) {
  std::size_t rows = 0;
  for (const char* name : {"traces.csv", "multipliers.csv", "events.csv"}) {
    for (const std::string suffix : {"", ".part"}) {
      const fs::path p = out / (std::string(name) + suffix);
      if (!fs::exists(p)) continue;
      for (const auto& l : lines(p)) {
        ++rows;
        for (const auto& f : split(l, ',')) {
          std::string v = f;
          if (!v.empty() && (v[0] == '-' || v[0] == '+')) v = v.substr(1);
          EXPECT_TRUE(v != "nan" && v != "inf") << p << ": " << l;
        }
      }
    }
  }
  EXPECT_GT(rows, 0u) << "no output rows at all in " << out;
}

/// A failed run: exit code, message words, summary.json "failed" with reason, who and when;
/// no CSV under its final name.
void expect_failed(const Result& r, const fs::path& out, int code, const std::string& who,
                   const std::vector<std::string>& words) {
  EXPECT_EQ(r.code, code) << r.err;
  for (const auto& w : words)
    EXPECT_TRUE(contains(r.err, w)) << "expected '" << w << "' in\n" << r.err;
  ASSERT_TRUE(fs::exists(out / "summary.json")) << r.err;
  const Json s = summary(out);
  EXPECT_EQ(s["status"], "failed");
  EXPECT_EQ(s["exit_code"], code);
  ASSERT_TRUE(s["reason"].is_string());
  for (const auto& w : words)
    EXPECT_TRUE(contains(s["reason"].get<std::string>(), w)) << w;
  if (!who.empty()) {
    EXPECT_EQ(s["failed_who"], who);
    ASSERT_TRUE(s["failed_at"].is_number()) << s.dump();
    EXPECT_TRUE(contains(r.err, "t = ")) << r.err;
  }
  for (const char* f : {"traces.csv", "multipliers.csv", "events.csv"})
    EXPECT_FALSE(fs::exists(out / f)) << f << " looks complete after a failed run";
}

Result sim_run(const fs::path& dir, std::vector<std::string> args) {
  args.insert(args.begin() + 1, {"--out", (dir / "out").string(), "-q"});
  return run(args, dir);
}

// ---- numerical failures ------------------------------------------------------------------

TEST(Numerical, NonFiniteStateOfABlowingUpPlant) {
  const auto dir = scratch();
  // The divergence bound is lifted so that x really leaves the doubles (x^2 overflows).
  const Result r = sim_run(
      dir, {(fault_dir / "blowup_plant.yaml").string(), "--set", "simulation.state_bound=1e300"});
  expect_failed(r, dir / "out", 3, "a", {"numerical failure", "a", "likely cause"});
  EXPECT_TRUE(contains(r.err, "inf") || contains(r.err, "non-finite")) << r.err;
  expect_no_non_finite(dir / "out");
}

TEST(Numerical, ANonFiniteModelErrorIsNamedWhenEvaluatedWithP) {
  // p and dp both nonlinear: the rate evaluates p + dp as one expression, and a non-finite sum
  // is still reported by the term that is not finite, with its file position and text.
  const auto dir = scratch();
  const Result r = sim_run(dir, {(fault_dir / "nan_model_error.yaml").string()});
  expect_failed(r, dir / "out", 3, "a",
                {"numerical failure", "nan_model_error.yaml:7:61", "agent a: plant.dp",
                 "\"0.05*sqrt(x)\" is nan at x = -"});
  expect_no_non_finite(dir / "out");
}

TEST(Numerical, ExplodingStateBeyondTheAutomaticBound) {
  const auto dir = scratch();
  const Result r = sim_run(dir, {(fault_dir / "unstable_plant.yaml").string()});
  expect_failed(r, dir / "out", 3, "a",
                {"numerical failure", "a: the plant state x", "exceeds the divergence bound",
                 "likely cause: the observer cannot keep this plant tracking y"});
  expect_no_non_finite(dir / "out");
  // The same with the bound set in the config: it fails earlier, at that bound.
  const auto dir2 = scratch(".bound");
  const Result r2 = sim_run(
      dir2, {(fault_dir / "unstable_plant.yaml").string(), "--set", "simulation.state_bound=50"});
  expect_failed(r2, dir2 / "out", 3, "a", {"exceeds the divergence bound 50"});
  EXPECT_LT(summary(dir2 / "out")["failed_at"].get<double>(),
            summary(dir / "out")["failed_at"].get<double>());
}

TEST(Numerical, OptimisationLayerAboveTheStateBound) {
  const auto dir = scratch();
  // y heads for 0.7 (x11, x22): a bound of 0.5 stops it on the way.
  const Result r = sim_run(dir, {ex1, "--set", "simulation.state_bound=0.5"});
  expect_failed(r, dir / "out", 3, "",
                {"numerical failure", "the optimisation layer diverges", "exceeds the bound 0.5"});
  const Json s = summary(dir / "out");
  EXPECT_TRUE(s["failed_who"] == "x11" || s["failed_who"] == "x22") << s["failed_who"];
  expect_no_non_finite(dir / "out");
}

TEST(Numerical, StepperCannotMakeProgressEpsTooSmall) {
  const auto dir = scratch();
  const auto start = std::chrono::steady_clock::now();
  const Result r = sim_run(
      dir, {ex1, "--set", "simulation.integrator.exact_linear=false", "--set",
            "network.defaults.observer.eps=1e-9", "--set", "network.agents.x22.observer.eps=1e-9"});
  expect_failed(r, dir / "out", 3, "x11",
                {"numerical failure", "x11: the stepper cannot make progress",
                 "likely cause: eps = 1e-09 too small"});
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(60)) << "not a hang";
  expect_no_non_finite(dir / "out");
}

TEST(Numerical, StepperCannotMakeProgressTolerancesTooTight) {
  const auto dir = scratch();
  const Result r = sim_run(dir, {ex1, "--set", "simulation.integrator.exact_linear=false", "--set",
                                 "simulation.integrator.rel_tol=1e-300", "--set",
                                 "simulation.integrator.abs_tol=1e-300"});
  // Every plant fails near t = 0.0005; the run reports the failure earliest in simulated time
  // (Driver::keep_failure), whatever the batches or threads: x22's.
  expect_failed(r, dir / "out", 3, "x22",
                {"the stepper cannot make progress", "tolerances too tight"});
  expect_no_non_finite(dir / "out");
}

TEST(Numerical, StepperLimitIsConfigurable) {
  const auto dir = scratch();
  // A normal run needs a few thousand evaluations per agent: a limit of 1000 stops it.
  const Result r = sim_run(dir, {ex1, "--set", "simulation.integrator.exact_linear=false", "--set",
                                 "simulation.t_end=2000", "--set", "simulation.output_dt=1",
                                 "--set", "simulation.integrator.max_evaluations=1000"});
  expect_failed(r, dir / "out", 3, "",
                {"the stepper cannot make progress", "max_evaluations = 1000"});
  // off: no check (validate accepts it).
  const Result r2 = run({ex1, "--validate", "--set", "simulation.integrator.max_evaluations=off"},
                        scratch(".off"));
  EXPECT_EQ(r2.code, 0) << r2.err;
}

TEST(Numerical, ZenoAbsoluteRuleTinyThreshold) {
  const auto dir = scratch();
  const auto start = std::chrono::steady_clock::now();
  const Result r = sim_run(dir, {(fault_dir / "zeno.yaml").string()});
  expect_failed(r, dir / "out", 3, "",
                {"numerical failure", "broadcasts within one unit of time",
                 "exceed max_broadcast_rate", "likely cause: Zeno behaviour of the absolute rule"});
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(60)) << "not a hang";
  expect_no_non_finite(dir / "out");
  // The mixed rule (|e| >= threshold + gamma |g|) with a tiny threshold and a tiny gamma
  // fires every ~gamma: above an explicit limit it stops the same way. (The automatic limit,
  // max(1e4, 100 / min r_min), grows as r_min shrinks.)
  const auto dir2 = scratch(".mixed");
  const Result r2 = sim_run(
      dir2, {(fault_dir / "zeno.yaml").string(), "--set", "simulation.trigger.rule=mixed", "--set",
             "simulation.trigger.gamma=1e-6", "--set", "simulation.trigger.r_min=5e-7", "--set",
             "simulation.max_broadcast_rate=1e4"});
  expect_failed(r2, dir2 / "out", 3, "", {"exceed max_broadcast_rate = 10000", "mixed rule"});
}

TEST(Numerical, MaxBroadcastRateIsConfigurable) {
  const auto dir = scratch();
  // Example 1 broadcasts about 23 times per second per agent: a limit of 5 stops it.
  const Result r = sim_run(dir, {ex1, "--set", "simulation.max_broadcast_rate=5"});
  expect_failed(r, dir / "out", 3, "", {"exceed max_broadcast_rate = 5"});
  expect_no_non_finite(dir / "out");
  const Result ok = sim_run(scratch(".off"), {ex1, "--set", "simulation.max_broadcast_rate=off",
                                              "--set", "simulation.t_end=1"});
  EXPECT_EQ(ok.code, 0) << ok.err;
  const Result bad =
      run({ex1, "--validate", "--set", "simulation.max_broadcast_rate=-3"}, scratch(".bad"));
  EXPECT_EQ(bad.code, 2);
  EXPECT_TRUE(contains(bad.err, "simulation.max_broadcast_rate = -3")) << bad.err;
}

// ---- limits ------------------------------------------------------------------------------

TEST(Limits, OutputsAboveTheLimitAreRefusedBeforeTheRun) {
  const auto dir = scratch();
  const auto out = dir / "out";
  const auto start = std::chrono::steady_clock::now();
  const Result r = run({ex1, "--out", out.string(), "--set", "simulation.t_end=1e9", "--set",
                        "simulation.output_dt=0.001"},
                       dir);
  EXPECT_EQ(r.code, 2) << r.err;
  for (const char* w :
       {"--set simulation.t_end=1e9", "traces.csv 4e+12 rows (4 agents x 1e+12 samples)",
        "above the limit of 2 GB", "--force"})
    EXPECT_TRUE(contains(r.err, w)) << "expected '" << w << "' in\n" << r.err;
  EXPECT_FALSE(fs::exists(out)) << "nothing is written";
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(30));
  // --validate reports the same; with --force it passes (and prints the estimate).
  const Result v = run(
      {ex1, "--validate", "--set", "simulation.t_end=1e9", "--set", "simulation.output_dt=0.001"},
      dir);
  EXPECT_EQ(v.code, 2);
  const Result f = run({ex1, "--validate", "--force", "--set", "simulation.t_end=1e9", "--set",
                        "simulation.output_dt=0.001"},
                       dir);
  EXPECT_EQ(f.code, 0) << f.err;
  EXPECT_TRUE(contains(f.out, "estimated output: traces.csv 4e+12 rows")) << f.out;
  // An ordinary run states its estimate in --validate.
  const Result small = run({ex1, "--validate"}, dir);
  EXPECT_TRUE(contains(small.out,
                       "estimated output: traces.csv 1604 rows (4 agents x 401 "
                       "samples), multipliers.csv 1604 rows"))
      << small.out;
}

TEST(Limits, TooManyBroadcastsNameTheTriggerParameter) {
  const auto dir = scratch();
  const auto out = dir / "out";
  // Example 1's t_end = 20 s: gamma = 1e-9 for x21 alone gives ~2e10 broadcasts of x21;
  // output_dt and output.agents cannot shrink events.csv, so the message names gamma.
  const std::string gamma = "simulation.trigger.gamma={x21: 1e-9}";
  const Result g = run({ex1, "--out", out.string(), "--set", gamma}, dir);
  EXPECT_EQ(g.code, 2) << g.err;
  for (const auto& w :
       {"etopt_sim: --set " + gamma + ": simulation.trigger.gamma = 1e-09 (x21, the smallest)",
        std::string("about t_end / gamma times (t_end = 20 s)"),
        std::string("events.csv about 2e+10 rows"), std::string("raise gamma")})
    EXPECT_TRUE(contains(g.err, w)) << "expected '" << w << "' in\n" << g.err;
  EXPECT_FALSE(contains(g.err, "output_dt")) << g.err;
  const std::string period = "simulation.trigger.period=1e-9";
  const Result p = run(
      {ex1, "--out", out.string(), "--set", "simulation.trigger.rule=periodic", "--set", period},
      dir);
  EXPECT_EQ(p.code, 2) << p.err;
  for (const auto& w : {"etopt_sim: --set " + period + ": simulation.trigger.period = 1e-09 s",
                        std::string("events.csv about 1.6e+11 rows"),
                        std::string("raise simulation.trigger.period")})
    EXPECT_TRUE(contains(p.err, w)) << "expected '" << w << "' in\n" << p.err;
  EXPECT_FALSE(fs::exists(out)) << "nothing is written";
}

TEST(Limits, TenMillionAgentsAreRefusedBeforeTheyAreRead) {
  const auto dir = scratch();
  // 1e7 agents in a network file: 100 MB of YAML, above the 64 MB input limit.
  const fs::path net = dir / "network.yaml";
  {
    std::FILE* f = std::fopen(net.string().c_str(), "wb");
    ASSERT_NE(f, nullptr);
    const std::string line = "  - {id: a}\n";
    std::string block;
    for (int k = 0; k < 10000; ++k)
      block += line;
    std::fputs("agents:\n", f);
    for (int k = 0; k < 1000; ++k)
      std::fwrite(block.data(), 1, block.size(), f);
    std::fclose(f);
  }
  {
    std::ofstream cfg(dir / "config.yaml");
    cfg << "network: network.yaml\nproblem: {costs: {a: {a: 1}}}\nsimulation: {t_end: 1}\n";
  }
  const auto start = std::chrono::steady_clock::now();
  const Result r = run({(dir / "config.yaml").string(), "--out", (dir / "out").string()}, dir);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "config.yaml:1:10:")) << r.err;
  EXPECT_TRUE(contains(r.err, "is 120 MB, above the input limit of 64 MB")) << r.err;
  EXPECT_TRUE(contains(r.err, "--force")) << r.err;
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(20)) << "not read";
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove(net);
}

// ---- interruption ------------------------------------------------------------------------

/// Starts a long run, waits until it has written wait_for (then settle more), sends sig,
/// returns the exit code.
int interrupt_long_run(const fs::path& dir, int sig, const std::vector<std::string>& extra,
                       const char* wait_for = "traces.csv.part",
                       std::chrono::milliseconds settle = std::chrono::milliseconds(200)) {
  std::vector<std::string> args = {ex1, "--out", (dir / "out").string(), "-q", "--force"};
  args.insert(args.end(), extra.begin(), extra.end());
  const pid_t pid = spawn(args, dir);
  EXPECT_GT(pid, 0);
  if (pid <= 0) return -1;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  std::error_code ec;
  while (std::chrono::steady_clock::now() < deadline) {
    const auto size = fs::file_size(dir / "out" / wait_for, ec);
    if (!ec && size > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(settle);
  kill(pid, sig);
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status) + 1000;
}

void expect_interrupted(const fs::path& dir, int code, int want, const char* signal) {
  const fs::path out = dir / "out";
  EXPECT_EQ(code, want) << read_file(dir / "stderr.txt");
  const std::string err = read_file(dir / "stderr.txt");
  EXPECT_TRUE(contains(err, std::string("interrupted by ") + signal)) << err;
  const Json s = summary(out);
  EXPECT_EQ(s["status"], "interrupted");
  EXPECT_EQ(s["signal"], signal);
  EXPECT_EQ(s["exit_code"], want);
  ASSERT_TRUE(s["time_reached"].is_number());
  EXPECT_GT(s["time_reached"].get<double>(), 0.0);
  for (const char* f : {"traces.csv", "multipliers.csv", "events.csv"}) {
    EXPECT_FALSE(fs::exists(out / f)) << f << " looks complete after an interrupted run";
    EXPECT_TRUE(fs::exists(out / (std::string(f) + ".part"))) << f;
  }
  // What was written is flushed: the last complete trace row is at most time_reached.
  const auto tr = lines(out / "traces.csv.part");
  ASSERT_GT(tr.size(), 1u);
  EXPECT_EQ(tr[0], "t,agent,x,y,y_tilde,u,e_hat,ebar_hat");
  const auto last = split(tr.back(), ',');
  ASSERT_EQ(last.size(), 8u) << "the partial file ends with a complete row: " << tr.back();
  EXPECT_LE(std::stod(last[0]), s["time_reached"].get<double>());
  expect_no_non_finite(out);
}

TEST(Interrupt, SigintDuringARun) {
  const auto dir = scratch();
  const int code = interrupt_long_run(
      dir, SIGINT,
      {"--set", "simulation.t_end=1e6", "--set", "simulation.integrator.exact_linear=false"});
  expect_interrupted(dir, code, 130, "SIGINT");
}

TEST(Interrupt, SigtermDuringARun) {
  const auto dir = scratch();
  const int code = interrupt_long_run(
      dir, SIGTERM,
      {"--set", "simulation.t_end=1e6", "--set", "simulation.integrator.exact_linear=false"});
  expect_interrupted(dir, code, 143, "SIGTERM");
}

TEST(Interrupt, SigintWithTheEventWriterOnAThread) {
  const auto dir = scratch();
  const int code = interrupt_long_run(
      dir, SIGINT,
      {"--set", "simulation.t_end=1e6", "--set", "simulation.integrator.exact_linear=false",
       "--set", "simulation.threads=2"});
  expect_interrupted(dir, code, 130, "SIGINT");
  // The event rows handed over before the signal are written whole.
  const auto ev = lines(dir / "out" / "events.csv.part");
  ASSERT_GT(ev.size(), 1u);
  EXPECT_EQ(ev[0], "t,agent,cause,value");
  EXPECT_EQ(split(ev.back(), ',').size(), 4u) << ev.back();
}

TEST(Interrupt, SigtermBetweenCallbacks) {
  // The continuous baseline sampled only at 0 and t_end: between them the driver calls nothing
  // of the app but the plants' right-hand sides, where the flag is polled too. Its CSVs stay
  // empty (buffered) until the end, so the signal follows the "running" summary.json, 1.5 s
  // later (the run is then thousands of seconds past t = 0).
  const auto dir = scratch();
  const int code =
      interrupt_long_run(dir, SIGTERM,
                         {"--set", "simulation.t_end=1e6", "--set", "simulation.output_dt=1e6",
                          "--set", "simulation.trigger.rule=continuous"},
                         "summary.json", std::chrono::milliseconds(1500));
  const fs::path out = dir / "out";
  EXPECT_EQ(code, 143) << read_file(dir / "stderr.txt");
  const Json s = summary(out);
  EXPECT_EQ(s["status"], "interrupted");
  EXPECT_GT(s["time_reached"].get<double>(), 0.0);
  EXPECT_FALSE(fs::exists(out / "events.csv"));
}

// ---- output integrity --------------------------------------------------------------------

void expect_nothing_complete(const fs::path& out) {
  for (const char* f : {"traces.csv", "multipliers.csv", "events.csv"})
    EXPECT_FALSE(fs::exists(out / f)) << f << " looks complete after a write error";
  if (fs::exists(out / "summary.json")) {
    const std::string text = read_file(out / "summary.json");
    EXPECT_FALSE(contains(text, "\"status\": \"ok\"")) << text;
  }
}

TEST(OutputIntegrity, FullDiskOnASmallTmpfs) {
  const auto dir = scratch();
  const fs::path mnt = dir / "tiny";
  fs::create_directories(mnt);
  if (geteuid() != 0 || ::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=64k") != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here (needs root); RLIMIT_FSIZE test covers it";
  const fs::path out = mnt / "out";
  const Result r = run({ex1, "--out", out.string(), "-q"}, dir);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_TRUE(contains(r.err, "No space left on device")) << r.err;
  EXPECT_TRUE(contains(r.err, "output error") || contains(r.err, "incomplete")) << r.err;
  expect_nothing_complete(out);
  ::umount(mnt.c_str());
}

/// Runs etopt_sim with files limited to max_bytes (writes beyond fail with EFBIG).
Result run_with_file_size_limit(const std::vector<std::string>& args, const fs::path& dir,
                                rlim_t max_bytes) {
  Result r;
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string out = (dir / "stdout.txt").string(), err = (dir / "stderr.txt").string();
    std::freopen(out.c_str(), "w", stdout);
    std::freopen(err.c_str(), "w", stderr);
    // SIGXFSZ keeps its default action (ending the process): etopt_sim must ignore it itself.
    signal(SIGXFSZ, SIG_DFL);
    rlimit lim{max_bytes, max_bytes};
    setrlimit(RLIMIT_FSIZE, &lim);
    std::vector<std::string> all = {sim};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all)
      argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(sim.c_str(), argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = read_file(dir / "stdout.txt");
  r.err = read_file(dir / "stderr.txt");
  return r;
}

TEST(OutputIntegrity, WriteErrorWhenAFileCannotGrow) {
  const auto dir = scratch();
  const fs::path out = dir / "out";
  // traces.csv of Example 1 is about 700 kB: a 100 kB file-size limit fails it mid-run.
  const Result r = run_with_file_size_limit({ex1, "--out", out.string(), "-q"}, dir, 100000);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_TRUE(contains(r.err, "output error: cannot write")) << r.err;
  EXPECT_TRUE(contains(r.err, "traces.csv.part")) << r.err;
  EXPECT_TRUE(contains(r.err, "File too large")) << r.err;
  expect_nothing_complete(out);
  const Json s = summary(out);  // small enough to be written
  EXPECT_EQ(s["status"], "failed");
  EXPECT_EQ(s["exit_code"], 1);
  EXPECT_TRUE(contains(s["reason"].get<std::string>(), "output error")) << s.dump();
}

TEST(OutputIntegrity, WriteErrorOfTheEventWriterThread) {
  // With simulation.threads = 2, events.csv is formatted and written by a thread of its own.
  // Its write error (events.csv of Example 1 is about 200 kB, traces.csv small with one sample
  // interval) must end the run as the same error does without the thread.
  for (const char* threads : {"1", "2"}) {
    const auto dir = scratch();
    const fs::path out = dir / "out";
    const Result r = run_with_file_size_limit(
        {ex1, "--out", out.string(), "-q", "--set", "simulation.output_dt=10", "--set",
         std::string("simulation.threads=") + threads},
        dir, 100000);
    EXPECT_EQ(r.code, 1) << threads << " threads: " << r.err;
    EXPECT_TRUE(contains(r.err, "output error: cannot write")) << r.err;
    EXPECT_TRUE(contains(r.err, "events.csv.part")) << r.err;
    EXPECT_TRUE(contains(r.err, "File too large")) << r.err;
    expect_nothing_complete(out);
    const Json s = summary(out);
    EXPECT_EQ(s["status"], "failed");
    EXPECT_EQ(s["exit_code"], 1);
    EXPECT_TRUE(contains(s["reason"].get<std::string>(), "events.csv.part")) << s.dump();
  }
}

TEST(OutputIntegrity, WriteErrorAtTheEnd) {
  const auto dir = scratch();
  const fs::path out = dir / "out";
  // Small outputs (t_end = 1) fit in the buffers until the end: the error shows when they are
  // flushed at the commit, and nothing is renamed.
  const Result r = run_with_file_size_limit(
      {ex1, "--out", out.string(), "-q", "--set", "simulation.t_end=1"}, dir, 4000);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_TRUE(contains(r.err, "cannot write")) << r.err;
  expect_nothing_complete(out);
}

TEST(OutputIntegrity, OutputFolderCannotBeCreated) {
  const auto dir = scratch();
  {
    std::ofstream f(dir / "a_file");
    f << "x";
  }
  const Result r = run({ex1, "--out", (dir / "a_file" / "out").string(), "-q"}, dir);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_TRUE(contains(r.err, "cannot create the output folder")) << r.err;
  // One message: nothing of the run was written, so nothing is "incomplete".
  const Result f = run({ex1, "--out", (dir / "a_file").string(), "-q"}, dir);
  EXPECT_EQ(f.code, 1) << f.err;
  EXPECT_EQ(f.err, "etopt_sim: output error: cannot create the output folder '" +
                       (dir / "a_file").string() + "': Not a directory\n");
  const Result r2 = run({ex1, "--out", "/proc/etopt_sim_test_out", "-q"}, dir);
  EXPECT_EQ(r2.code, 1) << r2.err;
  EXPECT_TRUE(contains(r2.err, "cannot create the output folder")) << r2.err;
}

// ---- determinism -------------------------------------------------------------------------

/// summary.json without wall_seconds (the one value that differs between identical runs) and
/// the config's thread count (the echo of the input that differs on purpose).
std::string summary_without_wall(const fs::path& out) {
  Json s = summary(out);
  s.erase("wall_seconds");
  s["config"]["simulation"].erase("threads");
  s["config"]["simulation"].erase("partition");  // (the config as given: the same results)
  return s.dump();
}

void expect_identical(const fs::path& a, const fs::path& b, const std::string& what) {
  for (const char* f : {"traces.csv", "multipliers.csv", "events.csv"}) {
    const std::string x = read_file(a / f);
    EXPECT_FALSE(x.empty()) << f;
    EXPECT_TRUE(x == read_file(b / f)) << f << " differs: " << what;
  }
  EXPECT_TRUE(summary_without_wall(a) == summary_without_wall(b))
      << "summary.json differs: " << what;
}

TEST(Determinism, EconomicDispatchAcrossRunsAndThreadCounts) {
  const auto dir = scratch();
  const std::string cfg = repo_root + "/examples/economic_dispatch_118/config.yaml";
  auto go = [&](const char* name, const char* threads) {
    const Result r =
        run({cfg, "--out", (dir / name).string(), "-q", "--set", "simulation.t_end=21", "--set",
             "simulation.output_dt=0.1", "--set", "simulation.integrator.exact_linear=false",
             "--set", std::string("simulation.threads=") + threads},
            dir);
    ASSERT_EQ(r.code, 0) << r.err;
  };
  go("t1a", "1");
  go("t1b", "1");
  go("t2", "2");
  go("t3", "3");
  expect_identical(dir / "t1a", dir / "t1b", "two identical runs");
  expect_identical(dir / "t1a", dir / "t2", "1 vs 2 threads");
  expect_identical(dir / "t1a", dir / "t3", "1 vs 3 threads");
  // The run crossed the timed changes at t = 20.
  EXPECT_TRUE(contains(read_file(dir / "t1a" / "events.csv"), ",scenario,"));
}

TEST(Determinism, NonlinearPlantsAndSeedsAcrossThreadCounts) {
  const auto dir = scratch();
  const std::string cfg = (source_dir / "smooth" / "config.yaml").string();
  for (const char* threads : {"1", "2"})
    for (const char* run_name : {"a", "b"}) {
      const std::string name = std::string(threads) + run_name;
      const Result r = run({cfg, "--out", (dir / name).string(), "-q", "--set",
                            std::string("simulation.threads=") + threads},
                           dir);
      ASSERT_EQ(r.code, 0) << r.err;
    }
  expect_identical(dir / "1a", dir / "1b", "two identical runs");
  expect_identical(dir / "1a", dir / "2a", "1 vs 2 threads");
  expect_identical(dir / "2a", dir / "2b", "two runs on 2 threads");
}

// simulation.partition: a 2000-agent path with pairwise constraints and heterogeneous gamma,
// where two halves of the network run side by side (the partitioned loop): the same bytes as
// one thread, as two threads without it, and across runs.
TEST(Determinism, PartitionedLoopAcrossThreadCounts) {
  const auto dir = scratch();
  const int n = 2000;
  std::ostringstream y;
  y << "network:\n  agents:\n";
  for (int i = 0; i < n; ++i)
    y << "    - {id: a" << i << ", x0: " << 0.1 * (i % 7) << ", plant: {p: \"-x\", b: 1}}\n";
  y << "  edges:\n";
  for (int i = 0; i + 1 < n; ++i)
    y << "    - [a" << i << ", a" << i + 1 << "]\n";
  y << "problem:\n  costs:\n";
  for (int i = 0; i < n; ++i)
    y << "    a" << i << ": {a: " << 1.0 + 0.5 * (i % 3) << "}\n";
  y << "  constraints:\n";
  for (int i = 0; i + 1 < n; ++i)
    y << "    - {name: c" << i << ", terms: {a" << i << ": 1, a" << i + 1 << ": 1}, rhs: 1}\n";
  y << "simulation:\n  t_end: 0.4\n  output_dt: 0.05\n  trigger:\n    gamma:\n";
  for (int i = 0; i < n; ++i)
    y << "      a" << i << ": " << 0.02 + 0.0007 * ((i * 37) % 100) << "\n";
  const fs::path cfg = dir / "chain.yaml";
  { std::ofstream(cfg) << y.str(); }
  auto go = [&](const std::string& name, const char* threads, const char* partition) {
    const Result r = run({cfg.string(), "--out", (dir / name).string(), "-q", "--set",
                          std::string("simulation.threads=") + threads, "--set",
                          std::string("simulation.partition=") + partition},
                         dir);
    ASSERT_EQ(r.code, 0) << r.err;
  };
  go("t1", "1", "always");
  go("t2a", "2", "always");
  go("t2b", "2", "always");
  go("t2off", "2", "off");
  go("t3", "3", "always");
  expect_identical(dir / "t1", dir / "t2a", "1 thread vs 2 partitioned");
  expect_identical(dir / "t2a", dir / "t2b", "two partitioned runs");
  expect_identical(dir / "t1", dir / "t2off", "1 thread vs 2 without it");
  expect_identical(dir / "t1", dir / "t3", "1 thread vs 3 partitioned");
  EXPECT_GT(read_file(dir / "t1" / "events.csv").size(), 1000000u) << "a run with broadcasts";
}

TEST(Determinism, TheSeedDecidesTheDraws) {
  const auto dir = scratch();
  for (const char* name : {"s1a", "s1b", "s2"}) {
    const Result r = run({ex1, "--out", (dir / name).string(), "-q", "--set", "simulation.t_end=2",
                          "--set", std::string("seed=") + (name[1] == '1' ? "1" : "2")},
                         dir);
    ASSERT_EQ(r.code, 0) << r.err;
  }
  expect_identical(dir / "s1a", dir / "s1b", "same seed");
  EXPECT_NE(read_file(dir / "s1a" / "traces.csv"), read_file(dir / "s2" / "traces.csv"))
      << "another seed draws other model errors";
}

}  // namespace
