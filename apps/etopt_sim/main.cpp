// etopt_sim - simulate distributed constrained optimisation by uncertain agents with
// event-triggered communication (the etopt library) from YAML files; see docs/config.md.
//
//   etopt_sim CONFIG.yaml [--out DIR] [--set key.path=value ...] [--validate] [--quiet]
//
// Exit status: 0 success, 2 invalid input, 3 numerical failure, 1 anything else.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "config.hpp"
#include "etopt/error.hpp"
#include "etopt/version.hpp"
#include "simulate.hpp"

namespace {

constexpr int exit_ok = 0, exit_other = 1, exit_input = 2, exit_numerical = 3;

void report(const char* kind, const std::string& what) {
  std::fprintf(stderr, "etopt_sim: %s%s\n", kind, what.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "etopt_sim " ETOPT_VERSION_STRING
      ": simulate uncertain agents that solve a constrained optimisation problem with "
      "event-triggered communication (config.yaml + network.yaml + problem.yaml in, CSV traces "
      "and summary.json out; see docs/config.md)",
      "etopt_sim"};
  std::string config, out_dir;
  std::vector<std::string> sets;
  bool validate = false, quiet = false;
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
  app.set_version_flag("--version", "etopt_sim " ETOPT_VERSION_STRING);
  app.footer(
      "Exit status: 0 success, 2 invalid input (FILE:LINE:COLUMN: message), 3 numerical "
      "failure, 1 anything else.");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? exit_ok : exit_input;
  }

  try {
    std::vector<etopt_sim::Override> overrides;
    for (const auto& s : sets)
      overrides.push_back(etopt_sim::parse_override(s));
    const etopt_sim::Spec spec = etopt_sim::load_config(config, overrides, out_dir);
    if (validate) {
      etopt_sim::validate(spec, std::cout);
      return exit_ok;
    }
    etopt_sim::RunOptions options;
    options.quiet = quiet;
    options.progress = ::isatty(STDERR_FILENO) != 0;
    etopt_sim::run(spec, options);
    return exit_ok;
  } catch (const etopt_sim::InputError& e) {
    report("", e.what());
    return exit_input;
  } catch (const etopt::invalid_model& e) {
    report("invalid model: ", e.what());
    return exit_input;
  } catch (const etopt::numerical_failure& e) {
    report("numerical failure: ", e.what());
    return exit_numerical;
  } catch (const std::exception& e) {
    report("error: ", e.what());
    return exit_other;
  }
}
