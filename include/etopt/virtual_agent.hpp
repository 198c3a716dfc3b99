// etopt/virtual_agent.hpp - VirtualAgent: the multiplier mu_l of one constraint row.
//
//   dmu_l/dt = C_l y~ - d_l        [decentral.dynamic]
//
// The right-hand side depends only on broadcast values, so between broadcasts mu_l moves on
// a straight line: mu_l(t) = base + rate (t - t_base). Invariant: mu_l is continuous in t;
// set_rate() rebases the line at the instant the residual changes. Algorithm 1 starts from
// mu(0) = 0.
#pragma once

#include "etopt/detail/broadcast_line.hpp"

namespace etopt {

template <class Scalar = double>
class VirtualAgent : public detail::BroadcastLine<Scalar> {
 public:
  VirtualAgent() = default;
  explicit VirtualAgent(Scalar mu0) : detail::BroadcastLine<Scalar>(mu0) {}
  /// mu_l(t).
  Scalar mu(Scalar t) const noexcept { return this->value(t); }
};

}  // namespace etopt
