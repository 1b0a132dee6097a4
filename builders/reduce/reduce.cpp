#include "builders/reduce/reduce.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>

#include "builders/reduce/reduce_worker.h"
#include "builders/reduce/symmetry.h"
#include "common/errors.h"
#include "common/id_table.h"

namespace ssv {

const char* matching_name(Matching m) {
  switch (m) {
    case Matching::kIdentity: return "identity";
    case Matching::kExact: return "exact";
    case Matching::kPaper: return "paper";
    case Matching::kSymvox: return "symvox";
  }
  return "?";
}

std::optional<Matching> parse_reflective_matching(std::string_view name) {
  for (Matching m : {Matching::kExact, Matching::kPaper, Matching::kSymvox})
    if (name == matching_name(m)) return m;
  return std::nullopt;
}

uint64_t SvoCounts::total() const {
  uint64_t n = 0;
  for (uint64_t c : nodes_per_level) n += c;
  return n;
}

uint64_t DagCommon::node_count() const {
  uint64_t n = 0;
  for (const auto& l : levels_) n += l.size();
  return n;
}

std::vector<uint64_t> DagCommon::nodes_per_level() const {
  std::vector<uint64_t> v;
  for (const auto& l : levels_) v.push_back(l.size());
  return v;
}

uint64_t DagCommon::brick_bits(uint32_t id) const {
  const DagLevel& bl = levels_[levels_.size() - 2];
  const DagLevel& leaves = levels_.back();
  const uint8_t mask = bl.mask(id);
  auto kids = bl.children(id);
  uint64_t w = 0;
  size_t k = 0;
  for (unsigned s = 0; s < 8; ++s) {
    if (!(mask >> s & 1u)) continue;
    const uint8_t leaf = leaves.mask(kids[k++]);
    w |= uint64_t(sym::reflect8(leaf, bl.tag(id, s))) << (8 * s);
  }
  return w;
}

namespace {

// Hash-cons table over the records of one DagLevel, which holds every record of the
// level (common/id_table.h): at 256K^3 the tables are the builder's largest part after
// the graphs.
class NodeTable {
  static auto same(const DagLevel& level, const uint32_t* key, size_t n) {
    return [&level, key, n](uint32_t id) {
      const uint32_t* rec = level.words.data() + level.first[id];
      // Records of one level with equal headers have equal lengths.
      return rec[0] == key[0] && std::memcmp(rec, key, n * sizeof(uint32_t)) == 0;
    };
  }

 public:
  // The id of the record key[0..n) in `level`, appending it when new.
  uint32_t intern(DagLevel& level, const uint32_t* key, size_t n, uint8_t stab, bool store_stab) {
    const IdTable::Probe p = table_.find(hash_words(key, n), same(level, key, n));
    if (p.id >= 0) return uint32_t(p.id);
    if (level.first.size() >= 0xFFFFFFFEu || level.words.size() + n > 0xFFFFFFFFu)
      throw LimitError("a DAG level exceeds 2^32 nodes or words");
    const uint32_t id = uint32_t(level.first.size());
    level.first.push_back(uint32_t(level.words.size()));
    level.words.insert(level.words.end(), key, key + n);
    if (store_stab) level.stabilizer.push_back(stab);
    // Every record is a header word and one word per child in its mask.
    table_.add(p, id, [&level](uint32_t i) {
      const uint32_t* rec = level.words.data() + level.first[i];
      return hash_words(rec, 1 + size_t(std::popcount(rec[0] & 0xFFu)));
    });
    return id;
  }

  uint64_t bytes() const { return table_.bytes(); }

  // The id of the record key[0..n) in `level`, or -1 when it is not there.
  int64_t find(const DagLevel& level, const uint32_t* key, size_t n) const {
    return table_.find(hash_words(key, n), same(level, key, n)).id;
  }

