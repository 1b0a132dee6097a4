#include "structures/svo/svo_stream.h"

#include <bit>
#include <cstring>
#include <string>
#include <vector>

#include "common/errors.h"
#include "structures/structure_file.h"
#include "structures/svo/svo_layout.h"

namespace ssv {
namespace {

[[noreturn]] void bad(const std::string& what) { throw FormatError("svo structure: " + what); }

// A brick at level L-2: its child mask from that level, then one 2^3 grid per child.
uint64_t read_brick(ByteLevelReader& bricks, ByteLevelReader& grids) {
  const unsigned m = bricks.next();
  uint64_t bits = 0;
  for (unsigned i = 0; i < 8; ++i)
    if (m >> i & 1u) bits |= uint64_t(grids.next()) << (8 * i);
  return bits;
}

class SvoCursor final : public BrickCursor {
 public:
  explicit SvoCursor(const Structure& s) : view_(svo_level_view(s)), L_(s.info().levels) {
    readers_.reserve(size_t(L_));
    for (int l = 0; l < L_; ++l) readers_.emplace_back(view_, l);
  }

  size_t next(std::span<Brick> out) override {
    size_t n = 0;
    if (!started_ && !out.empty()) {
      started_ = true;
      if (L_ == 2)
        out[n++] = {0, read_brick(readers_[0], readers_[1])};
      else
        stack_.push_back({readers_[0].next(), 0, 0});
    }
    while (n < out.size() && !stack_.empty()) {
      Frame& f = stack_.back();
      if (f.next == 8) {
        stack_.pop_back();
        continue;
      }
      const unsigned a = f.next++;
      if (!(f.mask >> a & 1u)) continue;
      const size_t l = stack_.size();  // the child's level
      const uint64_t prefix = f.prefix << 3 | a;
      if (int(l) == L_ - 2)
        out[n++] = {prefix, read_brick(readers_[l], readers_[l + 1])};
      else
        stack_.push_back({readers_[l].next(), 0, prefix});
    }
    return n;
  }

