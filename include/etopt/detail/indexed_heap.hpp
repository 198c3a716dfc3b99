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
  /// update(id, key), or remove(id) for key = +inf (no instant to wait for).
  void set(std::size_t id, double key) {
    if (key == std::numeric_limits<double>::infinity())
      remove(id);
    else
      update(id, key);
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
  /// k changes at once are worth an O(size) rebuild instead of k sifts of ~log4(size) levels.
  bool bulk(std::size_t k) const noexcept { return k >= kFew && 8 * k >= size_; }

  std::size_t pop() {
    const std::size_t id = top();
    remove(id);
    return id;
  }

  /// Removes every entry with key <= x and appends their ids to `out`, in no particular order.
  /// They are found by a walk from the root that stops at keys above x (every ancestor of such
  /// an entry has a key <= x too, so the walk reaches all of them). If they are a large share
  /// of the heap (uniform gamma: every agent's key is the same instant) they are removed at
  /// once and the rest re-heapified in O(size), instead of one sift through every level per
  /// entry; else one by one. (For one or two entries, the sparse case, pop() is cheaper.)
  template <class Id>
  void pop_upto(double x, std::vector<Id>& out) {
    if (size_ == 0 || !(node(0).key <= x)) return;
    const std::size_t first = out.size();
    walk_.clear();
    walk_.push_back(0);
    while (!walk_.empty()) {
      const std::size_t p = walk_.back();
      walk_.pop_back();
      out.push_back(static_cast<Id>(node(p).id));
      const std::size_t c0 = kArity * p + 1;
      for (std::size_t c = c0; c < c0 + kArity && c < size_; ++c)
        if (node(c).key <= x) walk_.push_back(c);
    }
    const std::size_t k = out.size() - first;
    if (!bulk(k)) {
      for (std::size_t j = first; j < out.size(); ++j)
        remove(static_cast<std::size_t>(out[j]));
      return;
    }
    for (std::size_t j = first; j < out.size(); ++j)
      pos_[static_cast<std::size_t>(out[j])] = npos;
    std::size_t kept = 0;
    for (std::size_t p = 0; p < size_; ++p) {
      const Node y = node(p);
      if (!(y.key <= x)) place(kept++, y);
    }
    size_ = kept;
    heapify();
  }

  /// set(id, key) for every (id, key) of `items` (ids distinct). The same heap contents as those
  /// calls one by one; many items at once (a large share of the heap) are written in place and
  /// the heap rebuilt in O(size).
  template <class Item>
  void update_all(const std::vector<Item>& items) {
    if (!bulk(items.size())) {
      for (const auto& it : items)
        set(static_cast<std::size_t>(it.id), it.key);
      return;
    }
    for (const auto& it : items)
      if (it.key == std::numeric_limits<double>::infinity())
        remove(static_cast<std::size_t>(it.id));
    for (const auto& it : items) {
      if (it.key == std::numeric_limits<double>::infinity()) continue;
      const auto id = static_cast<std::size_t>(it.id);
      if (pos_[id] == npos) {
        place(size_++, {it.key, id});
      } else {
        node(pos_[id]).key = it.key;
      }
    }
    heapify();
  }

 private:
  struct Node {
    double key;
    std::size_t id;
  };
  static constexpr std::size_t kArity = 4;
  static constexpr std::size_t kLine = 64;
  static constexpr std::size_t kFew = 16;  // fewer changes at once: one by one
  static constexpr std::size_t npos = static_cast<std::size_t>(-1);
  static bool less(const Node& a, const Node& b) noexcept {
    return a.key < b.key || (a.key == b.key && a.id < b.id);
  }
  /// less() as 0 / 1, without branches (bitwise on the three comparisons).
  static std::size_t less01(const Node& a, const Node& b) noexcept {
    return static_cast<std::size_t>(a.key < b.key) |
           (static_cast<std::size_t>(a.key == b.key) & static_cast<std::size_t>(a.id < b.id));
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
      std::size_t best;
      if (first + kArity <= size_) {
        // A full sibling group: the least of four by a tournament of selects. The keys are in
        // no order a branch predictor could learn, and the loop's mispredicted branches were
        // the heap's largest cost on W3 (perf, the instruction after each comparison).
        const std::size_t a = first + less01(node(first + 1), node(first));
        const std::size_t b = first + 2 + less01(node(first + 3), node(first + 2));
        best = less01(node(b), node(a)) != 0 ? b : a;
      } else {
        best = first;
        for (std::size_t c = first + 1; c < size_; ++c)
          if (less(node(c), node(best))) best = c;
      }
      if (!less(node(best), x)) break;
      place(p, node(best));
      p = best;
    }
    place(p, x);
  }

  /// Floyd's construction: sift down every parent, last first.
  void heapify() noexcept {
    if (size_ < 2) return;
    for (std::size_t p = (size_ - 2) / kArity + 1; p-- > 0;) {
      const Node x = node(p);  // a copy: the sift overwrites node p
      sift_down(p, x);
    }
  }

  std::vector<Node> store_;
  std::size_t off_ = 0, size_ = 0;
  std::vector<std::size_t> pos_;
  std::vector<std::size_t> walk_;  // pop_upto()'s stack
};

}  // namespace etopt::detail
