// etopt/detail/sweep_sort.hpp - sorting a list of indices below a known bound, repeats
// dropped: std::sort for short lists, a sweep over one flag per index for long ones.
//
// Why: on dense problems (one balance row, uniform gamma) every agent fires at every instant,
// and sorting the firing set of n + m indices with std::sort was a fifth of W4's run at
// n = 1e4 (its introsort even fell back to heapsort on the heap's walk order). A sweep is
// O(bound) whatever the order, so it pays once the list holds a large share of the indices.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace etopt::detail {

class SweepSort {
 public:
  /// For indices in [0, bound).
  explicit SweepSort(std::size_t bound = 0) : flag_(bound, 0) {}

  std::size_t bound() const noexcept { return flag_.size(); }

  /// Sorts `ids` ascending and drops repeats (what std::sort + std::unique give). Every index
  /// must be in [0, bound()).
  template <class Id>
  void operator()(std::vector<Id>& ids) {
    if (!sweeps(ids.size())) {
      std::sort(ids.begin(), ids.end());
      ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
      return;
    }
    for (const Id a : ids)
      flag_[static_cast<std::size_t>(a)] = 1;
    // Written back in place (at most ids.size() distinct indices), then cut to length.
    std::size_t k = 0;
    for (std::size_t a = 0; a < flag_.size(); ++a)
      if (flag_[a] != 0) {
        flag_[a] = 0;  // all flags are 0 again between calls
        ids[k++] = static_cast<Id>(a);
      }
    ids.resize(k);
  }

  /// True if a list of this length is sorted by the sweep (else by std::sort).
  bool sweeps(std::size_t length) const noexcept {
    return length >= kMinSweep && 8 * length >= flag_.size();
  }

 private:
  // Shorter lists: std::sort. A swept list of length k costs at most 8 k flag tests; W2's
  // 60 agents firing at every instant were sorted by std::sort below 64.
  static constexpr std::size_t kMinSweep = 32;
  std::vector<unsigned char> flag_;
};

}  // namespace etopt::detail
