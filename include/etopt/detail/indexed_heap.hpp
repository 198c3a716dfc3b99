// etopt/detail/indexed_heap.hpp - 4-ary min-heap of (time, index) with update by index.
// Ties are broken by index, so the pop order is deterministic (it depends only on the keys:
// (key, index) is a total order, so any correct heap pops the same sequence).
//
// Why 4-ary: with 1e5 agents the heap does not fit in cache and every level a sift visits is a
// cache miss. Four children of 16 bytes fill one 64-byte line (the storage is offset so that
// every group of siblings starts on a line), and the depth is half that of a binary heap.
// Sifts move a hole instead of swapping, so each level writes one node and one position.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace etopt::detail {

class IndexedHeap {
 public:
  explicit IndexedHeap(std::size_t capacity = 0) : pos_(capacity, npos) {
    // Node k lives at store_[off_ + k]; the children of p are 4p + 1 .. 4p + 4, so aligning
    // node 1 to a cache line aligns every sibling group. The storage never reallocates.
    store_.resize(capacity + kArity);
    const auto addr = reinterpret_cast<std::uintptr_t>(store_.data() + 1);
    const std::size_t mis = (addr % kLine) / sizeof(Node);
    off_ = mis == 0 ? 0 : kArity - mis;
  }

  bool empty() const noexcept { return size_ == 0; }
  std::size_t size() const noexcept { return size_; }
  bool contains(std::size_t id) const noexcept { return pos_[id] != npos; }
  double key(std::size_t id) const noexcept { return node(pos_[id]).key; }
  std::size_t top() const noexcept { return node(0).id; }
  double top_key() const noexcept {
    return size_ == 0 ? std::numeric_limits<double>::infinity() : node(0).key;
  }

  /// Inserts id with key, or changes its key.
  void update(std::size_t id, double key) {
    const std::size_t p = pos_[id];
    if (p == npos) {
      sift_up(size_++, {key, id});
      return;
    }
    const Node x{key, id};
    if (less(x, node(p)))
      sift_up(p, x);
    else
      sift_down(p, x);
  }
  void remove(std::size_t id) {
    const std::size_t p = pos_[id];
    if (p == npos) return;
    pos_[id] = npos;
    const std::size_t last = --size_;
    if (p == last) return;
    const Node x = node(last);  // refill the hole at p with the last node
    if (less(x, node(p)))
      sift_up(p, x);
    else
      sift_down(p, x);
  }
  std::size_t pop() {
    const std::size_t id = top();
    remove(id);
    return id;
  }

 private:
  struct Node {
    double key;
    std::size_t id;
  };
  static constexpr std::size_t kArity = 4;
  static constexpr std::size_t kLine = 64;
  static constexpr std::size_t npos = static_cast<std::size_t>(-1);
  static bool less(const Node& a, const Node& b) noexcept {
    return a.key < b.key || (a.key == b.key && a.id < b.id);
  }
  Node& node(std::size_t k) noexcept { return store_[off_ + k]; }
  const Node& node(std::size_t k) const noexcept { return store_[off_ + k]; }
  void place(std::size_t p, const Node& x) noexcept {
    node(p) = x;
    pos_[x.id] = p;
  }
  /// Puts x at the hole p or above it.
  void sift_up(std::size_t p, const Node& x) noexcept {
    while (p > 0) {
      const std::size_t parent = (p - 1) / kArity;
      if (!less(x, node(parent))) break;
      place(p, node(parent));
      p = parent;
    }
    place(p, x);
  }
  /// Puts x at the hole p or below it.
  void sift_down(std::size_t p, const Node& x) noexcept {
    for (;;) {
      const std::size_t first = kArity * p + 1;
      if (first >= size_) break;
      const std::size_t end = first + kArity < size_ ? first + kArity : size_;
      std::size_t best = first;
      for (std::size_t c = first + 1; c < end; ++c)
        if (less(node(c), node(best))) best = c;
      if (!less(node(best), x)) break;
      place(p, node(best));
      p = best;
    }
    place(p, x);
  }

  std::vector<Node> store_;
  std::size_t off_ = 0, size_ = 0;
  std::vector<std::size_t> pos_;
};

}  // namespace etopt::detail
