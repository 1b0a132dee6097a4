#include "structures/cube48/cube48_reduce.h"

#include <algorithm>
#include <bit>
#include <string>
#include <unordered_map>

#include "structures/cube48/cube48_group.h"

namespace ssv::cube48 {
namespace {

// A node's key under one transform: its mask, then (child id, reduced tag) per present
// slot, as bytes for hashing. Keys of one level compare lexicographically; the smallest
// over the 48 transforms is the orbit's canonical form.
using Key = std::u32string;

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
    std::unordered_map<Key, uint32_t> ids;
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
      bool first = true;
      for (uint64_t todo = masks.to_min[m]; todo; todo &= todo - 1) {
        const unsigned g = unsigned(std::countr_zero(todo));
        key.clear();
        key.push_back(char32_t(min_mask));
        if (!leaf) {
          const unsigned ginv = inverse(g);
          for (unsigned s2 = 0; s2 < 8; ++s2) {
            if (!(min_mask >> s2 & 1u)) continue;
            const unsigned s = apply_slot(ginv, s2);
            key.push_back(char32_t(kid_id[s]));
            key.push_back(char32_t(reduce(compose(g, kid_tag[s]), kid_stab[s])));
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
      auto [it, fresh] = ids.try_emplace(best, uint32_t(lv.size()));
      if (fresh) {
        lv.mask.push_back(uint8_t(best[0]));
        lv.first.push_back(uint32_t(lv.child.size()));
        for (size_t i = 1; i + 1 < best.size(); i += 2) {
          lv.child.push_back(best[i]);
          lv.tag.push_back(uint8_t(best[i + 1]));
        }
        // g(N) = C for every g in at_best, so g o g0^-1 maps C to itself.
        uint64_t stab = 0;
        for (unsigned g = 0; g < kCount; ++g)
          if (at_best >> g & 1u) stab |= uint64_t(1) << compose(g, inverse(g0));
        lv.stabiliser.push_back(stab);
      }
      here[n] = {it->second, uint8_t(inverse(g0))};
    }
    below = std::move(here);
  }
  const ChildRef r = plain.root();
  out.root = below[r.id].id;
  out.root_tag = below[r.id].tag;
  return out;
}

}  // namespace ssv::cube48
