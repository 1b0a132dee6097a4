#include "structures/structure_file.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "common/atomic_file.h"
#include "common/errors.h"
#include "structures/decode.h"
#include "structures/registry.h"
#include "structures/svo/svo_stream.h"

namespace ssv {
namespace {

constexpr char kMagic[8] = {'S', 'S', 'V', 'D', 'A', 'G', 'S', '\0'};
constexpr size_t kFixedHeader = 80;

template <class T>
void put(std::string& out, T v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

class Reader {
 public:
  Reader(const std::string& bytes, const std::filesystem::path& path) : b_(bytes), path_(path) {}
  template <class T>
  T get() {
    if (pos_ + sizeof(T) > b_.size()) fail("truncated header");
    T v;
    std::memcpy(&v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  size_t pos() const { return pos_; }
  [[noreturn]] void fail(const std::string& what) const { throw FormatError(path_.string() + ": " + what); }

 private:
  const std::string& b_;
  const std::filesystem::path& path_;
  size_t pos_ = 0;
};

}  // namespace

uint64_t fnv1a64(const void* data, size_t n, uint64_t h) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 0x100000001B3ull;
  return h;
}

std::string hex64(uint64_t v) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", (unsigned long long)v);
  return b;
}

std::string structure_file_name(Format f) { return std::string(format_name(f)) + ".ssv"; }

void write_structure(const std::filesystem::path& path, const Structure& s) {
  const StructureInfo& i = s.info();
  std::string head;
  head.append(kMagic, 8);
  put<uint32_t>(head, kStructureFileVersion);
  put<uint32_t>(head, uint32_t(i.format));
  put<uint32_t>(head, uint32_t(i.levels));
  const uint32_t flags = uint32_t(i.matching) | (i.ordering == Ordering::kRefsPerWord ? 4u : 0u) |
                         (i.compact_pointers ? 8u : 0u) |
                         (format_reads_leaf_size(i.format) && i.leaf == LeafSize::k2 ? 16u : 0u);
  put<uint32_t>(head, flags);
  for (double d : i.grid.origin) put<double>(head, d);
  put<double>(head, i.grid.size);
  put<uint64_t>(head, i.voxels);
  put<uint64_t>(head, i.data_bytes);
  put<uint64_t>(head, s.buffer_words());
  for (uint64_t c : i.nodes_per_level) put<uint64_t>(head, c);
  // The body streams through (a streamed SVO is never in memory), checksummed on the way.
  write_file_atomic_streamed(path, [&](const ChunkWriter& write) {
    uint64_t sum = fnv1a64(head.data(), head.size());
    write(head);
    s.read_buffer([&](std::span<const char> b) {
      sum = fnv1a64(b.data(), b.size(), sum);
      write(b);
    });
    std::string tail;
    put<uint64_t>(tail, sum);
    write(tail);
  });
}

uint64_t content_hash(const Structure& s) {
  uint64_t h = fnv1a64(nullptr, 0);
  s.read_buffer([&](std::span<const char> b) { h = fnv1a64(b.data(), b.size(), h); });
  return h;
}

Structure load_structure(const std::filesystem::path& path, const LoadOptions& opt) {
  // The header alone first: the body is then read straight into the words, or, for a
  // large SVO, streamed and never read whole.
  const auto file = FileHandle::open_read(path);
  const uint64_t size = file->size();
  std::string bytes(size_t(std::min<uint64_t>(size, kFixedHeader + 8ull * kMaxLevels)), '\0');
  file->read_at(0, bytes.data(), bytes.size());
  Reader r(bytes, path);
  if (size < kFixedHeader + 8) r.fail("too short to be a structure file (" + std::to_string(size) + " bytes)");
  if (std::memcmp(bytes.data(), kMagic, 8) != 0) r.fail("not a structure file (bad magic)");
  r.get<uint64_t>();
  const uint32_t version = r.get<uint32_t>();
  if (version != kStructureFileVersion)
    r.fail("unsupported version " + std::to_string(version) + " (this build reads " +
           std::to_string(kStructureFileVersion) + ")");
  StructureInfo info;
  const uint32_t format = r.get<uint32_t>();
  if (!find_format_id(format)) r.fail("unknown format code " + std::to_string(format));
  info.format = Format(format);
  const uint32_t levels = r.get<uint32_t>();
  if (levels < uint32_t(kMinLevels) || levels > uint32_t(kMaxLevels)) r.fail("levels " + std::to_string(levels) + " out of range");
  info.levels = int(levels);
  info.grid.levels = int(levels);
  const uint32_t flags = r.get<uint32_t>();
  // Bits 0-1 take every value: 3 is symvox matching.
  if (flags >> 5) r.fail("bad flags");
  info.matching = Matching(flags & 3u);
  info.ordering = flags & 4u ? Ordering::kRefsPerWord : Ordering::kRefs;
  info.compact_pointers = flags & 8u;
  info.leaf = flags & 16u ? LeafSize::k2 : LeafSize::k4;
  if (!format_reads_leaf_size(info.format) && info.leaf == LeafSize::k2)
    r.fail(std::string("leaf size flag on an ") + format_name(info.format) + " file");
  if (format_reads_matching(info.format) == (info.matching == Matching::kIdentity)) r.fail("matching does not fit the format");
  for (double& d : info.grid.origin) d = r.get<double>();
  info.grid.size = r.get<double>();
  for (double d : info.grid.origin)
    if (!std::isfinite(d)) r.fail("world origin is not finite");
  if (!(info.grid.size > 0) || !std::isfinite(info.grid.size)) r.fail("world size is not positive");
  info.voxels = r.get<uint64_t>();
  info.data_bytes = r.get<uint64_t>();
  const uint64_t words = r.get<uint64_t>();
  const uint64_t expect = kFixedHeader + 8ull * levels + 8;
  if (words > (size - std::min<uint64_t>(size, expect)) / 4 || expect + 4 * words != size)
    r.fail("size " + std::to_string(size) + " bytes does not match its header (truncated or padded)");
  for (uint32_t l = 0; l < levels; ++l) info.nodes_per_level.push_back(r.get<uint64_t>());
  if (info.format == Format::kSvo && size > opt.stream_svo_above)
    return load_streamed_svo(path, std::move(info), r.pos(), words);
  std::vector<uint32_t> buf(words);
  file->read_at(r.pos(), buf.data(), words * 4);
  uint64_t stored;
  file->read_at(size - 8, &stored, 8);
  if (fnv1a64(buf.data(), words * 4, fnv1a64(bytes.data(), r.pos())) != stored) r.fail("checksum mismatch (corrupt file)");
  Structure s = StructureFactory::make(std::move(info), std::move(buf));
  try {
    validate_structure(s);
  } catch (const FormatError& e) {
    r.fail(e.what());
  }
  return s;
}

}  // namespace ssv
