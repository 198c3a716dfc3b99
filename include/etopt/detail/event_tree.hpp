// etopt/detail/event_tree.hpp - the driver's event queue: (time, id) pairs over the fixed ids
// 0 .. capacity - 1, least first, as a tournament tree whose leaves are the ids themselves.
// Ties are broken by id, so the pop order depends only on the keys ((key, id) is a total
// order: any correct queue pops the same sequence).
//
// Why a tournament tree and not a heap: at n = 1e5 the queue does not fit in cache, and a heap
// puts the entries of neighbouring agents - which a broadcast reschedules together - at
// unrelated places, each one a path of cache misses of its own. Here id k's key is leaf k: the
// eight keys of ids 8j .. 8j + 7 fill one 64-byte line, and the winners (least key, its id) of
// four sibling groups fill the line of their parent's group, so an agent, its neighbours and
// their constraints (ids in the same few groups: the driver keys the tree by Topology's slots,
// agent i next to constraint i) share the lines of their paths. No position
// index either: a key is found by its id. A change walks up from its leaf and stops where a
// winner does not change (most changes of a non-least key stop at the first level).
#pragma once

#include <cstddef>
#include <limits>
#include <vector>

namespace etopt::detail {

class EventTree {
 public:
  /// An empty queue for the ids 0 .. capacity - 1.
  explicit EventTree(std::size_t capacity = 0) : capacity_(capacity) {
    const std::size_t leaf_groups = capacity == 0 ? 1 : (capacity + kLeaf - 1) / kLeaf;
    leaves_.resize(leaf_groups);
    // Level 0 holds one winner per leaf group; level l + 1 one per sibling group of level l.
    std::size_t count = leaf_groups;
    for (;;) {
      levels_.push_back({std::vector<Group>((count + kArity - 1) / kArity), count});
      if (count == 1) break;
      count = (count + kArity - 1) / kArity;
    }
    walk_.resize(kArity * levels_.size() + 1);
  }

  bool empty() const noexcept { return size_ == 0; }
  std::size_t size() const noexcept { return size_; }
  bool contains(std::size_t id) const noexcept { return key(id) != kInf; }
  /// id's key; +inf if id is not queued.
  double key(std::size_t id) const noexcept { return leaf(id); }
  std::size_t top() const noexcept { return root().id; }
  double top_key() const noexcept { return root().key; }

  /// Queues id with key, or changes its key; key = +inf removes it. (A NaN key would break the
  /// order: the driver queues +inf for an instant that is not finite.)
  void update(std::size_t id, double key) {
    if (leaf(id) == key) return;
    store(id, key);
    climb(id, key);
  }
  /// update(id, key): +inf (no instant to wait for) removes id.
  void set(std::size_t id, double key) { update(id, key); }
  void remove(std::size_t id) { update(id, kInf); }
  /// k changes at once are worth one O(capacity) rebuild instead of k climbs.
  bool bulk(std::size_t k) const noexcept { return k >= kFew && 16 * k >= capacity_; }

  std::size_t pop() {
    const std::size_t id = top();
    remove(id);
    return id;
  }

  /// Removes every entry with key <= x and appends their ids to `out`, in no particular order
  /// (found by collect_upto()); many at once (uniform gamma: every agent's key is the same instant)
  /// by one rebuild, few one by one.
  template <class Id>
  void pop_upto(double x, std::vector<Id>& out) {
    const std::size_t first = out.size();
    collect_upto(x, out);
    const std::size_t k = out.size() - first;
    if (!bulk(k)) {
      for (std::size_t j = first; j < out.size(); ++j)
        remove(static_cast<std::size_t>(out[j]));
      return;
    }
    for (std::size_t j = first; j < out.size(); ++j)
      store(static_cast<std::size_t>(out[j]), kInf);
    rebuild();
  }

  /// set(id, key) for every (id, key) of `items` (ids distinct): the same queue as those calls
  /// one by one; many at once are written to their leaves and the tree rebuilt in O(capacity).
  template <class Item>
  void update_all(const std::vector<Item>& items) {
    if (!bulk(items.size())) {
      for (const auto& it : items)
        set(static_cast<std::size_t>(it.id), it.key);
      return;
    }
    for (const auto& it : items)
      store(static_cast<std::size_t>(it.id), it.key);
    rebuild();
  }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  static constexpr std::size_t kLeaf = 8;   // keys per leaf group: one cache line
  static constexpr std::size_t kArity = 4;  // winners per sibling group: one cache line
  static constexpr std::size_t kFew = 16;   // fewer changes at once: one by one
  struct Node {
    double key;
    std::size_t id;
  };
  struct alignas(64) Leaves {
    double key[kLeaf] = {kInf, kInf, kInf, kInf, kInf, kInf, kInf, kInf};
  };
  struct alignas(64) Group {
    Node node[kArity] = {{kInf, 0}, {kInf, 0}, {kInf, 0}, {kInf, 0}};
  };
  struct Level {
    std::vector<Group> groups;
    std::size_t count;  ///< nodes on this level (the last group may have unused slots: +inf)
  };
  struct Place {
    std::size_t level, index;
  };

  static Node& node(Level& l, std::size_t k) noexcept {
    return l.groups[k / kArity].node[k % kArity];
  }
  static const Node& node(const Level& l, std::size_t k) noexcept {
    return l.groups[k / kArity].node[k % kArity];
  }
  const Node& root() const noexcept { return levels_.back().groups[0].node[0]; }
  double& leaf(std::size_t id) noexcept { return leaves_[id / kLeaf].key[id % kLeaf]; }
  double leaf(std::size_t id) const noexcept { return leaves_[id / kLeaf].key[id % kLeaf]; }
  /// Writes id's key to its leaf and keeps size_ (the winners above are the caller's).
  void store(std::size_t id, double key) noexcept {
    double& slot = leaf(id);
    size_ = size_ + (key != kInf) - (slot != kInf);
    slot = key;
  }

