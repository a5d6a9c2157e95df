#pragma once
// Internal: an open-addressing hash set of undirected vertex pairs (fast enough to hold every edge of a
// multi-million-face file; std::unordered_set costs ~5x more here).

#include <algorithm>
#include <cstdint>
#include <vector>

namespace conformod::detail {

class EdgeSet {
 public:
  explicit EdgeSet(std::size_t expected) {
    std::size_t capacity = 16;
    while (capacity < 2 * expected) capacity *= 2;
    slots_.assign(capacity, kEmpty);
  }
  /// Inserts {a, b}; returns false if it was already there.
  bool insert(int a, int b) {
    if (2 * (size_ + 1) > slots_.size()) grow();
    return insertKey(key(a, b));
  }
  /// Removes {a, b} if present (backward-shift deletion: the probe sequences of the other keys stay unbroken).
  void erase(int a, int b) {
    const std::size_t mask = slots_.size() - 1;
    std::size_t s = hash(key(a, b)) & mask;
    while (slots_[s] != key(a, b)) {
      if (slots_[s] == kEmpty) return;
      s = (s + 1) & mask;
    }
    for (std::size_t next = (s + 1) & mask; slots_[next] != kEmpty; next = (next + 1) & mask) {
      const std::size_t home = hash(slots_[next]) & mask;
      // The key at `next` may move into the hole at s unless its home lies cyclically in (s, next].
      if (((next - home) & mask) >= ((next - s) & mask)) slots_[s] = slots_[next], s = next;
    }
    slots_[s] = kEmpty;
    --size_;
  }
  bool contains(int a, int b) const {
    const std::uint64_t k = key(a, b);
    for (std::size_t s = hash(k) & (slots_.size() - 1);; s = (s + 1) & (slots_.size() - 1)) {
      if (slots_[s] == k) return true;
      if (slots_[s] == kEmpty) return false;
    }
  }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
  static std::uint64_t key(int a, int b) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(std::min(a, b))) << 32) |
           static_cast<std::uint32_t>(std::max(a, b));
  }
  static std::uint64_t hash(std::uint64_t k) {
    k ^= k >> 33;
    k *= 0xFF51AFD7ED558CCDull;
    k ^= k >> 33;
    return k;
  }
  bool insertKey(std::uint64_t k) {
    std::size_t s = hash(k) & (slots_.size() - 1);
    while (slots_[s] != kEmpty) {
      if (slots_[s] == k) return false;
      s = (s + 1) & (slots_.size() - 1);
    }
    slots_[s] = k;
    ++size_;
    return true;
  }
  void grow() {
    std::vector<std::uint64_t> old(2 * slots_.size(), kEmpty);
    old.swap(slots_);
    size_ = 0;
    for (std::uint64_t k : old)
      if (k != kEmpty) insertKey(k);
  }
  std::vector<std::uint64_t> slots_;
  std::size_t size_ = 0;
};

}  // namespace conformod::detail