 private:
  IdTable table_;
};

// Bricks (level L-2 nodes) are the most numerous nodes by far. Their identity is the raw
// 64-bit grid (or, under exact matching, its canonical reflection), so a flat map from
// that word skips the record construction for every brick seen before.
class BrickCache {
 public:
  BrickCache() : keys_(1 << 12, 0), vals_(1 << 12, 0) {}
  // Returns the slot for key; *found tells whether it holds the key already.
  size_t find(uint64_t key, bool* found) const {
    const size_t mask = keys_.size() - 1;
    size_t i = size_t((key * 0x9E3779B97F4A7C15ull) >> 20) & mask;
    for (;; i = (i + 1) & mask) {
      if (keys_[i] == key) {
        *found = true;
        return i;
      }
      if (keys_[i] == 0) {
        *found = false;
        return i;
      }
    }
  }
  uint64_t value(size_t slot) const { return vals_[slot]; }
  uint64_t bytes() const { return (keys_.capacity() + vals_.capacity()) * sizeof(uint64_t); }
  void insert(size_t slot, uint64_t key, uint64_t value) {
    keys_[slot] = key;
    vals_[slot] = value;
    if (++count_ * 2 > keys_.size()) grow();
  }

 private:
  void grow() {
    std::vector<uint64_t> k(keys_.size() * 2, 0), v(keys_.size() * 2, 0);
    k.swap(keys_);
    v.swap(vals_);
    for (size_t j = 0; j < k.size(); ++j) {
      if (!k[j]) continue;
      bool f;
      const size_t slot = find(k[j], &f);
      keys_[slot] = k[j];
      vals_[slot] = v[j];
    }
  }
  std::vector<uint64_t> keys_, vals_;  // key 0 never occurs: bricks are non-empty
  size_t count_ = 0;
};

// The smallest of the 8 reflections of a brick, and the transform that produces it.
inline uint64_t canonical_brick(uint64_t w, unsigned* transform) {
  uint64_t r[8];
  r[0] = w;
  r[1] = sym::reflect64(w, 1);
  r[2] = sym::reflect64(w, 2);
  r[3] = sym::reflect64(r[1], 2);
  r[4] = sym::reflect64(w, 4);
  r[5] = sym::reflect64(r[1], 4);
  r[6] = sym::reflect64(r[2], 4);
  r[7] = sym::reflect64(r[3], 4);
  unsigned best = 0;
  for (unsigned t = 1; t < 8; ++t)
    if (r[t] < r[best]) best = t;
  *transform = best;
  return r[best];
}

struct OpenNode {
  uint64_t prefix = 0;
  uint8_t mask = 0;
  std::array<ChildRef, 8> kids{};
};

}  // namespace

template <bool Sym>
class Reducer::Builder {
 public:
  // merge == false keeps every node distinct: the unmerged tree.
  Builder(int levels, Matching m, bool merge = true)
      : L_(levels), matching_(m), merge_(merge), lv_(size_t(levels)), tables_(size_t(levels)),
                                     open_(size_t(std::max(levels - 2, 0))), open_count_(open_.size(), 0) {
    leaf_id_.fill(-1);
    if (Sym && m == Matching::kSymvox) {
      seen_.resize(size_t(levels));
      seen_tables_.resize(size_t(levels));
      seen_result_.resize(size_t(levels));
    }
  }

  void consume(std::span<const Brick> bricks) {
    for (const Brick& b : bricks) {
      const ChildRef n = brick(b.bits);
      if (L_ == 2)
        root_ = n;
      else
        insert(L_ - 3, b.code >> 3, unsigned(b.code & 7), n);
    }
  }

  void finish() {
    for (int l = L_ - 3; l >= 0; --l)
      if (open_count_[size_t(l)]) flush(l);
    for (int l = 0; l + 1 < L_; ++l) {
      DagLevel& below = lv_[size_t(l + 1)];
      below.refs.assign(below.size(), 0);
      const DagLevel& cur = lv_[size_t(l)];
      for (uint32_t id = 0; id < cur.size(); ++id)
        for (uint32_t c : cur.children(id)) ++below.refs[c];
    }
    lv_[0].refs.assign(lv_[0].size(), 1);
  }