  /// a < b in (key, id) order, as 0 / 1 without branches: the keys are in no order a branch
  /// predictor could learn.
  static std::size_t less01(const Node& a, const Node& b) noexcept {
    return static_cast<std::size_t>(a.key < b.key) |
           (static_cast<std::size_t>(a.key == b.key) & static_cast<std::size_t>(a.id < b.id));
  }
  /// Appends the id of every entry with key <= x to `out`, in no particular order, and leaves
  /// them queued: a walk from the root into the groups whose winner's key is <= x.
  template <class Id>
  void collect_upto(double x, std::vector<Id>& out) {
    if (!(top_key() <= x)) return;
    // Depth first with a stack of at most 3 waiting siblings per level; each group's keys
    // compared at once into a bit mask (no branch per key: the keys are in no order a branch
    // predictor could learn; usually one bit is set, the path to the least).
    std::size_t depth = 0;
    walk_[depth++] = {levels_.size() - 1, 0};
    while (depth > 0) {
      const Place p = walk_[--depth];
      if (p.level == 0) {
        const double* k = leaves_[p.index].key;
        unsigned mask = 0;
        for (unsigned c = 0; c < kLeaf; ++c)
          mask |= static_cast<unsigned>(k[c] <= x) << c;
        for (; mask != 0; mask &= mask - 1)
          out.push_back(static_cast<Id>(kLeaf * p.index + lowest_bit(mask)));
        continue;
      }
      // Node p.index of level l summarises group p.index of level l - 1 (unused slots: +inf).
      const Node* s = levels_[p.level - 1].groups[p.index].node;
      unsigned mask = 0;
      for (unsigned c = 0; c < kArity; ++c)
        mask |= static_cast<unsigned>(s[c].key <= x) << c;
      for (; mask != 0; mask &= mask - 1)
        walk_[depth++] = {p.level - 1, kArity * p.index + lowest_bit(mask)};
    }
  }

  static unsigned lowest_bit(unsigned mask) noexcept {
#if defined(__GNUC__) || defined(__clang__)
    return static_cast<unsigned>(__builtin_ctz(mask));
#else
    unsigned b = 0;
    while ((mask & 1u) == 0)
      mask >>= 1, ++b;
    return b;
#endif
  }
  /// The least of leaf group g (its lowest id among equal keys), by a tournament of selects.
  Node leaf_winner(std::size_t g) const noexcept {
    const double* k = leaves_[g].key;
    std::size_t w[4];
    for (std::size_t c = 0; c < 4; ++c)  // a tie stays with the lower id
      w[c] = 2 * c + static_cast<std::size_t>(k[2 * c + 1] < k[2 * c]);
    const std::size_t a = k[w[1]] < k[w[0]] ? w[1] : w[0];
    const std::size_t b = k[w[3]] < k[w[2]] ? w[3] : w[2];
    const std::size_t c = k[b] < k[a] ? b : a;
    return {k[c], kLeaf * g + c};
  }
  /// The least of the sibling group g of level l.
  static Node group_winner(const Level& l, std::size_t g) noexcept {
    const Node* s = l.groups[g].node;
    const std::size_t a = less01(s[1], s[0]);
    const std::size_t b = 2 + less01(s[3], s[2]);
    return s[less01(s[b], s[a]) != 0 ? b : a];
  }
  static bool less(const Node& a, const Node& b) noexcept {
    return less01(a, b) != 0;
  }
  static bool same(const Node& a, const Node& b) noexcept {
    return a.key == b.key && a.id == b.id;
  }
  /// The winners above id's leaf after its key became `key`, changed only as far as they change:
  /// a winner is replaced when the new value beats it, recomputed from its group only when it
  /// was the old value (its entry got later), else left - so that most changes of a key that
  /// is not the least of its group cost one comparison.
  void climb(std::size_t id, double key) noexcept {
    std::size_t k = id / kLeaf;
    const Node fresh{key, id};
    const Node& winner = node(levels_[0], k);
    Node w;
    if (less(fresh, winner))
      w = fresh;
    else if (winner.id == id)  // the group's least got later
      w = leaf_winner(k);
    else
      return;
    for (std::size_t l = 0;; ++l) {
      Node& cur = node(levels_[l], k);
      if (same(cur, w)) return;
      const Node old = cur;
      cur = w;
      if (l + 1 == levels_.size()) return;
      k /= kArity;
      const Node& parent = node(levels_[l + 1], k);
      if (less(w, parent)) continue;   // w is the parent's new value
      if (!same(parent, old)) return;  // the parent's least is elsewhere and still least
      w = group_winner(levels_[l], k);
    }
  }
  /// Every winner from the leaves (unused slots stay +inf).
  void rebuild() noexcept {
    for (std::size_t g = 0; g < levels_[0].count; ++g)
      node(levels_[0], g) = leaf_winner(g);
    for (std::size_t l = 1; l < levels_.size(); ++l)
      for (std::size_t k = 0; k < levels_[l].count; ++k)
        node(levels_[l], k) = group_winner(levels_[l - 1], k);
  }

  std::size_t capacity_ = 0, size_ = 0;
  std::vector<Leaves> leaves_;
  std::vector<Level> levels_;  ///< levels_[0]: the leaf groups' winners; back(): the root
  /// collect_upto()'s stack: below the root, at most kArity entries per level at once
  std::vector<Place> walk_;
};

}  // namespace etopt::detail
