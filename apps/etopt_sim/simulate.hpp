// simulate.hpp - the validated spec on the library: build, --validate report, run.
#pragma once

#include <ostream>
#include <string>

#include "config.hpp"

namespace etopt_sim {

struct RunOptions {
  bool quiet = false;     ///< no closing line, no warnings on stderr, no progress
  bool progress = false;  ///< progress line on stderr (a terminal)
};

/// Builds the model (every check of the library included) and prints n, m, rank, rho(C^T C),
/// M_lo, M_hi, the admissible gamma (and kappa) bound, the chosen gamma / r_min, the KKT optimum
/// and every warning. Writes no file.
void validate(const Spec& spec, std::ostream& out);

/// Builds, runs and writes the outputs into spec.output_dir (see output.hpp). On failure the
/// folder's summary.json says "status": "failed" with the reason, and the exception is
/// rethrown for the exit status.
void run(const Spec& spec, const RunOptions& options);

}  // namespace etopt_sim
