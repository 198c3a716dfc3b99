// etopt/error.hpp - the error hierarchy.
//
// Every failure the library detects is reported by throwing one of these. Messages name the
// agent or constraint, the offending value and what was expected, e.g.
//   "agent x11: observer k1 = -2 must be > 0 (the observation error polynomial
//    s^2 + (k1/eps) s + k2/eps^2 is Hurwitz iff k1 > 0 and k2 > 0; see ALGORITHM.md ERRATUM 2)".
#pragma once

#include <stdexcept>
#include <string>

namespace etopt {

/// Base of every exception etopt throws.
class error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The model (problem, graph, plants, observers, trigger parameters) is not admissible.
/// Thrown at construction or when a timed change would make it inadmissible.
class invalid_model : public error {
 public:
  using error::error;
};

/// The simulation cannot continue: a non-finite or exploding state, a stepper that cannot make
/// progress. Carries the agent (or constraint) name and the simulated time.
class numerical_failure : public error {
 public:
  numerical_failure(const std::string& message, std::string who, double time)
      : error(message), who_(std::move(who)), time_(time) {}
  const std::string& who() const noexcept { return who_; }
  double time() const noexcept { return time_; }

 private:
  std::string who_;
  double time_;
};

}  // namespace etopt
