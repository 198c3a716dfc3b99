// fuzz_input.cpp - the libFuzzer entry point over etopt_sim's whole input path.
//
// One input is three YAML documents: config.yaml, then network.yaml after a line
// "#%network", then problem.yaml after a line "#%problem" (both markers are YAML comments, so
// an input is also readable YAML). The config's `network` / `problem` file names (any name
// containing "network" / "problem") resolve to those documents; anything else is a missing
// file. The input goes through load_config (parsing, --set-free overrides, merging, draws,
// expressions, every check), --validate's report, and a short run with its outputs, capped so
// that one execution stays fast: t_end <= 0.25 s, at most 16 samples, 1500 broadcasts and
// 4e5 plant evaluations (then the run stops as "interrupted"), eps >= 1e-3, at most 40 agents
// and constraints. Expected failures (input errors, numerical failures, the budget) return
// normally; anything else - a crash, a sanitizer report, an uncaught exception - is a finding.
//
// Built with -fsanitize=fuzzer it is the fuzz target (fuzz/README.md); built without it and
// linked with replay_main.cpp it replays committed inputs as a regression test.
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "config.hpp"
#include "etopt/error.hpp"
#include "output.hpp"
#include "simulate.hpp"

namespace {

namespace fs = std::filesystem;

struct Documents {
  std::string config, network, problem;
};

Documents split(std::string_view in) {
  Documents d;
  auto cut = [&](std::string_view marker, std::string& before) {
    const std::string m = "\n" + std::string(marker);
    const std::size_t at = in.find(m);
    if (at == std::string_view::npos) {
      before = std::string(in);
      in = {};
      return;
    }
    before = std::string(in.substr(0, at + 1));
    in.remove_prefix(std::min(in.size(), at + m.size()));
  };
  cut("#%network", d.config);
  cut("#%problem", d.network);
  d.problem = std::string(in);
  return d;
}

const std::string& out_dir() {
  static const std::string dir = [] {
    const char* base = std::getenv("ETOPT_FUZZ_OUT");
    fs::path p = base ? fs::path(base)
                      : (fs::exists("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path());
    p /= "etopt_fuzz." + std::to_string(::getpid());
    return p.string();
  }();
  return dir;
}

/// Keeps one execution short without changing what is checked.
void cap(etopt_sim::Spec& spec) {
  auto& sim = spec.sim;
  sim.t_end = std::min(sim.t_end, 0.25);
  sim.output_dt = std::max(sim.output_dt, sim.t_end / 16.0);
  sim.threads = std::min(sim.threads, 2);
  sim.max_evaluations = 0.0;  // the budget below ends slow runs
  if (sim.max_dt > 0) sim.max_dt = std::max(sim.max_dt, 1e-4);
  sim.trigger.period = std::max(sim.trigger.period, 1e-3);
  for (auto& a : spec.agents)
    a.observer.eps = std::max(a.observer.eps, 1e-3);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 64 * 1024) return 0;
  const Documents docs = split(std::string_view(reinterpret_cast<const char*>(data), size));
  etopt_sim::LoadOptions load;
  load.limits.max_agents = 40;
  load.read_file = [&](const std::string& path, const etopt_sim::Loc* ref) {
    const std::string name = fs::path(path).filename().string();
    if (path == "fuzz/config.yaml") return etopt_sim::parse_yaml_document(docs.config, path);
    if (name.find("network") != std::string::npos)
      return etopt_sim::parse_yaml_document(docs.network, path);
    if (name.find("problem") != std::string::npos)
      return etopt_sim::parse_yaml_document(docs.problem, path);
    const std::string msg = "cannot open file '" + path + "'";
    if (ref) throw etopt_sim::InputError(*ref, msg);
    throw etopt_sim::InputError(msg);
  };
  std::vector<etopt_sim::Override> overrides;
  try {
    etopt_sim::Spec spec = etopt_sim::load_config("fuzz/config.yaml", overrides, out_dir(), load);
    cap(spec);
    {
      std::ostringstream report;
      etopt_sim::validate(spec, report);
    }
    etopt_sim::RunOptions options;
    options.quiet = true;
    options.max_broadcasts = 1500;
    options.max_samples = 16;
    options.max_evaluations = 400'000;
    etopt_sim::run(spec, options);
  } catch (const etopt_sim::InputError&) {
  } catch (const etopt::invalid_model&) {
  } catch (const etopt::numerical_failure&) {
  } catch (const etopt_sim::Interrupted&) {
  } catch (const etopt_sim::OutputError&) {
  }
  return 0;
}
