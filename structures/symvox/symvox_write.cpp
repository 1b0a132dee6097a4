// Writing our graphs in the SSVDAG authors' layouts (symvox_format.h). Their files have
// no root pointer, so a root stored canonical under a reflection (our SymDag may hold
// one) is written reflected back: the node their traversal starts from is the scene.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <numeric>

#include "builders/reduce/reduce.h"
#include "builders/reduce/symmetry.h"
#include "common/atomic_file.h"
#include "common/errors.h"
#include "structures/decode.h"
#include "structures/symvox/symvox_format.h"

namespace ssv {
namespace {

class Out {
 public:
  std::vector<uint8_t> bytes;
  void u16(uint16_t v) {
    bytes.push_back(uint8_t(v));
    bytes.push_back(uint8_t(v >> 8));
  }
  void u32(uint32_t v) {
    u16(uint16_t(v));
    u16(uint16_t(v >> 16));
  }
  void u64(uint64_t v) {
    u32(uint32_t(v));
    u32(uint32_t(v >> 32));
  }
  void f32(float v) { u32(std::bit_cast<uint32_t>(v)); }
  void header(const SymvoxHeader& h) {
    for (float v : h.bbox_min) f32(v);
    for (float v : h.bbox_max) f32(v);
    f32(h.root_side);
    u32(h.levels);
    u32(h.nodes);
  }
};

uint32_t fit32(uint64_t v, const std::string& what) {
  if (v > 0xFFFFFFFFull) throw LimitError(what + " (" + std::to_string(v) + ") does not fit the 32-bit field of their format");
  return uint32_t(v);
}

// One node as written: its children in our slot order as the file's frame sees them.
struct View {
  uint8_t mask = 0;  // our slot order
  uint32_t child[8] = {};
  uint8_t tag[8] = {};
};

// Node `id` of level l; the root is shown under its pointer's reflection r (slot t moves
// to t ^ r and every child's reflection composes with r).
View view(const DagLevel& lv, uint32_t id, unsigned r) {
  View v;
  const uint8_t mask = lv.mask(id);
  const auto kids = lv.children(id);
  size_t k = 0;
  for (unsigned t = 0; t < 8; ++t) {
    if (!(mask >> t & 1u)) continue;
    const unsigned s = t ^ r;
    v.mask |= uint8_t(1u << s);
    v.child[s] = kids[k++];
    v.tag[s] = uint8_t(lv.tag(id, t) ^ r);
  }
  return v;
}

GridSpec checked_grid(const DagCommon& dag, const GridSpec& grid, int min_levels, const char* fmt) {
  if (dag.levels() != grid.levels) throw UsageError("graph and grid disagree on the level count");
  const SymvoxHeader h = SymvoxHeader::for_grid(grid, 0);
  bool finite = std::isfinite(h.root_side) && h.root_side > 0;
  for (size_t a = 0; a < 3; ++a) finite = finite && std::isfinite(h.bbox_min[a]) && std::isfinite(h.bbox_max[a]);
  if (!finite) throw LimitError("the root cube does not fit their float32 header fields");
  if (dag.levels() < min_levels)
    throw LimitError(std::string(".") + fmt + " needs at least " + std::to_string(min_levels) + " levels, the structure has " +
                     std::to_string(dag.levels()));
  return grid;
}

// .svdag / .ussvdag: every node a header word and absolute word pointers, slot 7 first;
// the 2^3 grids of level L-1 one word each.
std::vector<uint8_t> word_layout(const DagCommon& dag, const GridSpec& grid, bool sym) {
  checked_grid(dag, grid, kMinLevels, sym ? "ussvdag" : "svdag");
  const int L = dag.levels();
  std::vector<std::vector<uint32_t>> at(static_cast<size_t>(L));
  uint64_t words = 0, first_leaf = 0;
  for (int l = 0; l < L; ++l) {
    const DagLevel& lv = dag.level(l);
    if (l == L - 1) first_leaf = words;
    at[size_t(l)].resize(lv.size());
    for (uint32_t id = 0; id < lv.size(); ++id) {
      at[size_t(l)][id] = uint32_t(std::min<uint64_t>(words, 0xFFFFFFFFull));
      words += l < L - 1 ? 1 + uint64_t(std::popcount(lv.mask(id))) : 1;
    }
  }
  fit32(words, "the node word count");
  Out o;
  o.bytes.reserve(size_t(44 + 4 * words));
  // Their toDAG counts the root, their toSDAG does not.
  o.header(SymvoxHeader::for_grid(grid, fit32(dag.node_count() - (sym ? 1 : 0), "the node count")));
  o.u32(uint32_t(first_leaf));
  o.u32(uint32_t(words));
  for (int l = 0; l < L; ++l) {
    const DagLevel& lv = dag.level(l);
    for (uint32_t id = 0; id < lv.size(); ++id) {
      if (l == L - 1) {
        o.u32(symvox_mask(lv.mask(id)));
        continue;
      }
      const View v = view(lv, id, l == 0 ? dag.root().tag : 0u);
      uint32_t h = symvox_mask(v.mask);
      for (unsigned s = 0; s < 8; ++s) {
        if (!(v.mask >> s & 1u)) continue;
        const unsigned c = symvox_slot(s);
        for (unsigned a = 0; a < 3; ++a)
          if (v.tag[s] >> a & 1u) h |= 1u << (8 + 8 * a + c);
      }
      o.u32(h);
      for (int c = 7; c >= 0; --c) {
        const unsigned s = symvox_slot(unsigned(c));
        if (v.mask >> s & 1u) o.u32(at[size_t(l) + 1][v.child[s]]);
      }
    }
  }
  return std::move(o.bytes);
}

// Nodes of a level, most referenced first as their encoder orders them (ties by id, so
// the output is deterministic where their unstable sort is not).
std::vector<uint32_t> by_refs(const DagLevel& lv) {
  std::vector<uint32_t> order(lv.size());
  std::iota(order.begin(), order.end(), 0u);
  if (lv.refs.size() == lv.size())
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return lv.refs[a] > lv.refs[b]; });
  return order;
}

}  // namespace

