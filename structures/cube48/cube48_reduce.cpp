#include "structures/cube48/cube48_reduce.h"

#include <algorithm>
#include <bit>
#include <span>

#include "common/errors.h"
#include "common/id_table.h"
#include "common/run_ahead.h"
#include "structures/cube48/cube48_group.h"

namespace ssv::cube48 {
namespace {

// A node's key under one transform: its mask, then child id << 8 | reduced tag per
// present slot. The keys compared for one node share the mask (only the transforms that
// give the smallest mask are tried), so they compare lexicographically by (id, tag) per
// slot; the smallest over the 48 transforms is the orbit's canonical form. The table holds
// no keys: it compares with the level's own node arrays.
struct Key {
  uint8_t mask = 0;
  uint8_t n = 0;
  uint64_t kid[8] = {};
  uint64_t hash() const { return hash_words(kid, n) ^ uint64_t(mask) * 0x9E3779B97F4A7C15ull; }
};

// Node id's key as the reducer built it (level L-1: the mask alone).
Key stored_key(const Level& lv, uint32_t id, bool leaf) {
  Key k;
  k.mask = lv.mask[id];
  k.n = leaf ? 0 : uint8_t(std::popcount(unsigned(k.mask)));
  for (unsigned i = 0; i < k.n; ++i) k.kid[i] = uint64_t(lv.child[lv.first[id] + i]) << 8 | lv.tag[lv.first[id] + i];
  return k;
}

struct Ref {
  uint32_t id;
  uint8_t tag;  // the plain node is `tag` applied to canonical node `id`
};

// Per mask, its smallest image under the 48 transforms and the transforms that give it:
// the reducer asks this for every node.
struct MaskTables {
  uint8_t min_image[256];
  uint64_t to_min[256];  // bit g: apply8(g, m) == min_image[m]
  MaskTables() {
    for (unsigned m = 0; m < 256; ++m) {
      min_image[m] = 0xFF;
      to_min[m] = 0;
      for (unsigned g = 0; g < kCount; ++g) {
        const uint8_t image = apply8(g, uint8_t(m));
        if (image < min_image[m]) min_image[m] = image, to_min[m] = 0;
        if (image == min_image[m]) to_min[m] |= uint64_t(1) << g;
      }
    }
  }
};

// A plain node's canonical form: the smallest key over the 48 transforms, its hash, and
// the transforms that give it.
struct Canon {
  Key key;
  uint64_t hash = 0;
  uint64_t at_best = 0;
};

// Nodes per chunk of the two-stage loop (run_ahead.h): canonical forms are found a chunk
// ahead of the table that merges them.
constexpr size_t kChunk = 4096;

}  // namespace

std::vector<uint64_t> Dag::nodes_per_level() const {
  std::vector<uint64_t> out;
  for (const Level& l : levels) out.push_back(l.size());
  return out;
}

Dag reduce(const PlainDag& plain, int threads) {
  const int L = plain.levels();
  Dag out;
  out.levels.resize(size_t(L));
  std::vector<Ref> below;  // plain node of the level below -> its canonical node
  static const MaskTables masks;
  std::vector<std::vector<Canon>> slots(threads >= 2 ? 4 : 1, std::vector<Canon>(kChunk));  // run_ahead.h: one is enough alone
  for (int l = L - 1; l >= 0; --l) {
    const DagLevel& pl = plain.level(l);
    Level& lv = out.levels[size_t(l)];
    IdTable ids;
    std::vector<Ref> here(pl.size());
    const bool leaf = l == L - 1;
    // At most the plain level's nodes and pointers: reserved, so the level never moves as
    // it grows (the capacity it does not fill is never touched).
    lv.mask.reserve(pl.size());
    lv.first.reserve(pl.size());
    lv.stabiliser.reserve(pl.size());
    if (!leaf) {
      lv.child.reserve(pl.words.size() - pl.size());
      lv.tag.reserve(pl.words.size() - pl.size());
    }
    const std::vector<uint64_t>* kid_stabs = leaf ? nullptr : &out.levels[size_t(l) + 1].stabiliser;
    auto canon = [&](uint32_t n, Canon& c) {
      const uint8_t m = pl.mask(n);
      const auto kids = pl.children(n);
      // The canonical child, its tag and stabiliser per slot: read once per node, not once
      // per transform.
      uint32_t kid_id[8] = {};
      uint8_t kid_tag[8] = {};
      uint64_t kid_stab[8] = {};
      if (!leaf)
        for (unsigned s = 0, rank = 0; s < 8; ++s)
          if (m >> s & 1u) {
            const Ref r = below[kids[rank++]];
            kid_id[s] = r.id;
            kid_tag[s] = r.tag;
            kid_stab[s] = (*kid_stabs)[r.id];
          }
      // A key starts with the transformed mask, so only the transforms that give the
      // smallest mask can give the smallest key: the others are not built.
      const uint8_t min_mask = masks.min_image[m];
      Key key;
      key.mask = min_mask;
      key.n = leaf ? 0 : uint8_t(std::popcount(unsigned(min_mask)));
      Key& best = c.key;
      c.at_best = 0;
      // The key under g, slot by slot, compared with the best so far as it is built: a
      // larger one is dropped at its first larger slot.
      for (uint64_t todo = masks.to_min[m]; todo; todo &= todo - 1) {
        const unsigned g = unsigned(std::countr_zero(todo));
        const unsigned ginv = inverse(g);
        int order = c.at_best ? 0 : -1;  // of the key against best, on the slots so far
        for (unsigned s2 = 0, k = 0; k < key.n; ++s2) {
          if (!(min_mask >> s2 & 1u)) continue;
          const unsigned s = apply_slot(ginv, s2);
          const uint64_t v = uint64_t(kid_id[s]) << 8 | reduce(compose(g, kid_tag[s]), kid_stab[s]);
          if (order == 0 && v != best.kid[k]) {
            if (v > best.kid[k]) {
              order = 1;
              break;
            }
            order = -1;
          }
          key.kid[k++] = v;
        }
        if (order < 0) {
          best = key;
          c.at_best = uint64_t(1) << g;
        } else if (order == 0) {
          c.at_best |= uint64_t(1) << g;
        }
      }
      c.hash = best.hash();
    };
    auto intern = [&](uint32_t n, const Canon& c) {
      const Key& best = c.key;
      const unsigned g0 = unsigned(std::countr_zero(c.at_best));
      const IdTable::Probe p = ids.find(c.hash, [&](uint32_t id) {
        if (lv.mask[id] != best.mask) return false;
        const uint32_t f = lv.first[id];
        for (unsigned i = 0; i < best.n; ++i)
          if ((uint64_t(lv.child[f + i]) << 8 | lv.tag[f + i]) != best.kid[i]) return false;
        return true;
      });
      uint32_t id = uint32_t(p.id);
      if (p.id < 0) {
        if (lv.size() >= 0xFFFFFFFEu || lv.child.size() + best.n > 0xFFFFFFFFu)
          throw LimitError("cube48: a level exceeds 2^32 nodes or pointers");
        id = uint32_t(lv.size());
        lv.mask.push_back(best.mask);
        lv.first.push_back(uint32_t(lv.child.size()));
        for (unsigned i = 0; i < best.n; ++i) {
          lv.child.push_back(uint32_t(best.kid[i] >> 8));
          lv.tag.push_back(uint8_t(best.kid[i]));
        }
        // g(N) = C for every g in at_best, so g o g0^-1 maps C to itself.
        uint64_t stab = 0;
        for (uint64_t todo = c.at_best; todo; todo &= todo - 1)
          stab |= uint64_t(1) << compose(unsigned(std::countr_zero(todo)), inverse(g0));
        lv.stabiliser.push_back(stab);
        ids.add(p, id, [&lv, leaf](uint32_t i) { return stored_key(lv, i, leaf).hash(); });
      }
      here[n] = {id, uint8_t(inverse(g0))};
    };
    const size_t N = pl.size(), chunks = (N + kChunk - 1) / kChunk;
    run_ahead(chunks, threads, std::span<std::vector<Canon>>(slots),
        [&](size_t k, std::vector<Canon>& slot) {
          const size_t b = k * kChunk, e = std::min(N, b + kChunk);
          for (size_t n = b; n < e; ++n) canon(uint32_t(n), slot[n - b]);
        },
        [&](size_t k, const std::vector<Canon>& slot) {
          const size_t b = k * kChunk, e = std::min(N, b + kChunk);
          // The table's slots are random reads: ask for them a few nodes ahead.
          constexpr size_t kAhead = 8;
          for (size_t n = b; n < std::min(e, b + kAhead); ++n) ids.prefetch(slot[n - b].hash);
          for (size_t n = b; n < e; ++n) {
            if (n + kAhead < e) ids.prefetch(slot[n + kAhead - b].hash);
            intern(uint32_t(n), slot[n - b]);
          }
        });
    below = std::move(here);
  }
  const ChildRef r = plain.root();
  out.root = below[r.id].id;
  out.root_tag = below[r.id].tag;
  return out;
}

}  // namespace ssv::cube48
