// simulate.hpp - the validated spec on the library: build, --validate report, run.
#pragma once

#include <csignal>
#include <cstddef>
#include <ostream>
#include <stdexcept>
#include <string>

#include "config.hpp"

namespace etopt_sim {

struct RunOptions {
  bool quiet = false;     ///< no closing line, no warnings on stderr, no progress
  bool progress = false;  ///< progress line on stderr (a terminal)
  /// Set (to the signal number) by a signal handler: the run stops at the next sample or
  /// broadcast, marks summary.json "interrupted" and throws Interrupted.
  const volatile std::sig_atomic_t* interrupt = nullptr;
  /// Stop as if interrupted after this many broadcasts / samples (0: no limit; the fuzz
  /// target's budget).
  std::size_t max_broadcasts = 0, max_samples = 0;
  /// The same for plant right-hand-side evaluations, all agents together (0: no limit).
  std::size_t max_evaluations = 0;
};

/// The run was stopped from outside (a signal, or RunOptions' budget: signal() == 0).
class Interrupted : public std::runtime_error {
 public:
  Interrupted(int signal, double time, const std::string& what)
      : std::runtime_error(what), signal_(signal), time_(time) {}
  int signal() const noexcept { return signal_; }
  /// The simulated time reached (the last sample or broadcast written).
  double time() const noexcept { return time_; }

 private:
  int signal_;
  double time_;
};

/// Builds the model (every check of the library included) and prints n, m, rank, rho(C^T C),
/// M_lo, M_hi, the admissible gamma (and kappa) bound, the chosen gamma / r_min, the KKT optimum,
/// the estimated output size and every warning. Writes no file. Throws InputError when the
/// outputs would exceed spec.limits.
void validate(const Spec& spec, std::ostream& out);

/// Builds, checks the output size against spec.limits (InputError before anything is written),
/// runs and writes the outputs into spec.output_dir (see output.hpp). On failure the folder's
/// summary.json says "status": "failed" (or "interrupted") with the reason, and the exception
/// is rethrown for the exit status.
void run(const Spec& spec, const RunOptions& options);

}  // namespace etopt_sim
