// etopt/detail/grid.hpp - the times k h of a regular grid (samples every output_dt, the periodic
// rule's instants every period), each rounded once.
//
// k * h in floating point is the product of k and h's rounding, rounded again: 30 * 0.01 is 0.3
// but 3 * 0.1 is 0.30000000000000004, so a sample grid of 0.01 and a period of 0.1 miss each
// other, and 7 * 0.05 = 0.35000000000000003 is written so. When h is a short decimal (the
// double nearest N / 10^p for an integer N < 2^32, p <= 17: every step a person types), the
// grid's time k is instead (k N) / 10^p with k N exact, i.e. the double nearest the decimal
// k N / 10^p: 0.3 for both grids above, 0.35 for the seventh of 0.05. Other steps (1/3, say)
// keep k * h. Either way the times increase with k (for k < 2^32 at least).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

namespace etopt::detail {

class Grid {
 public:
  explicit Grid(double h) : h_(h) {
    if (!(std::isfinite(h) && h > 0)) return;
    double den = 1.0;
    for (int p = 0; p <= 17; ++p, den *= 10.0) {
      const double n = std::nearbyint(h * den);
      if (n >= 1.0 && n < 4294967296.0 && n / den == h) {
        num_ = static_cast<std::uint64_t>(n);
        den_ = den;
        return;
      }
    }
  }

  double step() const noexcept { return h_; }
  /// True where the times are exact decimals (N / 10^p found).
  bool decimal() const noexcept { return num_ != 0; }

  double at(std::size_t k) const noexcept {
    if (num_ != 0 && k <= std::numeric_limits<std::uint64_t>::max() / num_) {
      // k N as an integer, rounded once to double (exact below 2^53), then divided: below 2^53
      // the one rounding of the division; above, two roundings, still non-decreasing in k.
      return static_cast<double>(static_cast<std::uint64_t>(k) * num_) / den_;
    }
    return static_cast<double>(k) * h_;
  }

 private:
  double h_;
  std::uint64_t num_ = 0;
  double den_ = 1.0;
};

}  // namespace etopt::detail