std::vector<uint8_t> symvox_svdag_bytes(const PlainDag& dag, const GridSpec& grid) { return word_layout(dag, grid, false); }

std::vector<uint8_t> symvox_ussvdag_bytes(const SymDag& dag, const GridSpec& grid) { return word_layout(dag, grid, true); }

std::vector<uint8_t> symvox_ssvdag_bytes(const SymDag& dag, const GridSpec& grid) {
  checked_grid(dag, grid, 3, "ssvdag");
  const int L = dag.levels(), K = L - 2;
  constexpr uint32_t kMaxAddress = 1u << 30;
  // Leaves (level L-2): each a 4^3 brick as stored, in their bit order.
  const DagLevel& leaf_level = dag.level(L - 2);
  fit32(uint64_t(leaf_level.size()) * 8, "the leaf byte count");
  std::vector<uint32_t> address(leaf_level.size());
  const std::vector<uint32_t> leaf_order = by_refs(leaf_level);
  for (uint32_t i = 0; i < leaf_order.size(); ++i) address[leaf_order[i]] = i;
  // Inner levels bottom-up, so each node knows its children's addresses.
  std::vector<std::vector<uint16_t>> levels(static_cast<size_t>(K));
  for (int l = K - 1; l >= 0; --l) {
    const DagLevel& lv = dag.level(l);
    std::vector<uint32_t> here(lv.size());
    std::vector<uint16_t>& data = levels[size_t(l)];
    for (uint32_t id : by_refs(lv)) {
      here[id] = uint32_t(std::min<size_t>(data.size(), 0xFFFFFFFFu));
      const View v = view(lv, id, l == 0 ? dag.root().tag : 0u);
      const size_t head = data.size();
      data.push_back(0);
      uint16_t h = 0;
      for (int c = 7; c >= 0; --c) {
        const unsigned s = symvox_slot(unsigned(c));
        if (!(v.mask >> s & 1u)) continue;
        const uint32_t a = address[v.child[s]];
        if (a >= kMaxAddress)
          throw LimitError("level " + std::to_string(l + 1) + " address " + std::to_string(a) + " exceeds the 2^30 of their pointers");
        const uint16_t mirror = uint16_t(v.tag[s] << 13);  // mirror x, y, z at bits 13, 14, 15
        if (a < (1u << 13)) {
          h |= uint16_t(1u << (2 * c));
          data.push_back(uint16_t(a | mirror));
        } else {
          h |= uint16_t((a >> 29 & 1u ? 3u : 2u) << (2 * c));
          data.push_back(uint16_t((a >> 16 & 0x1FFFu) | mirror));
          data.push_back(uint16_t(a & 0xFFFFu));
        }
      }
      data[head] = h;
    }
    address = std::move(here);
  }
  uint64_t inner = 0;
  std::vector<uint32_t> offsets;
  for (const auto& d : levels) {
    offsets.push_back(fit32(inner, "a level offset"));
    inner += d.size();
  }
  fit32(inner, "the inner half-word count");
  Out o;
  o.bytes.reserve(size_t(36 + 4 + 2 * inner + 4 + 8 * leaf_level.size() + 4 + 4 * offsets.size()));
  o.header(SymvoxHeader::for_grid(grid, fit32(dag.node_count() - 1, "the node count")));
  o.u32(uint32_t(inner));
  for (const auto& d : levels)
    for (uint16_t w : d) o.u16(w);
  o.u32(uint32_t(leaf_level.size() * 8));
  for (uint32_t id : leaf_order) o.u64(symvox_leaf_from_brick(dag.brick_bits(id)));
  o.u32(uint32_t(offsets.size()));
  for (uint32_t v : offsets) o.u32(v);
  return std::move(o.bytes);
}

uint64_t export_symvox(const Structure& s, const std::filesystem::path& path, SymvoxFormat to, Matching matching) {
  const StructureInfo& info = s.info();
  if (to == SymvoxFormat::kSsvdag && info.levels < 3)
    throw LimitError(".ssvdag needs at least 3 levels, the structure has " + std::to_string(info.levels));
  const bool plain = to == SymvoxFormat::kSvdag;
  if (!plain && matching == Matching::kIdentity) throw UsageError("a reflective matching is needed for ." + std::string(symvox_name(to)));
  ReduceOptions opt;
  opt.levels = info.levels;
  opt.plain = plain;
  opt.symmetric = !plain;
  opt.sym_matching = plain ? Matching::kExact : matching;
  opt.svo_stream = false;
  opt.tree = false;
  Reducer red(opt);
  decode_bricks(s, [&](std::span<const Brick> b) { red.consume(b); });
  const Reducer::Result r = red.finish();
  GridSpec grid = info.grid;
  grid.levels = info.levels;
  std::vector<uint8_t> bytes;
  switch (to) {
    case SymvoxFormat::kSvdag: bytes = symvox_svdag_bytes(*r.plain, grid); break;
    case SymvoxFormat::kUssvdag: bytes = symvox_ussvdag_bytes(*r.sym, grid); break;
    case SymvoxFormat::kSsvdag: bytes = symvox_ssvdag_bytes(*r.sym, grid); break;
  }
  write_file_atomic(path, std::span<const char>(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
  // The header is not node data: 44 bytes before the words, 36 plus three counts around
  // the compact arrays.
  return to == SymvoxFormat::kSsvdag ? bytes.size() - 48 : bytes.size() - 44;
}

}  // namespace ssv
