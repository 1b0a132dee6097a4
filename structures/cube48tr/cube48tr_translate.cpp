#include "structures/cube48tr/cube48tr_translate.h"

#include <algorithm>
#include <array>
#include <bit>
#include <numeric>
#include <string>
#include <vector>

#include "common/errors.h"
#include "structures/cube48/cube48_encode.h"
#include "structures/cube48/cube48_group.h"

namespace ssv::cube48tr {
namespace {

using cube48::Dag;
using cube48::Level;

// An 8^3 node's voxels: word z, bit x + 8 y.
using Vox = std::array<uint64_t, 8>;

void set(Vox& v, uint32_t x, uint32_t y, uint32_t z) { v[z] |= uint64_t(1) << (x + 8 * y); }

template <class F>
void for_each_voxel(const Vox& v, F&& f) {
  for (uint32_t z = 0; z < 8; ++z)
    for (uint64_t w = v[z]; w; w &= w - 1) {
      const uint32_t i = uint32_t(std::countr_zero(w));
      f(i & 7u, i >> 3, z);
    }
}

// Node id of level A in its stored frame.
Vox voxels_of(const Dag& dag, int A, uint32_t id) {
  const Level& lv = dag.levels[size_t(A)];
  Vox v{};
  uint32_t e = lv.first[id];
  for (uint32_t k = 0; k < 8; ++k) {
    if (!(lv.mask[id] >> k & 1u)) continue;
    const uint64_t b = cube48::transform_brick(lv.tag[e], cube48pt::brick_bits(dag, lv.child[e]));
    ++e;
    for (uint64_t w = b; w; w &= w - 1) {
      const uint32_t i = uint32_t(std::countr_zero(w)), c = i >> 3, f = i & 7u;
      set(v, 4 * (k & 1u) + 2 * (c & 1u) + (f & 1u), 4 * (k >> 1 & 1u) + 2 * (c >> 1 & 1u) + (f >> 1 & 1u),
          4 * (k >> 2) + 2 * (c >> 2) + (f >> 2));
    }
  }
  return v;
}

Vox transformed(unsigned t, const Vox& v) {
  Vox out{};
  for_each_voxel(v, [&](uint32_t x, uint32_t y, uint32_t z) {
    const uint32_t p[3] = {x, y, z};
    uint32_t q[3] = {};
    cube48::apply_point(t, p, 8, q);
    set(out, q[0], q[1], q[2]);
  });
  return out;
}

// The low corner of the voxels' bounding box (v not empty).
std::array<uint32_t, 3> low_corner(const Vox& v) {
  uint64_t all = 0;
  uint32_t z = 8;
  for (uint32_t i = 8; i-- > 0;)
    if (v[i]) all |= v[i], z = i;
  uint32_t y = 0;
  while (!(all >> (8 * y) & 0xFF)) ++y;
  uint64_t cols = 0;
  for (uint32_t r = 0; r < 8; ++r) cols |= all >> (8 * r) & 0xFF;
  return {uint32_t(std::countr_zero(cols)), y, z};
}

// v moved to its low corner: no voxel has x below the corner's, so no row wraps.
Vox normalised(const Vox& v) {
  const auto c = low_corner(v);
  Vox out{};
  for (uint32_t z = c[2]; z < 8; ++z) out[z - c[2]] = v[z] >> (c[0] + 8 * c[1]);
  return out;
}

// Invariant under the symmetries and shifts, to bucket candidates: the voxel count and
// the three axes' slice counts without empty ends, each the lesser of it and its reverse,
// sorted.
uint64_t invariant(const Vox& v) {
  std::array<std::array<uint8_t, 8>, 3> prof{};
  uint64_t count = 0;
  for_each_voxel(v, [&](uint32_t x, uint32_t y, uint32_t z) {
    ++prof[0][x], ++prof[1][y], ++prof[2][z], ++count;
  });
  std::array<uint64_t, 3> key{};
  for (int a = 0; a < 3; ++a) {
    auto& p = prof[size_t(a)];
    int lo = 0, hi = 7;
    while (p[size_t(lo)] == 0) ++lo;
    while (p[size_t(hi)] == 0) --hi;
    std::array<uint8_t, 8> f{}, r{};
    for (int i = lo; i <= hi; ++i) f[size_t(i - lo)] = p[size_t(i)], r[size_t(hi - i)] = p[size_t(i)];
    const auto& m = std::min(f, r);
    uint64_t k = 0;
    for (int i = 0; i < 8; ++i) k = k * 131 + m[size_t(i)];
    key[size_t(a)] = k;
  }
  std::sort(key.begin(), key.end());
  uint64_t h = count;
  for (uint64_t k : key) h = (h ^ k) * 0x9E3779B97F4A7C15ull + (h >> 29);
  return h;
}

struct Key {
  Vox form;     // the least normalised transform
  unsigned t;   // the least transform giving it
};

Key key_of(const Vox& v) {
  Key best{normalised(v), 0};
  for (unsigned t = 1; t < cube48::kCount; ++t) {
    const Vox f = normalised(transformed(t, v));
    if (f < best.form) best = {f, t};
  }
  return best;
}

uint8_t octants(const Vox& v) {
  uint8_t m = 0;
  for_each_voxel(v, [&](uint32_t x, uint32_t y, uint32_t z) { m |= uint8_t(1u << (x >> 2 | (y >> 2) << 1 | (z >> 2) << 2)); });
  return m;
}

uint64_t stabiliser_of(const Vox& v) {
  uint64_t s = 1;
  for (unsigned t = 1; t < cube48::kCount; ++t)
    if (transformed(t, v) == v) s |= uint64_t(1) << t;
  return s;
}

// Appends node i of lv to out, with its children (child ids unchanged) when it has any.
void append_node(Level& out, const Level& lv, uint32_t i, bool children) {
  out.mask.push_back(lv.mask[i]);
  out.stabiliser.push_back(lv.stabiliser[i]);
  out.first.push_back(uint32_t(out.child.size()));
  if (!children) return;
  const unsigned k = unsigned(std::popcount(unsigned(lv.mask[i])));
  for (unsigned j = 0; j < k; ++j) {
    out.child.push_back(lv.child[lv.first[i] + j]);
    out.tag.push_back(lv.tag[lv.first[i] + j]);
  }
}

// Keeps the nodes of level l + 1 that `kept` level-l nodes point to, renumbered in order;
// returns the new id of each old one (or ~0u).
std::vector<uint32_t> compact_below(Dag& dag, int l) {
  const Level& up = dag.levels[size_t(l)];
  Level& lv = dag.levels[size_t(l) + 1];
  std::vector<uint32_t> id(lv.size(), ~0u);
  for (uint32_t c : up.child) id[c] = 0;
  Level out;
  uint32_t next = 0;
  for (uint32_t i = 0; i < lv.size(); ++i) {
    if (id[i] == ~0u) continue;
    id[i] = next++;
    append_node(out, lv, i, l + 2 < int(dag.levels.size()));
  }
  lv = std::move(out);
  for (uint32_t& c : dag.levels[size_t(l)].child) c = id[c];
  return id;
}

}  // namespace

Translated translate(Dag dag) {
  Translated r;
  const int L = int(dag.levels.size()), A = L - 3;
  if (A < 0) {
    r.dag = std::move(dag);
    return r;
  }
  Level& lv = dag.levels[size_t(A)];
  const uint32_t count = uint32_t(lv.size());
  std::vector<uint32_t> refs(count, 0);
  if (A == 0) refs[dag.root] = 1;
  else
    for (uint32_t c : dag.levels[size_t(A) - 1].child) ++refs[c];
  std::vector<Vox> vox(count);
  std::vector<std::pair<uint64_t, uint32_t>> by_inv(count);
  for (uint32_t i = 0; i < count; ++i) {
    vox[i] = voxels_of(dag, A, i);
    by_inv[i] = {invariant(vox[i]), i};
  }
  std::sort(by_inv.begin(), by_inv.end());
  // rep[i]: the node of i's class that is kept (i itself if kept); each other member is
  // g applied to its alias's voxels, the kept node shifted.
  std::vector<uint32_t> rep(count);
  std::iota(rep.begin(), rep.end(), 0u);
  struct Member {
    uint32_t id, rep;
    unsigned g;
    Vox alias;
  };
  std::vector<Member> members;
  uint64_t classes = 0;
  for (size_t b = 0; b < by_inv.size();) {
    size_t e = b;
    while (e < by_inv.size() && by_inv[e].first == by_inv[b].first) ++e;
    if (e - b == 1) {
      ++classes;
      b = e;
      continue;
    }
    std::vector<std::pair<Key, uint32_t>> keyed;
    for (size_t i = b; i < e; ++i) keyed.push_back({key_of(vox[by_inv[i].second]), by_inv[i].second});
    std::sort(keyed.begin(), keyed.end(), [](const auto& x, const auto& y) {
      return x.first.form != y.first.form ? x.first.form < y.first.form : x.second < y.second;
    });
    for (size_t c = 0; c < keyed.size();) {
      size_t d = c;
      while (d < keyed.size() && keyed[d].first.form == keyed[c].first.form) ++d;
      ++classes;
      size_t best = c;  // most referenced, then lowest id (the sort's order)
      for (size_t i = c + 1; i < d; ++i)
        if (refs[keyed[i].second] > refs[keyed[best].second]) best = i;
      const uint32_t m = keyed[best].second;
      const unsigned hm = keyed[best].first.t;
      for (size_t i = c; i < d; ++i) {
        if (i == best) continue;
        const uint32_t j = keyed[i].second;
        const unsigned hj = keyed[i].first.t;
        // X = hm^-1 (hj (node j)) is a shift of node m, and node j = (hj^-1 o hm)(X).
        Vox x = transformed(cube48::compose(cube48::inverse(hm), hj), vox[j]);
        if (normalised(x) != normalised(vox[m])) throw Error("cube48tr: node " + std::to_string(j) + " is not a shift of its class's node");
        members.push_back({j, m, cube48::compose(cube48::inverse(hj), hm), x});
        rep[j] = m;
      }
      c = d;
    }
    b = e;
  }
  r.classes = classes;
  // Level A renumbered: the real nodes in order, then the aliases.
  std::vector<uint32_t> id(count, ~0u);
  std::vector<uint32_t> alias_of(count, ~0u);
  uint32_t next = 0;
  for (uint32_t i = 0; i < count; ++i)
    if (rep[i] == i) id[i] = next++;
  r.aliases.first = next;
  r.aliases.fixed.assign(next, 0);
  std::vector<uint64_t> alias_stab;
  for (const Member& m : members) {
    alias_of[m.id] = uint32_t(r.aliases.size());
    const auto lm = low_corner(vox[m.rep]), lx = low_corner(m.alias);
    uint16_t shift = 0;
    for (int a = 0; a < 3; ++a) shift |= uint16_t((int(lx[size_t(a)]) - int(lm[size_t(a)]) + 7) << (4 * a));
    r.aliases.target.push_back(id[m.rep]);
    r.aliases.shift.push_back(shift);
    r.aliases.mask.push_back(octants(m.alias));
    r.aliases.fixed[id[m.rep]] = 1;
    alias_stab.push_back(stabiliser_of(m.alias));
  }
  std::vector<unsigned> g_of(count, 0);
  for (const Member& m : members) g_of[m.id] = m.g;
  Level out;
  for (uint32_t i = 0; i < count; ++i)
    if (rep[i] == i) append_node(out, lv, i, true);
  for (size_t a = 0; a < r.aliases.size(); ++a) {
    out.mask.push_back(0);
    out.stabiliser.push_back(alias_stab[a]);
    out.first.push_back(uint32_t(out.child.size()));
  }
  lv = std::move(out);
  if (A == 0) {
    dag.root = id[dag.root];
  } else {
    Level& up = dag.levels[size_t(A) - 1];
    for (size_t e = 0; e < up.child.size(); ++e) {
      const uint32_t c = up.child[e];
      if (rep[c] == c) {
        up.child[e] = id[c];
      } else {
        const uint32_t a = alias_of[c];
        up.child[e] = r.aliases.first + a;
        up.tag[e] = uint8_t(cube48::reduce(cube48::compose(up.tag[e], g_of[c]), alias_stab[a]));
      }
    }
  }
  compact_below(dag, A);
  compact_below(dag, A + 1);
  r.dag = std::move(dag);
  return r;
}

}  // namespace ssv::cube48tr
