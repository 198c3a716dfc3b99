// limits.cpp - output-size estimate and its check (limits.hpp).
#include "limits.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "config.hpp"

namespace etopt_sim {

namespace {

// Bytes per CSV row beside the id: a number is at most 24 characters in the shortest
// round-trip form, 18 on average.
constexpr double number_bytes = 18.0;

std::string count(double v) {
  char buf[40];
  if (v < 1e6)
    std::snprintf(buf, sizeof buf, "%.0f", v);
  else
    std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

double mean_length(const std::vector<std::string>& names) {
  if (names.empty()) return 0.0;
  double s = 0.0;
  for (const auto& n : names)
    s += static_cast<double>(n.size());
  return s / static_cast<double>(names.size());
}

}  // namespace

std::string OutputEstimate::describe() const {
  return "traces.csv " + count(trace_rows) + " rows (" + count(traced) + " agents x " +
         count(samples) + " samples), multipliers.csv " + count(multiplier_rows) +
         " rows, events.csv " + (events_lower_bound ? "at least " : "about ") + count(event_rows) +
         " rows: about " + format_bytes(bytes);
}

OutputShape shape_of(const Spec& spec, const std::vector<double>& gamma) {
  OutputShape sh;
  const auto& sim = spec.sim;
  sh.n = spec.n();
  sh.m = spec.m();
  sh.traced = static_cast<double>(std::count(spec.traced.begin(), spec.traced.end(), 1));
  sh.t_end = sim.t_end;
  sh.output_dt = sim.output_dt;
  for (std::size_t j = 0; j < spec.scenario.size(); ++j)
    if (spec.scenario[j].at <= sim.t_end &&
        (j == 0 || spec.scenario[j].at != spec.scenario[j - 1].at))
      sh.instants += 1.0;
  using etopt::TriggerRule;
  switch (sim.trigger.rule) {
    case TriggerRule::decentralized:
    case TriggerRule::mixed:
      for (double g : gamma)
        if (g > 0) sh.threshold_rate += 1.0 / g;
      break;
    case TriggerRule::periodic:
      sh.period = sim.trigger.period;
      break;
    case TriggerRule::continuous:
      break;
    case TriggerRule::absolute:
    case TriggerRule::centralized:
      sh.rule_unknown = true;
      break;
  }
  std::vector<std::string> ids, names;
  for (const auto& a : spec.agents)
    ids.push_back(a.id);
  for (const auto& c : spec.constraints)
    names.push_back(c.name);
  sh.agent_id_length = mean_length(ids);
  sh.constraint_name_length = mean_length(names);
  return sh;
}

OutputEstimate estimate_outputs(const OutputShape& sh) {
  OutputEstimate e;
  // Sample times k * dt up to t_end, plus t_end itself when it is off the grid.
  const double k = std::floor(sh.t_end / sh.output_dt * (1.0 + 1e-12));
  e.samples = k + 1.0 + (sh.t_end - k * sh.output_dt > 1e-9 * sh.output_dt ? 1.0 : 0.0);
  e.traced = sh.traced;
  e.trace_rows = sh.traced * e.samples;
  e.multiplier_rows = sh.m * e.samples;
  // Broadcasts: every agent and constraint at t = 0 and at each change instant, plus what
  // the rule implies (uniform gamma: exactly t_end / gamma each).
  e.rate_event_rows = sh.t_end * sh.threshold_rate;
  if (sh.period > 0) e.rate_event_rows += (sh.n + sh.m) * std::floor(sh.t_end / sh.period);
  e.event_rows = (sh.n + sh.m) * sh.instants + e.rate_event_rows;
  e.events_lower_bound = sh.rule_unknown;
  const double id = sh.agent_id_length, name = sh.constraint_name_length;
  const double either = sh.n + sh.m > 0 ? (sh.n * id + sh.m * name) / (sh.n + sh.m) : id;
  e.trace_bytes = e.trace_rows * (id + 7.0 * number_bytes + 8.0);
  e.multiplier_bytes = e.multiplier_rows * (name + 3.0 * number_bytes + 4.0);
  e.event_bytes = e.event_rows * (either + 2.0 * number_bytes + 14.0);
  e.bytes = e.trace_bytes + e.multiplier_bytes + e.event_bytes + 200.0;
  return e;
}

void check_output_size(const Spec& spec, const OutputEstimate& e,
                       const std::vector<double>& gamma) {
  const double limit = spec.limits.max_output_bytes;
  if (!(limit > 0) || e.bytes <= limit) return;
  const std::string over =
      "the outputs would be " + e.describe() + ", above the limit of " + format_bytes(limit) + "; ";
  const auto& t = spec.sim.trigger;
  // Most of it is the broadcasts the rule's rate gives (events.csv, which output_dt and
  // output.agents leave): name what sets the rate. (Not for the rules whose events are not
  // estimated, nor where the broadcasts of t = 0 and of the changes are most of events.csv.)
  const bool rate_rules = t.rule == etopt::TriggerRule::periodic ||
                          t.rule == etopt::TriggerRule::decentralized ||
                          t.rule == etopt::TriggerRule::mixed;
  const double rate_bytes =
      e.event_rows > 0 ? e.event_bytes * e.rate_event_rows / e.event_rows : 0.0;
  if (rate_rules && rate_bytes > e.bytes - rate_bytes) {
    if (t.rule == etopt::TriggerRule::periodic)
      throw LimitError(t.period_loc.source ? t.period_loc : spec.sim.t_end_loc,
                       "simulation.trigger.period = " + num(t.period) +
                           " s: every agent and constraint broadcasts t_end / period times "
                           "(t_end = " +
                           num(spec.sim.t_end) + " s): " + over +
                           "raise simulation.trigger.period, shorten simulation.t_end, or pass "
                           "--force to run anyway");
    std::size_t low = 0;
    const auto& g = gamma;
    for (std::size_t a = 1; a < g.size(); ++a)
      if (g[a] > 0 && (!(g[low] > 0) || g[a] < g[low])) low = a;
    if (!g.empty() && g[low] > 0) {
      const bool given = t.gamma.value[low].has_value();
      const Loc& at = given ? t.gamma.loc[low] : t.gamma.key_loc;
      throw LimitError(at.source ? at : spec.sim.t_end_loc,
                       "simulation.trigger.gamma = " + num(g[low]) + " (" +
                           spec.name_of(static_cast<int>(low)) + (given ? "" : ", auto") +
                           ", the smallest): an agent that receives nothing broadcasts every "
                           "gamma, so about t_end / gamma times (t_end = " +
                           num(spec.sim.t_end) + " s): " + over +
                           "raise gamma, shorten simulation.t_end, or pass --force to run anyway");
    }
  }
  if (e.event_bytes - rate_bytes > e.bytes - (e.event_bytes - rate_bytes))
    // Most of it is the broadcast of every agent and constraint at t = 0 and at each change.
    throw LimitError(spec.scenario.empty() ? spec.sim.t_end_loc : spec.scenario.front().loc,
                     "every agent and constraint broadcasts at t = 0 and at each of the " +
                         std::to_string(spec.scenario.size()) + " timed change(s): " + over +
                         "schedule fewer change instants, or pass --force to run anyway");
  throw LimitError(spec.sim.t_end_loc,
                   "simulation.t_end = " + num(spec.sim.t_end) +
                       " s with output_dt = " + num(spec.sim.output_dt) + " s: " + over +
                       "raise simulation.output_dt, shorten t_end, trace fewer agents "
                       "(output.agents), or pass --force to run anyway");
}

}  // namespace etopt_sim