  std::vector<DagLevel>& levels() { return lv_; }
  ChildRef root() const { return root_; }

  void add_memory_use(const std::string& who, std::vector<std::pair<std::string, uint64_t>>& out) const {
    auto level_bytes = [](const std::vector<DagLevel>& lvs) {
      uint64_t b = 0;
      for (const DagLevel& l : lvs)
        b += l.words.capacity() * 4 + l.first.capacity() * 4 + l.stabilizer.capacity() + l.refs.capacity() * 4;
      return b;
    };
    auto table_bytes = [](const std::vector<NodeTable>& ts) {
      uint64_t b = 0;
      for (const NodeTable& t : ts) b += t.bytes();
      return b;
    };
    out.push_back({who + ".graph", level_bytes(lv_)});
    out.push_back({who + ".tables", table_bytes(tables_)});
    out.push_back({who + ".brick_cache", cache_.bytes()});
    uint64_t seen = level_bytes(seen_) + table_bytes(seen_tables_);
    for (const auto& r : seen_result_) seen += r.capacity() * sizeof(ChildRef);
    if (!seen_.empty()) out.push_back({who + ".symvox_seen", seen});
  }

 private:
  ChildRef brick_generic(uint64_t bits) {
    std::array<ChildRef, 8> kids{};
    uint8_t mask = 0;
    for (unsigned s = 0; s < 8; ++s) {
      const uint8_t byte = uint8_t(bits >> (8 * s));
      if (!byte) continue;
      mask |= uint8_t(1u << s);
      kids[s] = leaf(byte);
    }
    return finalize(L_ - 2, mask, kids);
  }

  ChildRef brick(uint64_t bits) {
    bool found;
    if (!merge_) return brick_generic(bits);
    if constexpr (!Sym) {
      const size_t slot = cache_.find(bits, &found);
      if (found) return {uint32_t(cache_.value(slot)), 0};
      const ChildRef n = brick_generic(bits);
      cache_.insert(slot, bits, n.id);
      return n;
    } else {
      if (matching_ == Matching::kSymvox) {
        // SymVox matches each distinct subtree once, so a brick's result is a function
        // of its raw bits: the cache is that memo.
        const size_t slot = cache_.find(bits, &found);
        if (found) return {uint32_t(cache_.value(slot)), uint8_t(cache_.value(slot) >> 32)};
        const ChildRef n = brick_generic(bits);
        cache_.insert(slot, bits, uint64_t(n.id) | uint64_t(n.tag) << 32);
        return n;
      }
      // Paper matching is not a geometric equivalence, so only exact matching may key
      // bricks by their canonical reflection.
      if (matching_ != Matching::kExact) return brick_generic(bits);
      unsigned tw;
      const uint64_t canon = canonical_brick(bits, &tw);
      const size_t slot = cache_.find(canon, &found);
      if (found) {
        // Cached: node id, and T_R with record R = T_R(canon); bits = tw(canon).
        const uint64_t v = cache_.value(slot);
        return {uint32_t(v), uint8_t((v >> 32) ^ tw)};
      }
      const ChildRef n = brick_generic(bits);  // bits = n.tag(R)
      cache_.insert(slot, canon, uint64_t(n.id) | uint64_t(n.tag ^ tw) << 32);
      return n;
    }
  }

