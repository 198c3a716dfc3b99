// etopt/detail/indexed_heap.hpp - binary min-heap of (time, index) with update by index.
// Ties are broken by index, so the pop order is deterministic.
#pragma once

#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

namespace etopt::detail {

class IndexedHeap {
 public:
  explicit IndexedHeap(std::size_t capacity = 0) : pos_(capacity, npos) {}

  bool empty() const noexcept { return heap_.empty(); }
  std::size_t size() const noexcept { return heap_.size(); }
  bool contains(std::size_t id) const noexcept { return pos_[id] != npos; }
  double key(std::size_t id) const noexcept { return key_of(id); }
  std::size_t top() const noexcept { return heap_.front().second; }
  double top_key() const noexcept {
    return heap_.empty() ? std::numeric_limits<double>::infinity() : heap_.front().first;
  }

  /// Inserts id with key, or changes its key.
  void update(std::size_t id, double key) {
    if (pos_[id] == npos) {
      pos_[id] = heap_.size();
      heap_.emplace_back(key, id);
      sift_up(pos_[id]);
      return;
    }
    const std::size_t p = pos_[id];
    const double old = heap_[p].first;
    heap_[p].first = key;
    if (less(heap_[p], {old, id}))
      sift_up(p);
    else
      sift_down(p);
  }
  void remove(std::size_t id) {
    const std::size_t p = pos_[id];
    if (p == npos) return;
    swap_nodes(p, heap_.size() - 1);
    heap_.pop_back();
    pos_[id] = npos;
    if (p < heap_.size()) {
      sift_up(p);
      sift_down(p);
    }
  }
  std::size_t pop() {
    const std::size_t id = top();
    remove(id);
    return id;
  }

 private:
  using Node = std::pair<double, std::size_t>;
  static constexpr std::size_t npos = static_cast<std::size_t>(-1);
  static bool less(const Node& a, const Node& b) noexcept {
    return a.first < b.first || (a.first == b.first && a.second < b.second);
  }
  double key_of(std::size_t id) const noexcept { return heap_[pos_[id]].first; }
  void swap_nodes(std::size_t a, std::size_t b) noexcept {
    std::swap(heap_[a], heap_[b]);
    pos_[heap_[a].second] = a;
    pos_[heap_[b].second] = b;
  }
  void sift_up(std::size_t p) noexcept {
    while (p > 0) {
      const std::size_t parent = (p - 1) / 2;
      if (!less(heap_[p], heap_[parent])) break;
      swap_nodes(p, parent);
      p = parent;
    }
  }
  void sift_down(std::size_t p) noexcept {
    for (;;) {
      const std::size_t l = 2 * p + 1, r = l + 1;
      std::size_t best = p;
      if (l < heap_.size() && less(heap_[l], heap_[best])) best = l;
      if (r < heap_.size() && less(heap_[r], heap_[best])) best = r;
      if (best == p) break;
      swap_nodes(p, best);
      p = best;
    }
  }

  std::vector<Node> heap_;
  std::vector<std::size_t> pos_;
};

}  // namespace etopt::detail
