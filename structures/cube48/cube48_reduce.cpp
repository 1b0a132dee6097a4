#include "structures/cube48/cube48_reduce.h"

#include <algorithm>
#include <bit>

#include "common/errors.h"
#include "common/id_table.h"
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
  bool operator<(const Key& o) const {
    for (unsigned i = 0; i < n; ++i)
      if (kid[i] != o.kid[i]) return kid[i] < o.kid[i];
    return false;
  }
  bool operator==(const Key& o) const {
    for (unsigned i = 0; i < n; ++i)
      if (kid[i] != o.kid[i]) return false;
    return true;
  }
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

}  // namespace

std::vector<uint64_t> Dag::nodes_per_level() const {
  std::vector<uint64_t> out;
  for (const Level& l : levels) out.push_back(l.size());
  return out;
}

Dag reduce(const PlainDag& plain) {
  const int L = plain.levels();
  Dag out;
  out.levels.resize(size_t(L));
  std::vector<Ref> below;  // plain node of the level below -> its canonical node
  for (int l = L - 1; l >= 0; --l) {
    const DagLevel& pl = plain.level(l);
    Level& lv = out.levels[size_t(l)];
    IdTable ids;
    std::vector<Ref> here(pl.size());
    const bool leaf = l == L - 1;
    Key best, key;
    static const MaskTables masks;
    // The canonical child, its tag and stabiliser per slot of the node at hand: read once
    // per node, not once per transform.
    uint32_t kid_id[8] = {};
    uint8_t kid_tag[8] = {};
    uint64_t kid_stab[8] = {};
    for (uint32_t n = 0; n < pl.size(); ++n) {
      const uint8_t m = pl.mask(n);
      const auto kids = pl.children(n);
      uint64_t at_best = 0;  // the transforms that give the smallest key
      if (!leaf)
        for (unsigned s = 0, rank = 0; s < 8; ++s)
          if (m >> s & 1u) {
            const Ref c = below[kids[rank++]];
            kid_id[s] = c.id;
            kid_tag[s] = c.tag;
            kid_stab[s] = out.levels[size_t(l) + 1].stabiliser[c.id];
          }
      // A key starts with the transformed mask, so only the transforms that give the
      // smallest mask can give the smallest key: the others are not built.
      const uint8_t min_mask = masks.min_image[m];
      key.mask = min_mask;
      key.n = leaf ? 0 : uint8_t(std::popcount(unsigned(min_mask)));
      bool first = true;
      for (uint64_t todo = masks.to_min[m]; todo; todo &= todo - 1) {
        const unsigned g = unsigned(std::countr_zero(todo));
        if (!leaf) {
          const unsigned ginv = inverse(g);
          unsigned k = 0;
          for (unsigned s2 = 0; s2 < 8; ++s2) {
            if (!(min_mask >> s2 & 1u)) continue;
            const unsigned s = apply_slot(ginv, s2);
            key.kid[k++] = uint64_t(kid_id[s]) << 8 | reduce(compose(g, kid_tag[s]), kid_stab[s]);
          }
        }
        if (first || key < best) {
          first = false;
          best = key;
          at_best = uint64_t(1) << g;
        } else if (key == best) {
          at_best |= uint64_t(1) << g;
        }
      }
      const unsigned g0 = unsigned(std::countr_zero(at_best));
      const IdTable::Probe p = ids.find(best.hash(), [&](uint32_t id) {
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
        for (unsigned g = 0; g < kCount; ++g)
          if (at_best >> g & 1u) stab |= uint64_t(1) << compose(g, inverse(g0));
        lv.stabiliser.push_back(stab);
        ids.add(p, id, [&lv, leaf](uint32_t i) { return stored_key(lv, i, leaf).hash(); });
      }
      here[n] = {id, uint8_t(inverse(g0))};
    }
    below = std::move(here);
  }
  const ChildRef r = plain.root();
  out.root = below[r.id].id;
  out.root_tag = below[r.id].tag;
  return out;
}

}  // namespace ssv::cube48
