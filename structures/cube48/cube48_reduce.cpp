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
    for (uint32_t n = 0; n < pl.size(); ++n) {
      const uint8_t m = pl.mask(n);
      const auto kids = pl.children(n);
      uint64_t at_best = 0;  // the transforms that give the smallest key
      // A key starts with the transformed mask, so only the transforms that give the
      // smallest mask can give the smallest key: the others are not built.
      uint8_t min_mask = 0xFF;
      for (unsigned g = 0; g < kCount; ++g) min_mask = std::min(min_mask, apply8(g, m));
      bool first = true;
      for (unsigned g = 0; g < kCount; ++g) {
        const uint8_t gm = apply8(g, m);
        if (gm != min_mask) continue;
        key.clear();
        key.push_back(char32_t(gm));
        if (!leaf) {
          const unsigned ginv = inverse(g);
          for (unsigned s2 = 0; s2 < 8; ++s2) {
            if (!(gm >> s2 & 1u)) continue;
            const unsigned s = apply_slot(ginv, s2);
            const unsigned rank = unsigned(std::popcount(unsigned(m) & ((1u << s) - 1u)));
            const Ref c = below[kids[rank]];
            const uint64_t stab = out.levels[size_t(l) + 1].stabiliser[c.id];
            key.push_back(char32_t(c.id));
            key.push_back(char32_t(reduce(compose(g, c.tag), stab)));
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