  ChildRef leaf(uint8_t mask) {
    if (Sym && matching_ == Matching::kSymvox) return leaf_symvox(mask);
    uint8_t key = mask, tag = 0, stab = 1;
    if constexpr (Sym) {
      const auto& e = sym::kLeafTable.v[mask];
      key = e.canonical;
      tag = e.transform;
      stab = matching_ == Matching::kPaper ? sym::axis_generated(e.stabilizer) : e.stabilizer;
    }
    int32_t fresh = -1;
    int32_t& id = merge_ ? leaf_id_[key] : fresh;
    if (id < 0) {
      DagLevel& l = lv_[size_t(L_ - 1)];
      id = int32_t(l.size());
      l.first.push_back(uint32_t(l.words.size()));
      l.words.push_back(key);
      if (Sym) l.stabilizer.push_back(stab);
    }
    return {uint32_t(id), tag};
  }

  ChildRef finalize(int l, uint8_t mask, const std::array<ChildRef, 8>& kids) {
    std::array<uint32_t, 9> key{};
    size_t n = 1;
    if constexpr (!Sym) {
      key[0] = mask;
      for (unsigned s = 0; s < 8; ++s)
        if (mask >> s & 1u) key[n++] = kids[s].id;
      if (!merge_) return {append(lv_[size_t(l)], key.data(), n), 0};
      return {tables_[size_t(l)].intern(lv_[size_t(l)], key.data(), n, 1, false), 0};
    } else {
      if (matching_ == Matching::kSymvox) return finalize_symvox(l, mask, kids);
      const DagLevel& below = lv_[size_t(l + 1)];
      std::array<uint8_t, 8> stab{};
      for (unsigned s = 0; s < 8; ++s)
        if (mask >> s & 1u) stab[s] = below.stabilizer[kids[s].id];
      std::array<uint32_t, 9> cand{};
      unsigned best_t = 0;
      uint8_t ties = 0;
      for (unsigned t = 0; t < 8; ++t) {
        const uint8_t m = sym::reflect8(mask, t);
        uint32_t header = m;
        size_t k = 1;
        for (unsigned j = 0; j < 8; ++j) {
          if (!(m >> j & 1u)) continue;
          const ChildRef& c = kids[j ^ t];
          header |= uint32_t(sym::kReduceTag.v[stab[j ^ t]][c.tag ^ t]) << (8 + 3 * j);
          cand[k++] = c.id;
        }
        cand[0] = header;
        n = k;
        if (t == 0) {
          key = cand;
          ties = 1;
          continue;
        }
        // Any fixed total order works; compare ids first, then the header.
        int cmp = std::memcmp(cand.data() + 1, key.data() + 1, (n - 1) * sizeof(uint32_t));
        if (cmp == 0) cmp = cand[0] < key[0] ? -1 : cand[0] > key[0] ? 1 : 0;
        if (cmp < 0) {
          key = cand;
          best_t = t;
          ties = uint8_t(1u << t);
        } else if (cmp == 0) {
          ties |= uint8_t(1u << t);
        }
      }
      // The canonical record R = best_t(node); T maps the node onto R iff T ^ best_t
      // stabilises R, so the tie set shifted by best_t is R's stabiliser.
      uint8_t st = 0;
      for (unsigned t = 0; t < 8; ++t)
        if (ties >> t & 1u) st |= uint8_t(1u << (t ^ best_t));
      if (matching_ == Matching::kPaper) st = sym::axis_generated(st);
      return {tables_[size_t(l)].intern(lv_[size_t(l)], key.data(), n, st, true), uint8_t(best_t)};
    }
  }

  // SymVox (docs/symvox-matching.md). A leaf is stored as the first grid of its orbit
  // to arrive, not as a canonical form; its pointer's tag is the first transform, in
  // SymVox's test order, that maps the grid onto that representative. The orbit's
  // representative never changes, so no memo is needed here.
  ChildRef leaf_symvox(uint8_t mask) {
    for (unsigned t : sym::kSymvoxOrder)
      if (const int32_t id = leaf_id_[sym::reflect8(mask, t)]; id >= 0) return {uint32_t(id), uint8_t(t)};
    DagLevel& l = lv_[size_t(L_ - 1)];
    const uint32_t id = uint32_t(l.size());
    l.first.push_back(uint32_t(l.words.size()));
    l.words.push_back(mask);
    // Leaves have no child tags, so SymVox's single-axis test is exact for them.
    l.stabilizer.push_back(sym::axis_generated(sym::kLeafTable.v[mask].stabilizer));
    leaf_id_[mask] = int32_t(id);
    return {id, 0};
  }

