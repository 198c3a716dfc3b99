// etopt_sim - simulate distributed constrained optimisation by uncertain agents with
// event-triggered communication (the etopt library) from YAML files; see docs/config.md.
//
//   etopt_sim CONFIG.yaml [--out DIR] [--set key.path=value ...] [--validate] [--quiet] [--force]
//
// Exit status: 0 success, 2 invalid input (or above a size limit), 3 numerical failure,
// 130 / 143 interrupted by SIGINT / SIGTERM, 1 anything else (output errors, ...).
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <iostream>
#include <new>
#include <string>
#include <vector>

#include "config.hpp"
#include "etopt/error.hpp"
#include "etopt/version.hpp"
#include "output.hpp"
#include "simulate.hpp"

namespace {

constexpr int exit_ok = 0, exit_other = 1, exit_input = 2, exit_numerical = 3;

volatile std::sig_atomic_t interrupt_signal = 0;

extern "C" void on_interrupt(int sig) {
  interrupt_signal = sig;
}

/// SIGINT / SIGTERM set a flag that the run polls at every sample and broadcast; the handler
/// is reset by its first call (SA_RESETHAND), so a second signal ends the process at once.
void install_interrupt_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

void report(const char* kind, const std::string& what) {
  std::fprintf(stderr, "etopt_sim: %s%s\n", kind, what.c_str());
}

/// The command line and the run; the failures with an exit status of their own are reported
/// here, the rest by main(), so that nothing escapes as a crash.
int run_cli(int argc, char** argv) {
  CLI::App app{
      "etopt_sim " ETOPT_VERSION_STRING
      ": simulate uncertain agents that solve a constrained optimisation problem with "
      "event-triggered communication (config.yaml + network.yaml + problem.yaml in, CSV traces "
      "and summary.json out; see docs/config.md)",
      "etopt_sim"};
  std::string config, out_dir;
  std::vector<std::string> sets;
  bool validate = false, quiet = false, force = false;
  app.add_option("config", config, "config.yaml (it names network.yaml and problem.yaml)")
      ->required();
  app.add_option("--out", out_dir,
                 "output folder (overrides output.dir; relative to the current folder)");
  app.add_option("--set", sets,
                 "override a key of the config, e.g. --set simulation.t_end=20 --set "
                 "network.defaults.observer.eps=0.001 (repeatable; the value is YAML)")
      ->allow_extra_args(false)
      ->type_name("KEY.PATH=VALUE");
  app.add_flag("--validate", validate,
               "check everything, print n, m, rank, rho(C^T C), M_lo, M_hi, the admissible gamma "
               "bound, gamma / r_min, the KKT optimum and the warnings; write nothing");
  app.add_flag("--quiet,-q", quiet, "no closing summary line, no warnings or progress on stderr");
  app.add_flag("--force", force,
               "lift the size limits (64 MB per YAML file, 250000 agents or constraints, 2 GB of "
               "estimated CSV output)");
  app.set_version_flag("--version", "etopt_sim " ETOPT_VERSION_STRING);
  app.footer(
      "Exit status: 0 success, 2 invalid input (FILE:LINE:COLUMN: message) or above a size "
      "limit, 3 numerical failure, 130 / 143 interrupted (SIGINT / SIGTERM), 1 anything else "
      "(output errors, ...).");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? exit_ok : exit_input;
  }

  try {
    std::vector<etopt_sim::Override> overrides;
    overrides.reserve(sets.size());
    for (const auto& s : sets)
      overrides.push_back(etopt_sim::parse_override(s));
    etopt_sim::LoadOptions load;
    if (force) load.limits = etopt_sim::Limits::none();
    const etopt_sim::Spec spec = etopt_sim::load_config(config, overrides, out_dir, load);
    if (validate) {
      etopt_sim::validate(spec, std::cout);
      return exit_ok;
    }
    etopt_sim::RunOptions options;
    options.quiet = quiet;
    options.progress = ::isatty(STDERR_FILENO) != 0;
    options.interrupt = &interrupt_signal;
    install_interrupt_handlers();
    // A file-size limit (RLIMIT_FSIZE) then fails a write with EFBIG - an output error, exit 1,
    // summary.json "failed" - instead of killing the process with SIGXFSZ mid-write.
    ::signal(SIGXFSZ, SIG_IGN);
    etopt_sim::run(spec, options);
    return exit_ok;
  } catch (const etopt_sim::Interrupted& e) {
    report("", std::string(e.what()) + " at t = " + etopt_sim::format_number(e.time()) +
                   " s; the partial outputs are .part files, summary.json says \"interrupted\"");
    return e.signal() > 0 ? 128 + e.signal() : exit_other;
  } catch (const etopt_sim::InputError& e) {
    report("", e.what());
    return exit_input;
  } catch (const etopt::invalid_model& e) {
    report("invalid model: ", e.what());
    return exit_input;
  } catch (const etopt::numerical_failure& e) {
    report("numerical failure: ", e.what());
    return exit_numerical;
  } catch (const etopt_sim::OutputError& e) {
    report("output error: ", e.what());
    return exit_other;
  }  // anything else: main()
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run_cli(argc, argv);
  } catch (const std::bad_alloc&) {
    report("error: ", "out of memory");
  } catch (const std::exception& e) {
    report("error: ", e.what());
  } catch (...) {
    report("error: ", "an unknown exception");
  }
  return exit_other;
}
