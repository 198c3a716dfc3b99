// etopt/error.hpp - the error hierarchy.
//
// Every failure the library detects is reported by throwing one of these. Messages name the
// agent or constraint, the offending value and what was expected, e.g.
//   "agent x11: observer k1 = -2 must be > 0 (the observation error polynomial
//    s^2 + (k1/eps) s + k2/eps^2 is Hurwitz iff k1 > 0 and k2 > 0; see ALGORITHM.md ERRATUM 2)".
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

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

/// C x = d has no solution: a row that is a combination of other rows has a right-hand side
/// that contradicts theirs. rows() holds that row first, then the rows it is a combination of
/// (constraint indices, ascending): one of their right-hand sides (or coefficients) is wrong.
class inconsistent_constraints : public invalid_model {
 public:
  inconsistent_constraints(const std::string& message, std::vector<std::ptrdiff_t> rows)
      : invalid_model(message), rows_(std::move(rows)) {}
  const std::vector<std::ptrdiff_t>& rows() const noexcept { return rows_; }

 private:
  std::vector<std::ptrdiff_t> rows_;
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