  // An inner node under SymVox's rules. Its record is kept as it arrives (child tags as
  // the level below chose them), its invariance is a single-axis mirror that maps the
  // record onto itself bit for bit, and a mirrored candidate clears a tag bit only
  // where the child is flagged invariant in that axis; the representatives are never
  // normalised. The result depends on which nodes were seen before, so each distinct
  // subtree is matched once and remembered, as SymVox processes each SVDAG node once.
  ChildRef finalize_symvox(int l, uint8_t mask, const std::array<ChildRef, 8>& kids) {
    std::array<uint32_t, 9> raw{};
    raw[0] = mask;
    size_t n = 1;
    for (unsigned s = 0; s < 8; ++s)
      if (mask >> s & 1u) {
        raw[0] |= uint32_t(kids[s].tag) << (8 + 3 * s);
        raw[n++] = kids[s].id;
      }
    // Bricks are memoised by their bits in the brick cache.
    const bool memo = l != L_ - 2;
    uint32_t seen_id = 0;
    if (memo) {
      const size_t before = seen_[size_t(l)].size();
      seen_id = seen_tables_[size_t(l)].intern(seen_[size_t(l)], raw.data(), n, 1, false);
      if (seen_id < before) return seen_result_[size_t(l)][seen_id];
    }
    const ChildRef r = match_symvox(l, mask, kids, raw, n);
    if (memo) seen_result_[size_t(l)].push_back(r);
    return r;
  }

  ChildRef match_symvox(int l, uint8_t mask, const std::array<ChildRef, 8>& kids, const std::array<uint32_t, 9>& raw,
                        size_t n) {
    DagLevel& cur = lv_[size_t(l)];
    NodeTable& table = tables_[size_t(l)];
    if (const int64_t id = table.find(cur, raw.data(), n); id >= 0) return {uint32_t(id), 0};
    const DagLevel& below = lv_[size_t(l + 1)];
    std::array<uint8_t, 8> flags{};  // per slot: the axes its child is flagged invariant in
    for (unsigned s = 0; s < 8; ++s)
      if (mask >> s & 1u) flags[s] = sym::axis_bits(below.stabilizer[kids[s].id]);
    std::array<uint32_t, 9> cand{};
    for (unsigned t : sym::kSymvoxOrder) {
      if (t == 0) continue;
      const uint8_t m = sym::reflect8(mask, t);
      cand[0] = m;
      size_t k = 1;
      for (unsigned j = 0; j < 8; ++j) {
        if (!(m >> j & 1u)) continue;
        const ChildRef& c = kids[j ^ t];
        const unsigned tag = (c.tag ^ t) & ~(t & flags[j ^ t]);
        cand[0] |= tag << (8 + 3 * j);
        cand[k++] = c.id;
      }
      if (const int64_t id = table.find(cur, cand.data(), n); id >= 0) return {uint32_t(id), uint8_t(t)};
    }
    // A new representative. Its invariance bits compare the record with its own
    // single-axis mirror with every child tag flipped, without clearing any bit.
    unsigned inv = 0;
    for (unsigned a : {1u, 2u, 4u}) {
      if (sym::reflect8(mask, a) != mask) continue;
      bool same = true;
      for (unsigned s = 0; s < 8 && same; ++s)
        if (mask >> s & 1u) same = kids[s ^ a].id == kids[s].id && (kids[s ^ a].tag ^ a) == kids[s].tag;
      if (same) inv |= a;
    }
    return {table.intern(cur, raw.data(), n, sym::axes_subgroup(inv), true), 0};
  }

