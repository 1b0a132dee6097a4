#include "structures/decode.h"

#include <bit>
#include <string>
#include <vector>

#include "builders/reduce/symmetry.h"
#include "common/errors.h"
#include "structures/format_traits.h"
#include "structures/svo/svo_layout.h"

namespace ssv {
namespace {

[[noreturn]] void bad(const Structure& s, const std::string& what) {
  throw FormatError(std::string(format_name(s.info().format)) + " structure: " + what);
}

class BrickBatcher {
 public:
  explicit BrickBatcher(const BrickSink& sink) : sink_(sink) { buf_.reserve(4096); }
  void emit(uint64_t code, uint64_t bits) {
    buf_.push_back({code, bits});
    if (buf_.size() == buf_.capacity()) flush();
  }
  void flush() {
    if (!buf_.empty()) sink_(buf_);
    buf_.clear();
  }

 private:
  const BrickSink& sink_;
  std::vector<Brick> buf_;
};

// Depth-first walk in Morton order. The state is the composed reflection of the path:
// actual slot a of a node is its stored slot a ^ state, and entering a child XORs the
// pointer's tag into the state.
template <class F>
void decode_dag(const Structure& s, const BrickSink& sink) {
  const ssv_buf_t b{s.words().data()};
  const int leaf = s.info().levels - 2;
  BrickBatcher out(sink);
  if (leaf == 0) {
    out.emit(0, sym::reflect64(F::leaf64(b, F::root(b)), F::root_tag(b)));
    out.flush();
    return;
  }
  struct Frame {
    ssv_uint node, mask;
    unsigned state, next;
    uint64_t prefix;
  };
  std::vector<Frame> stack;
  stack.reserve(size_t(leaf));
  const ssv_uint root = F::root(b);
  stack.push_back({root, F::child_mask(b, 0, root), F::root_tag(b), 0, 0});
  while (!stack.empty()) {
    Frame& f = stack.back();
    const ssv_uint level = ssv_uint(stack.size() - 1);
    if (f.next == 8) {
      stack.pop_back();
      continue;
    }
    const unsigned a = f.next++;
    const unsigned slot = a ^ f.state;
    if (!(f.mask >> slot & 1u)) continue;
    ssv_uint tag = 0;
    const ssv_uint child = F::child(b, level, f.node, slot, tag);
    const unsigned state = f.state ^ tag;
    const uint64_t prefix = f.prefix << 3 | a;
    if (int(level) + 1 == leaf)
      out.emit(prefix, sym::reflect64(F::leaf64(b, child), state));
    else
      stack.push_back({child, F::child_mask(b, level + 1, child), state, 0, prefix});
  }
  out.flush();
}

void decode_svo(const Structure& s, const BrickSink& sink) {
  const ssv_buf_t b{s.words().data()};
  const int L = s.info().levels;
  std::vector<uint64_t> cursor(size_t(L), 0);
  for (int l = 1; l < L; ++l) cursor[size_t(l)] = cursor[size_t(l - 1)] + svo_level_bytes(b, ssv_uint(l - 1));
  BrickBatcher out(sink);
  struct Frame {
    unsigned mask, next;
    uint64_t prefix;
  };
  std::vector<Frame> stack;
  auto open = [&](int l, uint64_t prefix) {
    if (l == L - 2) {
      const unsigned m = svo_byte(b, ssv_uint(cursor[size_t(l)]++));
      uint64_t bits = 0;
      for (unsigned i = 0; i < 8; ++i)
        if (m >> i & 1u) bits |= uint64_t(svo_byte(b, ssv_uint(cursor[size_t(L - 1)]++))) << (8 * i);
      out.emit(prefix, bits);
    } else {
      stack.push_back({svo_byte(b, ssv_uint(cursor[size_t(l)]++)), 0, prefix});
    }
  };
  open(0, 0);
  while (!stack.empty()) {
    Frame& f = stack.back();
    if (f.next == 8) {
      stack.pop_back();
      continue;
    }
    const unsigned a = f.next++;
    if (f.mask >> a & 1u) open(int(stack.size()), f.prefix << 3 | a);
  }
  out.flush();
}

void validate_svo(const Structure& s) {
  const auto w = s.words();
  const StructureInfo& info = s.info();
  const uint64_t L = uint64_t(info.levels);
  if (w.size() < 1 + L || w[0] != L) bad(s, "level count does not match the header");
  if (info.nodes_per_level.size() != L) bad(s, "node counts per level missing");
  const ssv_buf_t b{w.data()};
  uint64_t total = 0;
  for (uint64_t l = 0; l < L; ++l) {
    if (w[1 + l] != info.nodes_per_level[l]) bad(s, "level " + std::to_string(l) + " byte count differs from its node count");
    total += w[1 + l];
  }
  if (w[1] != 1) bad(s, "level 0 must hold exactly the root");
  if (1 + L + (total + 3) / 4 != w.size()) bad(s, "byte streams do not fill the buffer exactly");
  uint64_t j = 0;
  for (uint64_t l = 0; l < L; ++l) {
    uint64_t children = 0;
    for (uint64_t i = 0; i < w[1 + l]; ++i, ++j) {
      const unsigned m = svo_byte(b, ssv_uint(j));
      if (m == 0) bad(s, "empty node at level " + std::to_string(l));
      children += unsigned(std::popcount(m));
    }
    if (l + 1 < L && children != w[2 + l])
      bad(s, "level " + std::to_string(l) + " has " + std::to_string(children) + " children but level " +
                 std::to_string(l + 1) + " has " + std::to_string(w[2 + l]) + " nodes");
    if (l + 1 == L && children != info.voxels) bad(s, "voxel count differs from the header");
  }
}

// Walks every reachable node once; checks extents and pointers before any read past them.
void validate_svdag(const Structure& s, bool tagged) {
  const auto w = s.words();
  const StructureInfo& info = s.info();
  const int leaf = info.levels - 2;
  const uint64_t wc = w.size();
  if (wc < SVDAG_ROOT_WORD + 2) bad(s, "buffer too small");
  if (w[1] > (tagged ? 7u : 0u)) bad(s, "bad root tag");
  std::vector<uint8_t> seen(wc, 0);  // level + 1 at which a node was validated
  std::vector<uint64_t> count(size_t(leaf + 1), 0);
  std::vector<std::pair<uint64_t, int>> todo{{SVDAG_ROOT_WORD, 0}};
  while (!todo.empty()) {
    auto [node, l] = todo.back();
    todo.pop_back();
    if (node < SVDAG_ROOT_WORD || node >= wc) bad(s, "pointer " + std::to_string(node) + " outside the buffer");
    if (seen[node]) {
      if (seen[node] != l + 1) bad(s, "node at word " + std::to_string(node) + " reached at two levels");
      continue;
    }
    seen[node] = uint8_t(l + 1);
    ++count[size_t(l)];
    if (l == leaf) {
      if (node + 2 > wc) bad(s, "leaf at word " + std::to_string(node) + " runs past the buffer");
      if (w[node] == 0 && w[node + 1] == 0) bad(s, "empty leaf at word " + std::to_string(node));
      continue;
    }
    const uint32_t h = w[node];
    const unsigned mask = h & 0xFFu;
    if (!mask) bad(s, "empty node at word " + std::to_string(node));
    if (!tagged && (h >> 8)) bad(s, "non-zero header padding at word " + std::to_string(node));
    const uint64_t k = unsigned(std::popcount(mask));
    if (node + 1 + k > wc) bad(s, "node at word " + std::to_string(node) + " runs past the buffer");
    for (uint64_t i = 1; i <= k; ++i) todo.push_back({w[node + i], l + 1});
  }
  for (int l = 0; l <= leaf; ++l)
    if (count[size_t(l)] != info.nodes_per_level[size_t(l)])
      bad(s, "level " + std::to_string(l) + " holds " + std::to_string(count[size_t(l)]) + " nodes, header says " +
                 std::to_string(info.nodes_per_level[size_t(l)]));
}

void validate_compact(const Structure& s, bool tagged) {
  const auto w = s.words();
  const StructureInfo& info = s.info();
  const int n = info.levels - 1, leaf = n - 1;
  const ssv_buf_t b{w.data()};
  if (w.size() < 2 + uint64_t(n) || w[0] != uint32_t(n)) bad(s, "level index does not match the header");
  if (w[1] > (tagged ? 7u : 0u)) bad(s, "bad root tag");
  const uint64_t halves = 2 * uint64_t(w.size());
  std::vector<uint64_t> start(size_t(n) + 1);
  for (int l = 0; l < n; ++l) start[size_t(l)] = w[2 + size_t(l)];
  start[size_t(n)] = halves;
  const uint64_t first = 2 * (2 + uint64_t(n));
  if (start[0] != (leaf == 0 ? (first + 3) & ~uint64_t(3) : first)) bad(s, "level 0 does not follow the index");
  for (int l = 0; l < n; ++l)
    if (start[size_t(l)] > start[size_t(l) + 1]) bad(s, "level starts out of order or outside the buffer");
  if (start[size_t(leaf)] % 4) bad(s, "leaf level not 8-byte aligned");
  std::vector<uint8_t> seen(halves, 0);
  std::vector<uint64_t> count(size_t(n), 0);
  std::vector<std::pair<uint64_t, int>> todo{{start[0], 0}};
  while (!todo.empty()) {
    auto [node, l] = todo.back();
    todo.pop_back();
    const uint64_t lo = start[size_t(l)], hi = start[size_t(l) + 1];
    if (node < lo || node >= hi) bad(s, "pointer to half-word " + std::to_string(node) + " outside level " + std::to_string(l));
    if (seen[node]) continue;
    seen[node] = 1;
    ++count[size_t(l)];
    if (l == leaf) {
      if ((node - lo) % 4 || node + 4 > hi) bad(s, "misplaced leaf at half-word " + std::to_string(node));
      if (w[node / 2] == 0 && w[node / 2 + 1] == 0) bad(s, "empty leaf at half-word " + std::to_string(node));
      continue;
    }
    const ssv_uint h = ssv_read16(b, ssv_uint(node));
    if (!h) bad(s, "empty node at half-word " + std::to_string(node));
    if (node + ssvdag_node_halves(h) > hi) bad(s, "node at half-word " + std::to_string(node) + " runs past its level");
    const ssv_uint mask = ssvdag_child_mask(b, ssv_uint(l), ssv_uint(node));
    for (ssv_uint slot = 0; slot < 8; ++slot) {
      if (!(mask >> slot & 1u)) continue;
      ssv_uint tag = 0;
      // The pointer lies inside the checked node extent; the level start it adds is
      // from the checked index, so the target is computed without reading further.
      const uint64_t child = ssvdag_child(b, ssv_uint(l), ssv_uint(node), slot, tag);
      if (!tagged && tag) bad(s, "non-zero tag at half-word " + std::to_string(node));
      todo.push_back({child, l + 1});
    }
  }
  for (int l = 0; l < n; ++l)
    if (count[size_t(l)] != info.nodes_per_level[size_t(l)])
      bad(s, "level " + std::to_string(l) + " holds " + std::to_string(count[size_t(l)]) + " nodes, header says " +
                 std::to_string(info.nodes_per_level[size_t(l)]));
}

}  // namespace

void validate_structure(const Structure& s) {
  const StructureInfo& info = s.info();
  if (info.levels < kMinLevels || info.levels > kMaxLevels) bad(s, "levels out of range");
  if (info.nodes_per_level.size() != size_t(info.levels)) bad(s, "node counts per level missing");
  switch (info.format) {
    case Format::kSvo: return validate_svo(s);
    case Format::kSvdag:
    case Format::kPointerSvo: return validate_svdag(s, false);
    case Format::kUssvdag: return validate_svdag(s, true);
    case Format::kEsvdag: return validate_compact(s, false);
    case Format::kSsvdag: return validate_compact(s, true);
  }
  bad(s, "unknown format");
}

void decode_bricks(const Structure& s, const BrickSink& sink) {
  switch (s.info().format) {
    case Format::kSvo: return decode_svo(s, sink);
    case Format::kSvdag:
    case Format::kPointerSvo: return decode_dag<SvdagFormat>(s, sink);
    case Format::kUssvdag: return decode_dag<UssvdagFormat>(s, sink);
    case Format::kEsvdag: return decode_dag<EsvdagFormat>(s, sink);
    case Format::kSsvdag: return decode_dag<SsvdagFormat>(s, sink);
  }
}

}  // namespace ssv
