#include "structures/cube48pt/cube48pt_encode.h"

#include <algorithm>
#include <bit>
#include <future>
#include <string>
#include <vector>

#include "common/errors.h"
#include "structures/cube48/cube48_encode.h"
#include "structures/cube48/cube48_group.h"
#include "structures/cube48pt/cube48pt_layout.h"

namespace ssv::cube48pt {
namespace {

using cube48::Dag;
using cube48::Level;

}  // namespace

uint64_t brick_bits(const Dag& dag, uint32_t id) {
  const size_t L = dag.levels.size();
  const Level& lv = dag.levels[L - 2];
  const Level& grids = dag.levels[L - 1];
  uint64_t bits = 0;
  uint32_t k = lv.first[id];
  for (unsigned s = 0; s < 8; ++s) {
    if (!(lv.mask[id] >> s & 1u)) continue;
    bits |= uint64_t(cube48::apply8(lv.tag[k], grids.mask[lv.child[k]])) << (8 * s);
    ++k;
  }
  return bits;
}

namespace {

// A level's distinct (child, transform) pairs: keys sorted (child << 6 | transform), and
// each one's table position when they are ranked most referenced first, ties by key; and
// each pointer's position, in the order the pointers were given (the encoder's order of
// its parents' slots), so the encoder reads it in turn instead of looking each one up.
struct Pairs {
  std::vector<uint64_t> key, count;    // by key
  std::vector<uint64_t> rank;          // by key: position in the ranking
  std::vector<uint64_t> ranked;        // counts in ranking order
  std::vector<uint32_t> pointer_rank;  // by pointer: its pair's position in the ranking
};

// keys: the level's pointers (child << 6 | transform) to children 0 .. children - 1.
// Sorted by a counting sort on the child (a level has millions of pointers), then each
// child's transforms by value: the same order as sorting the keys.
Pairs pairs_of(const std::vector<uint64_t>& keys, size_t children) {
  if (keys.size() >= uint64_t(1) << 32) throw LimitError("cube48pt: over 2^32 pointers in a level");
  Pairs p;
  p.key.reserve(keys.size());
  p.count.reserve(keys.size());
  std::vector<uint32_t> pair_of(keys.size());
  {  // the sort's arrays go before the ranking's are made: a level's can be gigabytes
    std::vector<uint32_t> start(children + 1, 0);
    for (uint64_t k : keys) ++start[size_t(k >> 6) + 1];
    for (size_t c = 0; c < children; ++c) start[c + 1] += start[c];
    std::vector<uint64_t> by_child(keys.size());  // transform << 32 | pointer index
    {
      std::vector<uint32_t> fill(start.begin(), start.end() - 1);
      for (size_t j = 0; j < keys.size(); ++j) by_child[fill[size_t(keys[j] >> 6)]++] = (keys[j] & 63) << 32 | j;
    }
    for (size_t c = 0; c < children; ++c) {
      const auto b = by_child.begin() + start[c], e = by_child.begin() + start[c + 1];
      if (e - b > 1) std::sort(b, e);
      for (auto i = b; i != e;) {
        auto j = i;
        const uint64_t t = *i >> 32;
        for (; j != e && *j >> 32 == t; ++j) pair_of[*j & 0xFFFFFFFFu] = uint32_t(p.key.size());
        p.key.push_back(uint64_t(c) << 6 | t);
        p.count.push_back(uint64_t(j - i));
        i = j;
      }
    }
  }
  // Ranked by a counting sort on the count, most referenced first, ties by key: a pair's
  // rank is the number of pairs with a larger count plus those before it with its count.
  uint64_t most = 0;
  for (uint64_t c : p.count) most = std::max(most, c);
  std::vector<uint32_t> at(size_t(most) + 2, 0);  // at[most - c + 1]: pairs with count c
  for (uint64_t c : p.count) ++at[size_t(most - c) + 1];
  for (size_t i = 1; i < at.size(); ++i) at[i] += at[i - 1];
  p.rank.resize(p.key.size());
  p.ranked.resize(p.key.size());
  for (size_t i = 0; i < p.key.size(); ++i) {
    const uint32_t r = at[size_t(most - p.count[i])]++;
    p.rank[i] = r;
    p.ranked[r] = p.count[i];
  }
  p.pointer_rank = std::move(pair_of);
  for (uint32_t& r : p.pointer_rank) r = uint32_t(p.rank[r]);
  return p;
}

// The class of table position r under `code` (a direct pointer past the table; the
// third table class is code 3).
unsigned class_of(const LevelCode& code, uint64_t r) {
  if (r >= code.entries) return CUBE48PT_DIRECT;
  if (r < uint64_t(1) << code.w[0]) return 0;
  return r < (uint64_t(1) << code.w[0]) + (uint64_t(1) << code.w[1]) ? 1u : 3u;
}
unsigned table_class(unsigned cl) { return cl == 3 ? 2 : cl; }
uint64_t class_base(const LevelCode& code, unsigned cl) {
  uint64_t b = 0;
  for (unsigned i = 0; i < table_class(cl); ++i) b += uint64_t(1) << code.w[i];
  return b;
}
unsigned field_bits(const LevelCode& code, unsigned c) { return c == CUBE48PT_DIRECT ? 6 + code.offset_bits : code.w[table_class(c)]; }

// LSB-first bit writer into zeroed words.
void put_bits(std::vector<uint32_t>& words, uint64_t pos, unsigned w, uint64_t v) {
  for (unsigned i = 0; i < w;) {
    const unsigned sh = unsigned(pos & 31), take = std::min(w - i, 32 - sh);
    const uint64_t part = (v >> i) & ((uint64_t(1) << take) - 1);
    words[size_t(pos >> 5)] |= uint32_t(part << sh);
    pos += take;
    i += take;
  }
}

}  // namespace

LevelCode choose_code(const std::vector<uint64_t>& f, uint64_t nodes, unsigned offset_bits, unsigned classes, bool tables) {
  const uint64_t D = 6 + offset_bits;
  std::vector<uint64_t> F(f.size() + 1, 0);
  for (size_t i = 0; i < f.size(); ++i) F[i + 1] = F[i] + f[i];
  const uint64_t K = F.back(), N = f.size();
  LevelCode best;
  best.offset_bits = offset_bits;
  best.runs = classes == 2;
  best.bits = 8 * nodes + 2 * K + K * D;
  if (!tables || N == 0) return best;
  // An entry costs D bits once and saves D - w bits per reference, so the classes take
  // pairs, most referenced first, while that pays; a class not filled ends the table.
  const unsigned maxw = unsigned(std::min<uint64_t>(D - 1, std::bit_width(N)));
  for (unsigned w0 = 0; w0 <= maxw; ++w0)
    for (unsigned w1 = w0; w1 <= maxw; ++w1)
      for (unsigned w2 = classes == 3 ? w1 : 0; w2 <= (classes == 3 ? maxw : 0); ++w2) {
      const unsigned w[3] = {w0, w1, w2};
      uint64_t i = 0, cost = 0;
      for (unsigned c = 0; c < classes; ++c) {
        const uint64_t cap = uint64_t(1) << w[c], gain = D - w[c], end = std::min(N, i + cap);
        const auto it = std::partition_point(f.begin() + ptrdiff_t(i), f.begin() + ptrdiff_t(end), [&](uint64_t x) { return x * gain > D; });
        const uint64_t m = uint64_t(it - f.begin()) - i;
        cost += (F[i + m] - F[i]) * w[c] + m * D;
        i += m;
        if (m < cap) break;
      }
      cost += (K - F[i]) * D + 8 * nodes + 2 * K;
      if (cost < best.bits) best = {{w0, w1, w2}, 0, offset_bits, classes == 2, i, cost};
    }
  return best;
}

unsigned choose_delta_bits(const std::vector<uint64_t>& deltas, unsigned offset_bits) {
  unsigned best = offset_bits;
  uint64_t best_bits = uint64_t(deltas.size()) * offset_bits;
  for (unsigned r = 0; r < offset_bits; ++r) {
    uint64_t bits = 0;
    for (uint64_t d : deltas) bits += d < uint64_t(1) << r ? r : 6 + offset_bits;
    if (bits < best_bits) best = r, best_bits = bits;
  }
  return best;
}

namespace {

Structure encode_impl(Dag dag, const EncodeInput& in, bool coded, bool relative, const Aliases* al, Format format) {
  const int L = int(dag.levels.size());
  if (L < 2) throw UsageError("cube48pt: at least 2 levels");
  const int leaf = L - 2, n = L - 1;
  const uint64_t bricks = dag.levels[size_t(leaf)].size();
  // Aliases at level A = L-3: ids al->first and up of it; not owned, nor their targets.
  const int A = leaf - 1;
  if (A < 0) al = nullptr;  // no level above the bricks: a plain cube48pt buffer
  const uint64_t na = al ? al->size() : 0;
  if (al && (A < 0 || al->first + na != dag.levels[size_t(A)].size() || al->fixed.size() != al->first))
    throw Error("cube48pt: aliases do not match level L-3 of the graph");
  auto is_alias = [&](int l, uint32_t id) { return al && l == A && id >= al->first; };
  auto is_fixed = [&](int l, uint32_t id) { return al && l == A && (id >= al->first || al->fixed[id]); };
  unsigned alias_bits = 0;  // a: the width of an alias's node offset
  unsigned alias_rec = 0;   // an alias record's bits, 20 + a
  // owned[l][id]: the node has one reference, so it can sit in its parent's run.
  std::vector<std::vector<uint8_t>> owned(static_cast<size_t>(n));
  owned[0].assign(dag.levels[0].size(), 0);
  for (int l = 0; l < leaf; ++l) {
    std::vector<uint32_t> refs(dag.levels[size_t(l) + 1].size(), 0);
    for (uint32_t c : dag.levels[size_t(l)].child) ++refs[c];
    owned[size_t(l) + 1].resize(refs.size());
    for (size_t i = 0; i < refs.size(); ++i) owned[size_t(l) + 1][i] = coded && refs[i] == 1 && !is_fixed(l + 1, uint32_t(i));
  }
  // Top down, each singly referenced node takes its pointer's transform into itself (it
  // is stored as its parent sees it), so run pointers carry no transform. Its children's
  // transforms compose with it, reduced again modulo their stabilisers.
  std::vector<uint8_t> brick_t(bricks, 0);
  for (int l = 0; l < leaf; ++l) {
    Level& lv = dag.levels[size_t(l)];
    for (size_t e = 0; e < lv.child.size(); ++e) {
      const uint32_t c = lv.child[e];
      const unsigned t = lv.tag[e];
      if (!owned[size_t(l) + 1][c] || t == 0) continue;
      lv.tag[e] = 0;
      if (l + 1 == leaf) {
        brick_t[c] = uint8_t(t);
        continue;
      }
      Level& cl = dag.levels[size_t(l) + 1];
      const Level& gl = dag.levels[size_t(l) + 2];
      struct Kid {
        unsigned slot;
        uint32_t child;
        uint8_t tag;
      };
      Kid kids[8];
      unsigned nk = 0;
      uint32_t k = cl.first[c];
      for (unsigned slot = 0; slot < 8; ++slot) {
        if (!(cl.mask[c] >> slot & 1u)) continue;
        const uint32_t g = cl.child[k];
        kids[nk++] = {cube48::apply_slot(t, slot), g, uint8_t(cube48::reduce(cube48::compose(t, cl.tag[k]), gl.stabiliser[g]))};
        ++k;
      }
      for (unsigned i = 1; i < nk; ++i)  // by slot; at most 8
        for (unsigned j = i; j > 0 && kids[j].slot < kids[j - 1].slot; --j) std::swap(kids[j], kids[j - 1]);
      for (size_t i = 0; i < nk; ++i) {
        cl.child[cl.first[c] + i] = kids[i].child;
        cl.tag[cl.first[c] + i] = kids[i].tag;
      }
      cl.mask[c] = cube48::apply8(t, cl.mask[c]);
    }
  }
  std::vector<Pairs> pairs(size_t(std::max(leaf, 0)));
  std::vector<LevelCode> code(static_cast<size_t>(n));
  std::vector<uint64_t> units(static_cast<size_t>(n)), node_bits(static_cast<size_t>(n));
  std::vector<std::vector<uint64_t>> size(static_cast<size_t>(n));  // node id -> size in its level's units
  size[size_t(leaf)].assign(bricks, 1);
  units[size_t(leaf)] = bricks;
  // The delta of each run child after its run's first: the units of the run before it.
  // run_level[l]: level l codes runs (else its class 3 is a third table class).
  std::vector<uint8_t> run_level(static_cast<size_t>(n), 1);
  auto in_run = [&](int l, uint32_t child) { return run_level[size_t(l)] && owned[size_t(l) + 1][child]; };
  auto for_each_run_child = [&](int l, uint32_t id, auto&& fn) {
    const Level& lv = dag.levels[size_t(l)];
    const unsigned k = unsigned(std::popcount(unsigned(lv.mask[id])));
    uint64_t delta = 0;
    bool first = true;
    for (unsigned i = 0; i < k; ++i) {
      const uint32_t e = lv.first[id] + i, c = lv.child[e];
      if (!in_run(l, c)) continue;
      fn(i, first, delta);
      first = false;
      delta += size[size_t(l) + 1][c];
    }
  };
  // Bottom up: a level's direct pointers are as wide as the level below is long.
  for (int l = leaf - 1; l >= 0; --l) {
    const Level& lv = dag.levels[size_t(l)];
    const uint64_t u = units[size_t(l) + 1];
    const unsigned o = u > 1 ? unsigned(std::bit_width(u - 1)) : 1u;
    if (o > 32) throw LimitError("cube48pt: level " + std::to_string(l + 1) + " is over 2^32 bits");
    // Runs with two table classes, or three table classes and no runs: the smaller.
    std::vector<uint64_t> keys, all, deltas;
    keys.reserve(lv.child.size());
    all.reserve(lv.child.size());
    uint64_t run_bits = 0;
    for (uint32_t e = 0; e < lv.child.size(); ++e) {
      all.push_back(uint64_t(lv.child[e]) << 6 | lv.tag[e]);
      if (!owned[size_t(l) + 1][lv.child[e]]) keys.push_back(all.back());
    }
    const size_t children = dag.levels[size_t(l) + 1].size();
    // The three-class code's pairs (every pointer) on a second thread, beside the runs'.
    std::future<Pairs> all_pairs;
    if (coded && in.threads >= 2) all_pairs = std::async(std::launch::async, [&all, children] { return pairs_of(all, children); });
    for (uint32_t id = 0; id < lv.size(); ++id)
      for_each_run_child(l, id, [&](unsigned, bool first, uint64_t delta) {
        if (first) run_bits += 2 + o;
        else deltas.push_back(delta);
      });
    pairs[size_t(l)] = pairs_of(keys, children);
    LevelCode& c = code[size_t(l)];
    c = choose_code(pairs[size_t(l)].ranked, lv.size(), o, 2, coded);
    c.delta_bits = choose_delta_bits(deltas, o);
    for (uint64_t d : deltas) run_bits += 2 + (d < uint64_t(1) << c.delta_bits ? c.delta_bits : 6 + o);
    c.bits += run_bits;
    if (coded) {
      Pairs p3 = all_pairs.valid() ? all_pairs.get() : pairs_of(all, children);
      const LevelCode t3 = choose_code(p3.ranked, lv.size(), o, 3, coded);
      if (t3.bits < c.bits) {
        c = t3;
        pairs[size_t(l)] = std::move(p3);
        run_level[size_t(l)] = 0;
      }
    }
    size[size_t(l)].resize(lv.size());
    uint64_t total = 0;
    // The pointers outside runs, in slot order, are the ones pairs_of was given.
    const uint32_t* rank = pairs[size_t(l)].pointer_rank.data();
    for (uint32_t id = 0; id < lv.size(); ++id) {
      const unsigned k = unsigned(std::popcount(unsigned(lv.mask[id])));
      uint64_t bits = 8 + 2 * k;
      for (unsigned i = 0; i < k; ++i) {
        const uint32_t e = lv.first[id] + i;
        if (!in_run(l, lv.child[e])) bits += field_bits(c, class_of(c, *rank++));
      }
      for_each_run_child(l, id, [&](unsigned, bool first, uint64_t delta) {
        bits += first ? o : delta < uint64_t(1) << c.delta_bits ? c.delta_bits : 6 + o;
      });
      if (is_alias(l, id)) continue;
      size[size_t(l)][id] = bits;
      total += bits;
    }
    if (rank != pairs[size_t(l)].pointer_rank.data() + pairs[size_t(l)].pointer_rank.size())
      throw Error("cube48pt: level " + std::to_string(l) + "'s pointers are not its pairs' pointers");
    node_bits[size_t(l)] = total;
    units[size_t(l)] = total;
    if (l == A && al) {
      // An alias names a real node by its offset; the aliases follow the level's table.
      alias_bits = total > 1 ? unsigned(std::bit_width(total - 1)) : 1u;
      alias_rec = 20 + alias_bits;
      for (uint64_t i = 0; i < na; ++i) size[size_t(l)][al->first + i] = alias_rec;
      units[size_t(l)] = total + c.entries * (6 + c.offset_bits) + na * alias_rec;
    }
  }
  // Top down: each level in the order of its parents' runs, the shared nodes after them.
  std::vector<std::vector<uint64_t>> pos(static_cast<size_t>(n));  // node id -> offset in units
  for (int l = 0; l < n; ++l) {
    const size_t count = dag.levels[size_t(l)].size();
    std::vector<uint32_t> order;
    order.reserve(count);
    if (l == 0) {
      order.push_back(dag.root);
    } else {
      const Level& up = dag.levels[size_t(l) - 1];
      const std::vector<uint64_t>& up_pos = pos[size_t(l) - 1];
      std::vector<uint32_t> up_order(up.size());
      for (uint32_t id = 0; id < up.size(); ++id) up_order[id] = id;
      std::sort(up_order.begin(), up_order.end(), [&](uint32_t a, uint32_t b) { return up_pos[a] < up_pos[b]; });
      for (uint32_t p : up_order) {
        const unsigned k = unsigned(std::popcount(unsigned(up.mask[p])));
        for (unsigned i = 0; i < k; ++i) {
          const uint32_t c = up.child[up.first[p] + i];
          if (owned[size_t(l)][c]) order.push_back(c);
        }
      }
    }
    for (uint32_t id = 0; id < count; ++id)
      if (!owned[size_t(l)][id] && !(l == 0 && id == dag.root) && !is_alias(l, id)) order.push_back(id);
    const uint64_t aliases_here = l == A ? na : 0;
    if (order.size() + aliases_here != count) throw Error("cube48pt: a node of level " + std::to_string(l) + " is not placed once");
    pos[size_t(l)].assign(count, 0);
    uint64_t at = 0;
    for (uint32_t id : order) {
      pos[size_t(l)][id] = at;
      at += size[size_t(l)][id];
    }
    at += code[size_t(l)].entries * (6 + code[size_t(l)].offset_bits);
    for (uint64_t i = 0; i < aliases_here; ++i) pos[size_t(l)][al->first + i] = at + i * alias_rec;
  }
  // Absolute bit positions of each level's nodes (d0) and table (d1). A buffer past 2^32
  // bits is relative: each level starts on a 64-bit boundary, and its positions count from
  // its first word.
  std::vector<uint64_t> d0(static_cast<size_t>(n)), d1(static_cast<size_t>(n));
  uint64_t at = 0, data_bits = 0;
  auto place = [&](bool rel) {
    at = 32 * (2 + 4 * uint64_t(n));
    data_bits = 0;
    for (int l = 0; l < leaf; ++l) {
      if (rel) at = (at + 63) & ~uint64_t(63);
      d0[size_t(l)] = at;
      d1[size_t(l)] = at + node_bits[size_t(l)];
      const uint64_t table = code[size_t(l)].entries * (6 + code[size_t(l)].offset_bits) + (l == A ? na * alias_rec : 0);
      at = d1[size_t(l)] + table;
      data_bits += node_bits[size_t(l)] + table;
    }
    at = (at + 63) & ~uint64_t(63);
    d0[size_t(leaf)] = at;
    at += 64 * bricks;
    d1[size_t(leaf)] = at;
  };
  place(relative);
  if (!relative && at + 32 > 0xFFFFFFFFull) place(relative = true);
  if (relative) {
    for (int l = 0; l < n; ++l) {
      const uint64_t extent = (l + 1 < n ? d0[size_t(l) + 1] : at) - d0[size_t(l)];
      if (extent + 32 > 0xFFFFFFFFull) throw LimitError("cube48pt: level " + std::to_string(l) + " is over 2^32 bits");
    }
    if (at / 32 + 1 > 0xFFFFFFFFull) throw LimitError("cube48pt: " + std::to_string(at) + " bits exceed the 32-bit word index range");
  }
  // An alias's virtual bricks are named past the bricks' positions (cube48tr_layout.h).
  if (na && (relative ? 64 * bricks : d1[size_t(leaf)]) + 8 * na > 0xFFFFFFFFull)
    throw LimitError("cube48pt: " + std::to_string(na) + " aliases' virtual bricks exceed 32-bit positions");
  std::vector<uint32_t> words(size_t((at + 31) / 32 + 1), 0);
  words[0] = uint32_t(n);
  words[1] = dag.root_tag | (relative ? CUBE48PT_FLAG_RELATIVE : 0u) | (al ? CUBE48PT_FLAG_ALIASES : 0u);
  for (int l = 0; l < n; ++l) {
    const LevelCode& c = code[size_t(l)];
    words[2 + 4 * size_t(l)] = uint32_t(relative ? d0[size_t(l)] / 32 : d0[size_t(l)]);
    words[3 + 4 * size_t(l)] = uint32_t(relative ? d1[size_t(l)] - d0[size_t(l)] : d1[size_t(l)]);
    if (l < leaf) {
      words[4 + 4 * size_t(l)] = cube48pt_pack_widths(c.w[0], c.w[1], c.runs ? c.delta_bits : c.w[2], c.offset_bits) | (c.runs ? 0u : CUBE48PT_TABLE3) |
                                 (l == A ? alias_bits << 23 : 0u);
      words[5 + 4 * size_t(l)] = uint32_t(c.entries);
    } else if (al) {
      words[4 + 4 * size_t(l)] = uint32_t(na);
    }
  }
  // The offset of a pointer to child id of level l + 1 (bricks: positions are indices).
  auto offset_of = [&](int l, uint32_t child) { return pos[size_t(l) + 1][child]; };
  for (int l = 0; l < leaf; ++l) {
    const Level& lv = dag.levels[size_t(l)];
    const LevelCode& c = code[size_t(l)];
    const Pairs& pr = pairs[size_t(l)];
    const unsigned D = 6 + c.offset_bits;
    const uint32_t* rank = pr.pointer_rank.data();
    for (uint32_t id = 0; id < lv.size(); ++id) {
      uint64_t p = d0[size_t(l)] + pos[size_t(l)][id];
      if (is_alias(l, id)) {
        const uint32_t i = id - al->first;
        put_bits(words, p, 8, al->mask[i]);
        put_bits(words, p + 8, alias_bits, pos[size_t(l)][al->target[i]]);
        put_bits(words, p + 8 + alias_bits, 12, al->shift[i]);
        continue;
      }
      const unsigned k = unsigned(std::popcount(unsigned(lv.mask[id])));
      put_bits(words, p, 8, lv.mask[id]);
      uint64_t field = p + 8 + 2 * k;
      uint64_t run_base = 0;
      bool run_open = false;
      for (unsigned i = 0; i < k; ++i) {
        const uint32_t e = lv.first[id] + i, child = lv.child[e];
        unsigned cl = CUBE48PT_DIRECT;
        uint64_t r = 0;
        if (in_run(l, child)) {
          const uint64_t off = offset_of(l, child);
          cl = CUBE48PT_RUN;
          if (!run_open) {
            run_open = true;
            run_base = off;
            put_bits(words, field, c.offset_bits, off);
            field += c.offset_bits;
          } else if (off - run_base < uint64_t(1) << c.delta_bits) {
            put_bits(words, field, c.delta_bits, off - run_base);
            field += c.delta_bits;
          } else {
            cl = CUBE48PT_DIRECT;  // too far for a delta: transform 0, offset
            put_bits(words, field + 6, c.offset_bits, off);
            field += 6 + c.offset_bits;
          }
          put_bits(words, p + 8 + 2 * i, 2, cl);
          continue;
        }
        r = *rank++;
        cl = class_of(c, r);
        put_bits(words, p + 8 + 2 * i, 2, cl);
        if (cl == CUBE48PT_DIRECT) {
          put_bits(words, field, 6, lv.tag[e]);
          put_bits(words, field + 6, c.offset_bits, offset_of(l, child));
        } else {
          put_bits(words, field, field_bits(c, cl), r - class_base(c, cl));
        }
        field += field_bits(c, cl);
      }
      if (field - p != size[size_t(l)][id]) throw Error("cube48pt: node size mismatch at level " + std::to_string(l));
    }
    if (rank != pr.pointer_rank.data() + pr.pointer_rank.size())
      throw Error("cube48pt: level " + std::to_string(l) + "'s pointers are not its pairs' pointers");
    for (size_t i = 0; i < pr.key.size(); ++i) {
      if (pr.rank[i] >= c.entries) continue;
      const uint64_t q = d1[size_t(l)] + pr.rank[i] * D;
      put_bits(words, q, 6, pr.key[i] & 63);
      put_bits(words, q + 6, c.offset_bits, offset_of(l, uint32_t(pr.key[i] >> 6)));
    }
  }
  for (uint32_t id = 0; id < bricks; ++id) {
    const uint64_t b = cube48::transform_brick(brick_t[id], brick_bits(dag, id));
    const size_t w = size_t((d0[size_t(leaf)] + 64 * pos[size_t(leaf)][id]) / 32);
    words[w] = uint32_t(b);
    words[w + 1] = uint32_t(b >> 32);
  }
  // It reads no leaf-size option (always 4^3 bricks), as cube48.
  return finish_encode({.format = format, .levels = L, .leaf = LeafSize::k4, .data_bytes = (data_bits + 7) / 8 + 8 * bricks},
                       in, dag.nodes_per_level(), std::move(words), validate);
}

}  // namespace

Structure encode(Dag dag, const EncodeInput& in, bool coded, bool relative) {
  return encode_impl(std::move(dag), in, coded, relative, nullptr, kFormat);
}

Structure encode(Dag dag, const EncodeInput& in, const Aliases& aliases, Format format, bool relative) {
  return encode_impl(std::move(dag), in, true, relative, &aliases, format);
}

}  // namespace ssv::cube48pt
