#pragma once
// Open-addressing hash-cons table of node ids whose keys live in the caller's own node
// arrays, not in the table: a slot is 8 bytes (32 hash bits, which also pick the home
// slot, and id + 1), so most mismatches never touch the nodes, and a level of N nodes
// costs 8-16 N bytes here instead of a map's copy of every key. Growing frees the old
// slots first and rehashes from the nodes (`hash_of(id)`), so a table never has two copies
// alive, and the load may reach 3/4. Used by the reducer's levels (builders/reduce) and by
// the structures that reduce a graph further (cube48).
#include <cstddef>
#include <cstdint>

#include "common/pod_vector.h"

namespace ssv {

// 64-bit hash of n words (any integer type up to 64 bits).
template <class W>
uint64_t hash_words(const W* w, size_t n) {
  uint64_t h = 0x243F6A8885A308D3ull ^ n;
  for (size_t i = 0; i < n; ++i) {
    h = (h ^ uint64_t(w[i])) * 0x9E3779B97F4A7C15ull;
    h ^= h >> 29;
  }
  h *= 0xBF58476D1CE4E5B9ull;
  return h ^ (h >> 31);
}

class IdTable {
 public:
  IdTable() : slots_(1024, 0) {}

  struct Probe {
    int64_t id;   // the matching node, or -1
    size_t slot;  // where a new node goes when id < 0
    uint32_t h;
  };

  // Looks up the key with 64-bit hash `hash`; `same(id)` compares the key with node id
  // (called only for ids whose 32 hash bits match: a hash collision never merges).
  template <class Same>
  Probe find(uint64_t hash, Same&& same) const {
    const uint32_t h = uint32_t(hash >> 32);
    const size_t mask = slots_.size() - 1;
    size_t i = h & mask;
    for (;; i = (i + 1) & mask) {
      const uint64_t e = slots_[i];
      if (e == 0) break;
      if (uint32_t(e >> 32) != h) continue;
      const uint32_t id = uint32_t(e) - 1;
      if (same(id)) return {int64_t(id), i, h};
    }
    return {-1, i, h};
  }

  // Records node `id`, the newest of nodes 0..id, at the slot a failed find gave: when the
  // table grows, it holds every node 0..id again, `hash_of(i)` giving back each one's
  // 64-bit hash. The probe is invalid after.
  template <class HashOf>
  void add(const Probe& p, uint32_t id, HashOf&& hash_of) {
    slots_[p.slot] = uint64_t(p.h) << 32 | (uint64_t(id) + 1);
    if (++count_ * 4 > slots_.size() * 3) grow(uint64_t(id) + 1, hash_of);
  }

  // Asks the cache for the home slot of `hash`, for a find() soon after.
  void prefetch(uint64_t hash) const { __builtin_prefetch(&slots_[uint32_t(hash >> 32) & (slots_.size() - 1)]); }

  size_t size() const { return count_; }
  uint64_t bytes() const { return slots_.capacity() * sizeof(uint64_t); }

 private:
  template <class HashOf>
  void grow(uint64_t nodes, HashOf&& hash_of) {
    const size_t size = slots_.size() * 2;
    slots_ = PodVector<uint64_t>();
    slots_.assign(size, 0);
    const size_t mask = size - 1;
    for (uint32_t id = 0; id < nodes; ++id) {
      const uint32_t h = uint32_t(hash_of(id) >> 32);
      size_t i = h & mask;
      while (slots_[i]) i = (i + 1) & mask;
      slots_[i] = uint64_t(h) << 32 | (uint64_t(id) + 1);
    }
  }

  PodVector<uint64_t> slots_;
  size_t count_ = 0;
};

}  // namespace ssv
