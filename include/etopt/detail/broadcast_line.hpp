// etopt/detail/broadcast_line.hpp - a state that moves on straight lines between events and
// remembers its last broadcast value (shared by Agent and VirtualAgent).
#pragma once

#include <cstddef>
#include <limits>

namespace etopt::detail {

/// z(t) = base + rate (t - t_base); invariant: z is continuous in t (set_rate rebases).
template <class Scalar>
class BroadcastLine {
 public:
  BroadcastLine() = default;
  explicit BroadcastLine(Scalar z0) : base_(z0), tilde_(z0) {}

  Scalar value(Scalar t) const noexcept { return base_ + rate_ * (t - t_base_); }
  Scalar rate() const noexcept { return rate_; }
  Scalar rate_since() const noexcept { return t_base_; }
  Scalar tilde() const noexcept { return tilde_; }
  Scalar error(Scalar t) const noexcept { return value(t) - tilde_; }
  Scalar last_broadcast() const noexcept { return last_; }
  std::size_t broadcasts() const noexcept { return count_; }
  /// Shortest time between two consecutive broadcasts so far (+inf with fewer than two).
  Scalar min_interval() const noexcept { return min_interval_; }

  void set_rate(Scalar t, Scalar rate) noexcept {
    base_ = value(t);
    t_base_ = t;
    rate_ = rate;
  }
  /// Restarts the line at (t, z) with zero slope (used where z is integrated elsewhere).
  void reset(Scalar t, Scalar z) noexcept {
    base_ = z;
    t_base_ = t;
    rate_ = 0;
  }
  Scalar broadcast(Scalar t) noexcept {
    tilde_ = value(t);
    if (count_ > 0 && t - last_ < min_interval_) min_interval_ = t - last_;
    last_ = t;
    ++count_;
    return tilde_;
  }

 private:
  Scalar base_ = 0, t_base_ = 0, rate_ = 0, tilde_ = 0, last_ = 0;
  Scalar min_interval_ = std::numeric_limits<Scalar>::infinity();
  std::size_t count_ = 0;
};

}  // namespace etopt::detail
