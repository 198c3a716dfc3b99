// etopt/detail/prefetch.hpp - a cache hint for loops that walk many objects in a known order
// (the physical layer's batches): fetch the lines the k + d-th item will read while the k-th is
// worked on. A hint only: no effect on results; a no-op where the compiler has no builtin.
#pragma once

#include <cstddef>

namespace etopt::detail {

/// Hints a read of the `lines` cache lines (64 bytes) from p on.
inline void prefetch_lines(const void* p, int lines) noexcept {
#if defined(__GNUC__) || defined(__clang__)
  const char* c = static_cast<const char*>(p);
  for (int l = 0; l < lines; ++l)
    __builtin_prefetch(c + std::ptrdiff_t{64} * l, 0, 3);
#else
  (void)p;
  (void)lines;
#endif
}

}  // namespace etopt::detail
