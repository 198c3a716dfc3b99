// limits.hpp - size limits checked before a run, so that an input whose outputs or model would
// not fit is refused at once (exit 2) with the estimate and the way round it (--force).
//
// - each YAML file: at most 64 MB (checked before it is read);
// - n and m: at most 250 000 agents and 250 000 constraints (about 22 kB of memory per agent:
//   compiled expressions, steppers, the tree of the config);
// - the CSV outputs: at most 2 GB (2e9 bytes) as estimated from the traced agents, the sample
//   count t_end / output_dt, the constraints and the broadcasts the trigger rule implies.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace etopt_sim {

struct Spec;

struct Limits {
  std::uintmax_t max_file_bytes = 64'000'000;  ///< per YAML file; 0: none
  double max_agents = 250'000;                 ///< n, and separately m; 0: none
  double max_output_bytes = 2e9;               ///< estimated CSV bytes; 0: none
  static Limits none() { return {0, 0.0, 0.0}; }
};

/// Approximate memory of the model per agent (bytes), for messages.
constexpr double bytes_per_agent = 22e3;

/// What a run would write, estimated before it starts.
struct OutputEstimate {
  double samples = 0;  ///< sample times (t_end included)
  double traced = 0;   ///< agents in traces.csv
  double trace_rows = 0, multiplier_rows = 0;
  double event_rows = 0;  ///< a lower bound for the absolute and centralized rules
  /// Of event_rows: those of the rule's rate (t_end / gamma per agent and constraint under
  /// decentralized / mixed, (n + m) t_end / period under periodic), not of t = 0 and changes.
  double rate_event_rows = 0;
  bool events_lower_bound = false;
  double trace_bytes = 0, multiplier_bytes = 0, event_bytes = 0;
  double bytes = 0;  ///< all CSV files together
  /// "traces.csv ~N rows (K agents x S samples), ...", for messages and --validate.
  std::string describe() const;
};

/// What the estimate depends on (shape_of() takes it from a spec).
struct OutputShape {
  double n = 0, m = 0, traced = 0;
  double t_end = 0, output_dt = 0;
  double instants = 1;        ///< broadcast-all instants: t = 0 and each change time
  double threshold_rate = 0;  ///< sum of 1 / gamma (decentralized, mixed)
  double period = 0;          ///< periodic rule (0: not periodic)
  bool rule_unknown = false;  ///< absolute, centralized: events not estimated
  double agent_id_length = 2, constraint_name_length = 2;  ///< mean lengths
};
/// gamma: the n + m values in force (threshold-family rules), else ignored.
OutputShape shape_of(const Spec& spec, const std::vector<double>& gamma);
OutputEstimate estimate_outputs(const OutputShape& shape);
inline OutputEstimate estimate_outputs(const Spec& spec, const std::vector<double>& gamma) {
  return estimate_outputs(shape_of(spec, gamma));
}

/// Throws LimitError when the estimate is above spec.limits: at simulation.t_end, or where
/// events.csv is most of it at the trigger parameter that sets the broadcast rate (the
/// smallest gamma of the n + m in force, the period).
void check_output_size(const Spec& spec, const OutputEstimate& e, const std::vector<double>& gamma);

}  // namespace etopt_sim