 private:
  struct Frame {
    unsigned mask, next;
    uint64_t prefix;
  };
  ByteLevels view_;
  int L_;
  std::vector<ByteLevelReader> readers_;
  std::vector<Frame> stack_;
  bool started_ = false;
};

// Every byte non-zero, and the sum of their popcounts; eight bytes at a time.
uint64_t level_children(ByteLevels& view, int level) {
  ByteLevelReader r(view, level, size_t(1) << 20);
  uint64_t children = 0;
  for (auto b = r.next_block(SIZE_MAX); !b.empty(); b = r.next_block(SIZE_MAX)) {
    size_t i = 0;
    for (; i + 8 <= b.size(); i += 8) {
      uint64_t v;
      std::memcpy(&v, b.data() + i, 8);
      if ((v - 0x0101010101010101ull) & ~v & 0x8080808080808080ull) bad("empty node at level " + std::to_string(level));
      children += unsigned(std::popcount(v));
    }
    for (; i < b.size(); ++i) {
      if (!b[i]) bad("empty node at level " + std::to_string(level));
      children += unsigned(std::popcount(b[i]));
    }
  }
  return children;
}

}  // namespace

uint32_t svo_count_word(uint64_t nodes) { return nodes < SVO_COUNT_SATURATED ? uint32_t(nodes) : SVO_COUNT_SATURATED; }

ByteLevels svo_level_view(const Structure& s) {
  if (s.streamed()) return *s.streamed_levels();
  const auto w = s.resident_words();
  const size_t L = size_t(s.info().levels);
  ByteLevels v;
  v.levels.resize(L);
  // Bytes are packed little-endian into the words, as encode_svo writes them.
  static_assert(std::endian::native == std::endian::little);
  const auto* p = reinterpret_cast<const uint8_t*>(w.data() + 1 + L);
  for (size_t l = 0; l < L; ++l) {
    const uint64_t n = s.info().nodes_per_level[l];
    v.levels[l].push_back({p, nullptr, 0, n});
    p += n;
  }
  return v;
}

void validate_svo(const Structure& s) {
  const StructureInfo& info = s.info();
  const auto head = s.resident_words();
  const uint64_t L = uint64_t(info.levels);
  if (head.size() < 1 + L || head[0] != L) bad("level count does not match the header");
  if (info.nodes_per_level.size() != L) bad("node counts per level missing");
  uint64_t total = 0;
  for (uint64_t l = 0; l < L; ++l) {
    const uint64_t n = info.nodes_per_level[l];
    if (head[1 + l] != svo_count_word(n)) bad("level " + std::to_string(l) + " byte count differs from its node count");
    // Counts from a file are untrusted: a sum that could wrap is no SVO.
    if (n > (uint64_t(1) << 56)) bad("level " + std::to_string(l) + " node count out of range");
    total += n;
  }
  if (info.nodes_per_level[0] != 1) bad("level 0 must hold exactly the root");
  if (s.streamed()) {
    const ByteLevels& lv = *s.streamed_levels();
    if (uint64_t(lv.count()) != L || head.size() != 1 + L) bad("level streams do not match the header");
    for (uint64_t l = 0; l < L; ++l)
      if (lv.size(int(l)) != info.nodes_per_level[l])
        bad("level " + std::to_string(l) + " stream holds " + std::to_string(lv.size(int(l))) + " bytes, header says " +
            std::to_string(info.nodes_per_level[l]));
  } else if (1 + L + (total + 3) / 4 != head.size()) {
    bad("byte streams do not fill the buffer exactly");
  }
  ByteLevels view = svo_level_view(s);
  for (uint64_t l = 0; l < L; ++l) {
    const uint64_t children = level_children(view, int(l));
    if (l + 1 < L && children != info.nodes_per_level[l + 1])
      bad("level " + std::to_string(l) + " has " + std::to_string(children) + " children but level " +
          std::to_string(l + 1) + " has " + std::to_string(info.nodes_per_level[l + 1]) + " nodes");
    if (l + 1 == L && children != info.voxels) bad("voxel count differs from the header");
  }
}

std::unique_ptr<BrickCursor> open_svo_cursor(const Structure& s) { return std::make_unique<SvoCursor>(s); }

Structure load_streamed_svo(const std::filesystem::path& path, StructureInfo info, uint64_t body_offset, uint64_t words) {
  auto fail = [&](const std::string& what) -> void { throw FormatError(path.string() + ": " + what); };
  const auto file = FileHandle::open_read(path);
  const uint64_t size = file->size();
  if (size < body_offset + 4 * words + 8) fail("size " + std::to_string(size) + " bytes does not match its header");
  // The checksum first, so a corrupt file is named as such rather than by whatever its
  // damage breaks further on.
  {
    std::vector<char> buf(size_t(1) << 20);
    uint64_t h = 0xCBF29CE484222325ull;
    for (uint64_t at = 0; at < size - 8;) {
      const size_t n = size_t(std::min<uint64_t>(buf.size(), size - 8 - at));
      file->read_at(at, buf.data(), n);
      h = fnv1a64(buf.data(), n, h);
      at += n;
    }
    uint64_t stored;
    file->read_at(size - 8, &stored, 8);
    if (h != stored) fail("checksum mismatch (corrupt file)");
  }
  const uint64_t L = uint64_t(info.levels);
  if (words < 1 + L) fail("svo structure: level count does not match the header");
  std::vector<uint32_t> head(size_t(1 + L));
  file->read_at(body_offset, head.data(), head.size() * 4);
  uint64_t total = 0;
  for (uint64_t n : info.nodes_per_level) {
    if (n > 4 * words) fail("svo structure: byte streams do not fill the buffer exactly");
    total += n;
  }
  if (1 + L + (total + 3) / 4 != words) fail("svo structure: byte streams do not fill the buffer exactly");
  auto levels = std::make_shared<ByteLevels>();
  levels->levels.resize(size_t(L));
  uint64_t at = body_offset + 4 * (1 + L);
  for (uint64_t l = 0; l < L; ++l) {
    levels->levels[l].push_back({nullptr, file, at, info.nodes_per_level[l]});
    at += info.nodes_per_level[l];
  }
  Structure s = StructureFactory::make_streamed(std::move(info), std::move(head), std::move(levels));
  try {
    validate_svo(s);
  } catch (const FormatError& e) {
    fail(e.what());
  }
  return s;
}

// The streamed form exists only for the SVO, so Structure's buffer access for it is here.
[[noreturn]] void Structure::throw_streamed() const {
  throw LimitError(std::string(format_name(info_.format)) +
                   " structure is streamed from disk (too large to hold); its words are not in memory");
}

uint64_t Structure::buffer_words() const { return levels_ ? words_.size() + (levels_->total() + 3) / 4 : words_.size(); }

void Structure::read_buffer(const std::function<void(std::span<const char>)>& sink) const {
  sink({reinterpret_cast<const char*>(words_.data()), words_.size() * 4});
  if (!levels_) return;
  for (int l = 0; l < levels_->count(); ++l) {
    ByteLevelReader r(*levels_, l, size_t(1) << 20);
    for (auto b = r.next_block(SIZE_MAX); !b.empty(); b = r.next_block(SIZE_MAX))
      sink({reinterpret_cast<const char*>(b.data()), b.size()});
  }
  static constexpr char kZeros[4] = {0, 0, 0, 0};
  sink({kZeros, size_t((4 - levels_->total() % 4) % 4)});
}

Structure StructureFactory::make_streamed(StructureInfo info, std::vector<uint32_t> head,
                                          std::shared_ptr<const ByteLevels> levels) {
  Structure s(std::move(info), std::move(head));
  s.levels_ = std::move(levels);
  return s;
}

}  // namespace ssv
