// etopt/detail/broadcast_line.hpp - a state that moves on straight lines between events and
// remembers its last broadcast value (shared by Agent and VirtualAgent).
#pragma once

#include <cstddef>
#include <limits>

namespace etopt::detail {

/// z(t) = z_b + rate (t - t_b) and e(t) = z(t) - z~ = e_b + rate (t - t_b).
/// The measurement error is carried separately from z so that it never suffers cancellation
/// (z ~ 1, e ~ 1e-7 near equilibrium): trigger instants then come out exact to rounding of t,
/// and agents whose roots coincide mathematically (uniform gamma) land in one instant.
/// Invariant: z and e are continuous in t except that broadcast() resets e to 0.
template <class Scalar>
class BroadcastLine {
 public:
  BroadcastLine() = default;
  explicit BroadcastLine(Scalar z0) : z_b_(z0), tilde_(z0) {}

  Scalar value(Scalar t) const noexcept { return z_b_ + rate_ * (t - t_b_); }
  Scalar rate() const noexcept { return rate_; }
  Scalar rate_since() const noexcept { return t_b_; }
  Scalar tilde() const noexcept { return tilde_; }
  Scalar error(Scalar t) const noexcept { return e_b_ + rate_ * (t - t_b_); }
  Scalar last_broadcast() const noexcept { return last_; }
  std::size_t broadcasts() const noexcept { return count_; }
  /// Shortest time between two consecutive broadcasts so far (+inf with fewer than two).
  Scalar min_interval() const noexcept { return min_interval_; }

  void set_rate(Scalar t, Scalar rate) noexcept {
    rebase(t);
    rate_ = rate;
  }
  /// Restarts the line at (t, z) with zero slope (used where z is integrated elsewhere).
  void reset(Scalar t, Scalar z) noexcept {
    z_b_ = z;
    e_b_ = z - tilde_;
    t_b_ = t;
    rate_ = 0;
  }
  Scalar broadcast(Scalar t) noexcept {
    rebase(t);
    tilde_ = z_b_;
    e_b_ = 0;
    if (count_ > 0 && t - last_ < min_interval_) min_interval_ = t - last_;
    last_ = t;
    ++count_;
    return tilde_;
  }

 private:
  void rebase(Scalar t) noexcept {
    z_b_ = value(t);
    e_b_ = error(t);
    t_b_ = t;
  }

  Scalar z_b_ = 0, e_b_ = 0, t_b_ = 0, rate_ = 0, tilde_ = 0, last_ = 0;
  Scalar min_interval_ = std::numeric_limits<Scalar>::infinity();
  std::size_t count_ = 0;
};

}  // namespace etopt::detail
