// Reading the SSVDAG authors' files (layout in symvox_format.h, sources in
// docs/symvox-formats.md). Every count is checked against the bytes present before
// anything is allocated, and every pointer against its level, so a damaged file is a
// FormatError and never a crash; after parse_symvox passes, decoding cannot go wrong.
#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>

#include "builders/reduce/reduce.h"
#include "builders/reduce/symmetry.h"
#include "common/atomic_file.h"
#include "common/errors.h"
#include "structures/encode_all.h"
#include "structures/symvox/symvox_format.h"

namespace ssv {

const char* symvox_name(SymvoxFormat f) {
  switch (f) {
    case SymvoxFormat::kSvdag: return "svdag";
    case SymvoxFormat::kUssvdag: return "ussvdag";
    case SymvoxFormat::kSsvdag: return "ssvdag";
  }
  return "?";
}

std::optional<SymvoxFormat> parse_symvox_format(const std::string& name) {
  for (SymvoxFormat f : {SymvoxFormat::kSvdag, SymvoxFormat::kUssvdag, SymvoxFormat::kSsvdag})
    if (name == symvox_name(f)) return f;
  return std::nullopt;
}

std::optional<SymvoxFormat> symvox_format_for_path(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  if (ext.empty()) return std::nullopt;
  ext.erase(0, 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return parse_symvox_format(ext);
}

Format symvox_native_format(SymvoxFormat f) {
  switch (f) {
    case SymvoxFormat::kSvdag: return Format::kSvdag;
    case SymvoxFormat::kUssvdag: return Format::kUssvdag;
    case SymvoxFormat::kSsvdag: return Format::kSsvdag;
  }
  return Format::kSvdag;
}

GridSpec SymvoxHeader::grid() const {
  GridSpec g;
  g.levels = int(levels);
  // Their traversal starts at the bbox centre with half side root_side / 2.
  for (int a = 0; a < 3; ++a)
    g.origin[size_t(a)] = (double(bbox_min[size_t(a)]) + double(bbox_max[size_t(a)])) / 2 - double(root_side) / 2;
  g.size = root_side;
  return g;
}

SymvoxHeader SymvoxHeader::for_grid(const GridSpec& g, uint32_t nodes) {
  SymvoxHeader h;
  for (size_t a = 0; a < 3; ++a) {
    h.bbox_min[a] = float(g.origin[a]);
    h.bbox_max[a] = float(g.origin[a] + g.size);
  }
  h.root_side = float(g.size);
  h.levels = uint32_t(g.levels);
  h.nodes = nodes;
  return h;
}

std::vector<uint64_t> SymvoxGraph::nodes_per_level() const {
  std::vector<uint64_t> out;
  for (const DagLevel& l : inner) out.push_back(l.size());
  out.push_back(format == SymvoxFormat::kSsvdag ? bricks.size() : grids.size());
  return out;
}

namespace {

// Voxel v of a 2^3 grid (x | y<<1 | z<<2) at bit 16x + 4y + z of their leaf word, and
// the grid in slot s of a brick shifted by 32x + 8y + 2z: together bit 16X + 4Y + Z for
// the brick coordinates X = 2x_s + x_v (and so on).
constexpr unsigned kVoxelBit[8] = {0, 16, 4, 20, 1, 17, 5, 21};
constexpr unsigned kGridShift[8] = {0, 32, 8, 40, 2, 34, 10, 42};

struct SpreadTable {
  uint64_t v[256]{};
  constexpr SpreadTable() {
    for (unsigned m = 0; m < 256; ++m)
      for (unsigned b = 0; b < 8; ++b)
        if (m >> b & 1u) v[m] |= uint64_t(1) << kVoxelBit[b];
  }
};
constexpr SpreadTable kSpread{};

}  // namespace

uint64_t symvox_leaf_from_brick(uint64_t bits) {
  uint64_t out = 0;
  for (unsigned s = 0; s < 8; ++s) out |= kSpread.v[bits >> (8 * s) & 0xFFu] << kGridShift[s];
  return out;
}

uint64_t brick_from_symvox_leaf(uint64_t leaf) {
  uint64_t out = 0;
  for (unsigned s = 0; s < 8; ++s)
    for (unsigned b = 0; b < 8; ++b)
      if (leaf >> (kGridShift[s] + kVoxelBit[b]) & 1u) out |= uint64_t(1) << (8 * s + b);
  return out;
}

namespace {

class Bytes {
 public:
  Bytes(std::span<const uint8_t> b, const std::string& name) : b_(b), name_(name) {}
  [[noreturn]] void fail(const std::string& what) const { throw FormatError(name_ + ": " + what); }
  size_t size() const { return b_.size(); }
  uint16_t u16(size_t at) const { return uint16_t(b_[at] | b_[at + 1] << 8); }
  uint32_t u32(size_t at) const { return uint32_t(u16(at)) | uint32_t(u16(at + 2)) << 16; }
  uint64_t u64(size_t at) const { return uint64_t(u32(at)) | uint64_t(u32(at + 4)) << 32; }
  float f32(size_t at) const { return std::bit_cast<float>(u32(at)); }

 private:
  std::span<const uint8_t> b_;
  const std::string& name_;
};

std::string num(uint64_t v) { return std::to_string(v); }

// The fields every format starts with (36 bytes).
SymvoxHeader read_header(const Bytes& in, SymvoxFormat f) {
  SymvoxHeader h;
  for (size_t a = 0; a < 3; ++a) {
    h.bbox_min[a] = in.f32(4 * a);
    h.bbox_max[a] = in.f32(12 + 4 * a);
  }
  h.root_side = in.f32(24);
  h.levels = in.u32(28);
  h.nodes = in.u32(32);
  float extent = 0, reach = 0;
  for (size_t a = 0; a < 3; ++a) {
    if (!std::isfinite(h.bbox_min[a]) || !std::isfinite(h.bbox_max[a])) in.fail("bounding box is not finite");
    if (h.bbox_min[a] > h.bbox_max[a]) in.fail("bounding box minimum exceeds its maximum on axis " + num(a));
    extent = std::max(extent, h.bbox_max[a] - h.bbox_min[a]);
    reach = std::max({reach, std::abs(h.bbox_min[a]), std::abs(h.bbox_max[a])});
  }
  if (!std::isfinite(h.root_side) || !(h.root_side > 0)) in.fail("root side is not a positive number");
  // Their builder sets the root side to the largest extent of the same float box; a box
  // far from the origin loses a few units in the last place of its coordinates.
  const double slack = 4.0 * (double(std::nextafter(reach, INFINITY)) - double(reach)) + 1e-6 * double(h.root_side);
  if (double(extent) > double(h.root_side) + slack) in.fail("bounding box is larger than the root cube");
  const uint32_t min_levels = f == SymvoxFormat::kSsvdag ? 3u : 1u;
  if (h.levels < min_levels || h.levels > 31)
    in.fail("levels " + num(h.levels) + " out of range (" + num(min_levels) + "..31 for ." + symvox_name(f) + ")");
  if (h.levels < uint32_t(kMinLevels) || h.levels > uint32_t(kMaxLevels))
    throw LimitError("levels " + num(h.levels) + " are outside the " + num(kMinLevels) + ".." + num(kMaxLevels) +
                     " this build supports");
  return h;
}

// .svdag and .ussvdag: one array of 32-bit words, pointers as absolute word indices.
SymvoxGraph parse_words(const Bytes& in, SymvoxFormat f) {
  constexpr size_t kHead = 44;
  if (in.size() < kHead) in.fail("too short for a ." + std::string(symvox_name(f)) + " header (" + num(in.size()) + " bytes, need 44)");
  SymvoxGraph g;
  g.format = f;
  g.header = read_header(in, f);
  const uint32_t L = g.header.levels, F = in.u32(36), W = in.u32(40);
  const uint64_t body = in.size() - kHead;
  if (uint64_t(W) * 4 > body) in.fail("truncated: the header declares " + num(W) + " words but " + num(body) + " bytes follow it");
  if (uint64_t(W) * 4 < body) in.fail(num(body - uint64_t(W) * 4) + " bytes after the last of the " + num(W) + " declared words");
  if (F == 0 || F >= W) in.fail("first leaf word " + num(F) + " outside 1.." + num(W > 0 ? W - 1 : 0));
  auto word = [&](uint32_t i) { return in.u32(kHead + 4 * size_t(i)); };
  const bool sym = f == SymvoxFormat::kUssvdag;

  // Levels come from the pointers: the root is word 0, a child is one level below its
  // parent. Levels are stored in order and pointers go forward, so one pass sees every
  // node's parents before the node.
  constexpr uint8_t kNone = 0xFF;
  std::vector<uint8_t> level(W, kNone);
  std::vector<uint32_t> id(W, 0);
  level[0] = 0;
  g.inner.resize(L - 1);
  unsigned current = 0;
  uint32_t pos = 0;
  while (pos < F) {
    const std::string at = "node at word " + num(pos);
    const unsigned l = level[pos];
    if (l == kNone) in.fail(at + " is not referenced by any node above it");
    if (l < current) in.fail(at + " is on level " + num(l) + " after nodes of level " + num(current));
    if (l >= L - 1) in.fail(at + " is a 2^3 grid (level " + num(L - 1) + ") before the first leaf word " + num(F));
    current = l;
    const uint32_t h = word(pos);
    const uint8_t mask = uint8_t(h & 0xFFu);
    if (mask == 0) in.fail(at + " has no children");
    if (!sym && (h >> 8) != 0) in.fail(at + " has mirror bits, which a .svdag node never has");
    for (unsigned a = 0; a < 3 && sym; ++a)
      if ((h >> (8 + 8 * a) & 0xFFu) & ~uint32_t(mask)) in.fail(at + " has mirror bits for absent children");
    const uint32_t n = uint32_t(std::popcount(mask));
    if (uint64_t(pos) + n >= F) in.fail(at + " (" + num(n) + " children) runs past the first leaf word " + num(F));
    for (uint32_t k = 1; k <= n; ++k)
      if (level[pos + k] != kNone) in.fail("a pointer lands inside the " + at + " (word " + num(pos + k) + ")");
    DagLevel& dl = g.inner[l];
    id[pos] = uint32_t(dl.size());
    dl.first.push_back(uint32_t(dl.words.size()));
    const uint8_t ours = symvox_mask(mask);
    uint32_t header = ours;
    dl.words.push_back(0);
    for (unsigned t = 0; t < 8; ++t) {
      if (!(ours >> t & 1u)) continue;
      const unsigned c = symvox_slot(t);
      // Pointers are stored slot 7 first: slot c's is the popcount(mask >> c)-th.
      const uint32_t p = word(pos + uint32_t(std::popcount(unsigned(mask) >> c)));
      if (p <= pos + n || p >= W) in.fail(at + " points to word " + num(p) + ", not a node after it (" + num(W) + " words)");
      if (level[p] == kNone) level[p] = uint8_t(l + 1);
      else if (level[p] != l + 1) in.fail("word " + num(p) + " is a child on levels " + num(level[p]) + " and " + num(l + 1));
      const unsigned tag = (h >> (8 + c) & 1u) | (h >> (16 + c) & 1u) << 1 | (h >> (24 + c) & 1u) << 2;
      header |= tag << (8 + 3 * t);
      dl.words.push_back(p);  // a word index until every node has its id
    }
    dl.words[dl.first.back()] = header;
    pos += 1 + n;
  }
  g.grids.reserve(W - F);
  for (uint32_t w = F; w < W; ++w) {
    const std::string at = "2^3 grid at word " + num(w);
    if (level[w] == kNone) in.fail(at + " is not referenced by any node");
    if (level[w] != L - 1) in.fail("node at word " + num(w) + " of level " + num(level[w]) + " lies past the first leaf word " + num(F));
    const uint32_t h = word(w);
    if (h == 0) in.fail(at + " is empty");
    if (h > 0xFFu) in.fail(at + " has bits above its 8-bit voxel mask");
    id[w] = uint32_t(g.grids.size());
    g.grids.push_back(symvox_mask(uint8_t(h)));
  }
  for (DagLevel& dl : g.inner)
    for (uint32_t i = 0; i < dl.size(); ++i)
      for (uint32_t k = 1; k <= uint32_t(std::popcount(dl.mask(i))); ++k) dl.words[dl.first[i] + k] = id[dl.words[dl.first[i] + k]];
  const uint64_t records = W - F + [&] {
    uint64_t n = 0;
    for (const DagLevel& dl : g.inner) n += dl.size();
    return n;
  }();
  // Their toDAG counts the root, their toSDAG does not.
  const uint64_t expect = sym ? records - 1 : records;
  if (g.header.nodes != expect)
    in.fail("header counts " + num(g.header.nodes) + " nodes, the file holds " + num(records) +
            (sym ? " (the root is not counted)" : ""));
  g.file_bytes = uint64_t(W) * 4;
  return g;
}

// .ssvdag: 16-bit inner nodes addressed per level, 64-bit leaves.
SymvoxGraph parse_compact(const Bytes& in) {
  constexpr size_t kHead = 36;
  SymvoxGraph g;
  g.format = SymvoxFormat::kSsvdag;
  if (in.size() < kHead + 4) in.fail("too short for a .ssvdag header (" + num(in.size()) + " bytes, need 40)");
  g.header = read_header(in, SymvoxFormat::kSsvdag);
  const uint32_t L = g.header.levels, K = L - 2;
  size_t at = kHead;
  auto count = [&](const char* what, uint64_t unit) {
    if (in.size() < at + 4) in.fail(std::string("truncated before the ") + what + " count");
    const uint64_t n = in.u32(at);
    at += 4;
    if (n * unit > in.size() - at)
      in.fail("truncated: " + num(n) + " " + what + " declared, " + num(in.size() - at) + " bytes left for them");
    const size_t start = at;
    at += size_t(n * unit);
    return std::pair<uint64_t, size_t>{n, start};
  };
  const auto inner_field = count("inner half-words", 2);
  const auto leaf_field = count("leaf bytes", 1);
  const auto offset_field = count("level offsets", 4);
  const uint64_t I = inner_field.first, B = leaf_field.first, nk = offset_field.first;
  const size_t inner_at = inner_field.second, leaves_at = leaf_field.second, offsets_at = offset_field.second;
  if (at != in.size()) in.fail(num(in.size() - at) + " bytes after the level offsets");
  if (B % 8 != 0) in.fail("leaf bytes " + num(B) + " are not a whole number of 64-bit leaves");
  if (B == 0) in.fail("no leaves");
  if (nk != K) in.fail(num(nk) + " level offsets for " + num(L) + " levels (need " + num(K) + ")");
  std::vector<uint64_t> off(K + 1);
  for (uint32_t l = 0; l < K; ++l) off[l] = in.u32(offsets_at + 4 * size_t(l));
  off[K] = I;
  if (off[0] != 0) in.fail("level 0 does not start at half-word 0");
  for (uint32_t l = 0; l < K; ++l)
    if (off[l + 1] < off[l] + 2) in.fail("inner level " + num(l) + " is empty or out of order (offsets " + num(off[l]) + ", " + num(off[l + 1]) + ")");
  auto half = [&](uint64_t i) { return in.u16(inner_at + 2 * size_t(i)); };
  const uint64_t n_leaves = B / 8;

  // Pass 1: where each node starts (relative to its level), from the sizes its header gives.
  std::vector<std::vector<uint32_t>> starts(K);
  for (uint32_t l = 0; l < K; ++l)
    for (uint64_t p = off[l]; p < off[l + 1];) {
      const uint16_t h = half(p);
      if (h == 0) in.fail("node at half-word " + num(p) + " (level " + num(l) + ") has no children");
      uint64_t size = 1;
      for (unsigned c = 0; c < 8; ++c) size += std::min(h >> (2 * c) & 3u, 2u);
      if (p + size > off[l + 1]) in.fail("node at half-word " + num(p) + " runs past the end of level " + num(l));
      starts[l].push_back(uint32_t(p - off[l]));
      p += size;
    }
  if (starts[0].size() != 1) in.fail("level 0 holds " + num(starts[0].size()) + " nodes; the root must be alone");
  g.bricks.reserve(size_t(n_leaves));
  for (uint64_t i = 0; i < n_leaves; ++i) {
    const uint64_t leaf = in.u64(leaves_at + 8 * size_t(i));
    if (leaf == 0) in.fail("leaf " + num(i) + " is empty");
    g.bricks.push_back(brick_from_symvox_leaf(leaf));
  }

  // Pass 2: pointers, each resolved to a node start of the level below or to a leaf.
  std::vector<std::vector<uint8_t>> used(K + 1);
  for (uint32_t l = 1; l < K; ++l) used[l].assign(starts[l].size(), 0);
  used[K].assign(size_t(n_leaves), 0);
  g.inner.resize(K);
  for (uint32_t l = 0; l < K; ++l) {
    DagLevel& dl = g.inner[l];
    dl.first.reserve(starts[l].size());
    for (uint32_t start : starts[l]) {
      const uint64_t p0 = off[l] + start;
      const std::string where = "node at half-word " + num(p0) + " (level " + num(l) + ")";
      const uint16_t h = half(p0);
      uint32_t addr[8] = {}, tag[8] = {};
      uint64_t p = p0 + 1;
      for (int c = 7; c >= 0; --c) {
        const unsigned code = h >> (2 * c) & 3u;
        if (code == 0) continue;
        const uint16_t w0 = half(p);
        tag[c] = w0 >> 13;  // bits 13, 14, 15: mirror x, y, z, which is our tag's bit order
        if (code == 1) {
          addr[c] = w0 & 0x1FFFu;
          p += 1;
        } else {
          addr[c] = (uint32_t(w0 & 0x1FFFu) << 16 | half(p + 1)) | (code & 1u) << 29;
          p += 2;
        }
      }
      const uint8_t mask_ours = [&] {
        uint8_t m = 0;
        for (unsigned c = 0; c < 8; ++c)
          if (h >> (2 * c) & 3u) m |= uint8_t(1u << symvox_slot(c));
        return m;
      }();
      dl.first.push_back(uint32_t(dl.words.size()));
      uint32_t header = mask_ours;
      dl.words.push_back(0);
      for (unsigned t = 0; t < 8; ++t) {
        if (!(mask_ours >> t & 1u)) continue;
        const unsigned c = symvox_slot(t);
        uint32_t child = 0;
        if (l + 1 < K) {
          const auto& s = starts[l + 1];
          const auto it = std::lower_bound(s.begin(), s.end(), addr[c]);
          if (it == s.end() || *it != addr[c])
            in.fail(where + " points to offset " + num(addr[c]) + " of level " + num(l + 1) + ", which starts no node");
          child = uint32_t(it - s.begin());
        } else {
          if (addr[c] >= n_leaves) in.fail(where + " points to leaf " + num(addr[c]) + " of " + num(n_leaves));
          child = addr[c];
        }
        used[l + 1][child] = 1;
        header |= tag[c] << (8 + 3 * t);
        dl.words.push_back(child);
      }
      dl.words[dl.first.back()] = header;
    }
  }
  for (uint32_t l = 1; l <= K; ++l) {
    const auto it = std::find(used[l].begin(), used[l].end(), 0);
    if (it != used[l].end())
      in.fail((l == K ? "leaf " : "node " ) + num(uint64_t(it - used[l].begin())) + (l == K ? "" : " of level " + num(l)) +
              " is not referenced by any node");
  }
  // Their count covers levels 1..L-1; the 2^3 grids of level L-1 live inside the leaves,
  // between one and eight per leaf.
  uint64_t stored = n_leaves;
  for (uint32_t l = 1; l < K; ++l) stored += starts[l].size();
  if (g.header.nodes < stored + 1 || g.header.nodes > stored + 8 * n_leaves)
    in.fail("header counts " + num(g.header.nodes) + " nodes; levels 1.." + num(L - 2) + " hold " + num(stored) +
            ", leaving room for 1.." + num(8 * n_leaves) + " 2^3 grids");
  g.file_bytes = 2 * I + B + 4 * uint64_t(K);
  return g;
}

class Decoder {
 public:
  Decoder(const SymvoxGraph& g, const BrickSink& sink) : g_(g), sink_(sink), L_(int(g.header.levels)) {
    buf_.reserve(kBatch);
  }
  void run() {
    visit(0, 0, 0, 0);
    if (!buf_.empty()) sink_(buf_);
  }

 private:
  static constexpr size_t kBatch = 8192;
  void emit(uint64_t code, uint64_t bits) {
    buf_.push_back({code, bits});
    if (buf_.size() == kBatch) {
      sink_(buf_);
      buf_.clear();
    }
  }
  // Node `id` of level l seen under the accumulated reflection m: world slot s shows
  // stored slot s ^ m, and a child's reflection is m composed with its tag.
  void visit(int l, uint32_t id, unsigned m, uint64_t code) {
    const DagLevel& lv = g_.inner[size_t(l)];
    const uint8_t mask = lv.mask(id);
    const auto kids = lv.children(id);
    const bool grids_below = g_.format != SymvoxFormat::kSsvdag && l == L_ - 2;
    const bool bricks_below = g_.format == SymvoxFormat::kSsvdag && l == L_ - 3;
    uint64_t bits = 0;
    for (unsigned s = 0; s < 8; ++s) {
      const unsigned t = s ^ m;
      if (!(mask >> t & 1u)) continue;
      const uint32_t child = kids[size_t(std::popcount(unsigned(mask) & ((1u << t) - 1)))];
      const unsigned cm = m ^ lv.tag(id, t);
      if (grids_below) bits |= uint64_t(sym::reflect8(g_.grids[child], cm)) << (8 * s);
      else if (bricks_below) emit(code << 3 | s, sym::reflect64(g_.bricks[child], cm));
      else visit(l + 1, child, cm, code << 3 | s);
    }
    if (grids_below) emit(code, bits);
  }

  const SymvoxGraph& g_;
  const BrickSink& sink_;
  const int L_;
  std::vector<Brick> buf_;
};

}  // namespace

SymvoxGraph parse_symvox(std::span<const uint8_t> bytes, SymvoxFormat f, const std::string& name) {
  const Bytes in(bytes, name);
  return f == SymvoxFormat::kSsvdag ? parse_compact(in) : parse_words(in, f);
}

SymvoxGraph read_symvox(const std::filesystem::path& path, SymvoxFormat f) {
  const std::string bytes = read_file(path);
  return parse_symvox({reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()}, f, path.string());
}

void decode_symvox(const SymvoxGraph& g, const BrickSink& sink) { Decoder(g, sink).run(); }

SymvoxImport import_symvox(const std::filesystem::path& path, SymvoxFormat from, const std::vector<Format>& to,
                           Matching matching, const EncodeOptions& encode) {
  SymvoxImport out{read_symvox(path, from), {}};
  StructureRequest req;
  req.formats = to;
  req.matching = matching;
  req.encode = encode;
  const int L = int(out.graph.header.levels);
  Reducer red(reduce_options_for(req, L));
  decode_symvox(out.graph, [&](std::span<const Brick> b) { red.consume(b); });
  const Reducer::Result r = red.finish();
  EncodeInput in;
  in.grid = out.graph.header.grid();
  in.voxels = r.svo.voxels;
  out.structures = encode_all(r, in, req);
  return out;
}

}  // namespace ssv