  static uint32_t append(DagLevel& level, const uint32_t* key, size_t n) {
    if (level.first.size() >= 0xFFFFFFFEu || level.words.size() + n > 0xFFFFFFFFu)
      throw LimitError("a tree level exceeds 2^32 nodes or words");
    level.first.push_back(uint32_t(level.words.size()));
    level.words.insert(level.words.end(), key, key + n);
    return uint32_t(level.first.size() - 1);
  }

  void insert(int l, uint64_t prefix, unsigned slot, ChildRef c) {
    OpenNode& o = open_[size_t(l)];
    if (open_count_[size_t(l)] && o.prefix != prefix) flush(l);
    if (!open_count_[size_t(l)]) {
      o.prefix = prefix;
      o.mask = 0;
    }
    o.mask |= uint8_t(1u << slot);
    o.kids[slot] = c;
    ++open_count_[size_t(l)];
  }

  void flush(int l) {
    OpenNode& o = open_[size_t(l)];
    const ChildRef n = finalize(l, o.mask, o.kids);
    const uint64_t p = o.prefix;
    open_count_[size_t(l)] = 0;
    if (l == 0)
      root_ = n;
    else
      insert(l - 1, p >> 3, unsigned(p & 7), n);
  }

  int L_;
  Matching matching_;
  bool merge_;
  std::vector<DagLevel> lv_;
  std::vector<NodeTable> tables_;
  std::vector<OpenNode> open_;
  std::vector<uint32_t> open_count_;
  std::array<int32_t, 256> leaf_id_{};
  BrickCache cache_;
  // SymVox matching only: per level, every distinct record seen and its match.
  std::vector<DagLevel> seen_;
  std::vector<NodeTable> seen_tables_;
  std::vector<std::vector<ChildRef>> seen_result_;
  ChildRef root_;
};

class Reducer::SvoCounter {
 public:
  SvoCounter(int levels, bool keep_bytes, const SpillOptions& spill)
      : L_(levels), keep_(keep_bytes), counts_(size_t(levels), 0), bytes_(levels, spill), mask_(size_t(levels), 0) {}

  void consume(std::span<const Brick> bricks) {
    for (const Brick& b : bricks) {
      voxels_ += uint64_t(std::popcount(b.bits));
      uint8_t bmask = 0;
      for (unsigned s = 0; s < 8; ++s) {
        const uint8_t byte = uint8_t(b.bits >> (8 * s));
        if (!byte) continue;
        bmask |= uint8_t(1u << s);
        ++counts_[size_t(L_ - 1)];
        if (keep_) bytes_.push(L_ - 1, byte);
      }
      ++counts_[size_t(L_ - 2)];
      if (keep_) bytes_.push(L_ - 2, bmask);
      // Only the levels whose prefix changed since the previous brick open a node.
      const uint64_t changed = started_ ? b.code ^ prev_code_ : ~uint64_t(0);
      for (int l = L_ - 3; l >= 0; --l) {
        const int shift = 3 * (L_ - 2 - l);
        const unsigned slot = unsigned(b.code >> (shift - 3) & 7);
        if (shift < 64 && (changed >> shift) == 0) {
          mask_[size_t(l)] |= uint8_t(1u << slot);
          // Same prefix here means the same prefix at every level above as well.
          break;
        }
        if (started_ && keep_) bytes_.push(l, mask_[size_t(l)]);
        mask_[size_t(l)] = uint8_t(1u << slot);
        ++counts_[size_t(l)];
      }
      prev_code_ = b.code;
      started_ = true;
    }
  }

  void finish() {
    if (started_ && keep_)
      for (int l = L_ - 3; l >= 0; --l) bytes_.push(l, mask_[size_t(l)]);
  }

  int L_;
  bool keep_;
  bool started_ = false;
  uint64_t prev_code_ = 0;
  uint64_t voxels_ = 0;
  std::vector<uint64_t> counts_;
  LevelSpill bytes_;
  std::vector<uint8_t> mask_;
};

Reducer::Reducer(const ReduceOptions& opt) : opt_(opt) {
  if (opt.levels < kMinLevels || opt.levels > kMaxLevels) throw UsageError("reducer: levels out of range");
  if (opt.sym_matching == Matching::kIdentity && opt.symmetric)
    throw UsageError("reducer: symmetric graph needs exact, paper or symvox matching");
  if (opt.plain) plain_ = std::make_unique<Builder<false>>(opt.levels, Matching::kIdentity);
  if (opt.symmetric) sym_ = std::make_unique<Builder<true>>(opt.levels, opt.sym_matching);
  if (opt.tree) tree_ = std::make_unique<Builder<false>>(opt.levels, Matching::kIdentity, false);
  svo_ = std::make_unique<SvoCounter>(opt.levels, opt.svo_stream, opt.svo_spill);
  if (opt.threads >= 2 && (sym_ || tree_))
    worker_ = std::make_unique<BrickWorker>([this](std::span<const Brick> b) {
      if (sym_) sym_->consume(b);
      if (tree_) tree_->consume(b);
    });
}

Reducer::~Reducer() = default;

void Reducer::consume(std::span<const Brick> bricks) {
  if (bricks.empty()) return;
  const int shift = 3 * (opt_.levels - 2);
  for (const Brick& b : bricks) {
    if ((any_ && b.code <= last_code_) || b.bits == 0 || (shift < 63 && (b.code >> shift) != 0))
      throw UsageError("reducer: bricks must be non-empty, inside the grid and strictly increasing");
    last_code_ = b.code;
    any_ = true;
  }
  if (worker_) worker_->push(bricks);
  svo_->consume(bricks);
  if (plain_) plain_->consume(bricks);
  if (worker_) return;
  if (sym_) sym_->consume(bricks);
  if (tree_) tree_->consume(bricks);
}

std::vector<std::pair<std::string, uint64_t>> Reducer::memory_use() const {
  std::vector<std::pair<std::string, uint64_t>> out;
  if (worker_) worker_->drain();  // its builders are not to be read while it runs
  if (plain_) plain_->add_memory_use("plain", out);
  if (sym_) sym_->add_memory_use("sym", out);
  if (tree_) tree_->add_memory_use("tree", out);
  return out;
}

template <bool Sym>
Dag<Sym> Reducer::take(Builder<Sym>& b, Matching m) {
  b.finish();
  Dag<Sym> d;
  d.levels_ = std::move(b.levels());
  // Growth by doubling leaves up to half of each level's vectors unused; the graph lives
  // on through every encoder, so give that back (one level at a time).
  for (DagLevel& lv : d.levels_) {
    lv.words.shrink_to_fit();
    lv.first.shrink_to_fit();
    lv.stabilizer.shrink_to_fit();
  }
  d.root_ = b.root();
  d.matching_ = m;
  return d;
}

Reducer::Result Reducer::finish() {
  if (worker_) worker_cpu_s_ = worker_->finish();  // joined; kept so threaded() still says so
  if (!any_) throw InputError("the scene produced no voxels");
  Result r;
  svo_->finish();
  r.svo.nodes_per_level = svo_->counts_;
  r.svo.voxels = svo_->voxels_;
  if (opt_.svo_stream) {
    SvoStream s;
    s.levels_ = std::make_shared<const ByteLevels>(std::move(svo_->bytes_).finish());
    r.svo_stream = std::move(s);
  }
  // Each builder's hash tables go as soon as its graph is taken: at 256K^3 they are
  // gigabytes that the encoders no longer need.
  if (plain_) r.plain = take(*plain_, Matching::kIdentity);
  plain_.reset();
  if (tree_) r.tree = take(*tree_, Matching::kIdentity);
  tree_.reset();
  if (sym_) r.sym = take(*sym_, opt_.sym_matching);
  sym_.reset();
  return r;
}

}  // namespace ssv
