#include "experiments/reference_storage.h"

#include <unistd.h>
#include <zstd.h>

#include <array>
#include <atomic>
#include <bit>
#include <chrono>
#include <cstring>
#include <mutex>
#include <optional>
#include <vector>

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include "common/errors.h"
#include "common/morton.h"
#include "structures/decode.h"
#include "structures/encode_all.h"
#include "structures/svo/svo_layout.h"

namespace ssv {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double bits_per_voxel(uint64_t bytes, uint64_t voxels) { return voxels ? 8.0 * double(bytes) / double(voxels) : 0.0; }

void init_openvdb() {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}

// Brick-local Morton index b (see Brick) -> offset inside an 8^3 OpenVDB leaf of the
// voxel at local (x, y, z) in 0..3: LeafNode::coordToOffset is x << 6 | y << 3 | z.
constexpr std::array<uint16_t, 64> make_local_offsets() {
  std::array<uint16_t, 64> t{};
  for (uint32_t b = 0; b < 64; ++b) {
    const Coord3 c = morton_decode(b);
    t[b] = uint16_t(c.x << 6 | c.y << 3 | c.z);
  }
  return t;
}
constexpr std::array<uint16_t, 64> kLocalOffsets = make_local_offsets();

// Order-independent hash of a voxel set: the sum of a 64-bit mix of each voxel's Morton
// code. Computed from the brick stream and again from the grid's active voxels, it checks
// that the grid holds exactly the streamed voxels, not only as many.
constexpr uint64_t mix64(uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
uint64_t brick_hash(const Brick& b) {
  uint64_t h = 0;
  for (uint64_t bits = b.bits; bits; bits &= bits - 1) h += mix64(b.code << 6 | uint64_t(std::countr_zero(bits)));
  return h;
}

// Activates whole 4^3 bricks: each brick lies inside one 8^3 leaf, so one accessor
// lookup per brick, then bits are set directly in the leaf's value mask (for a MaskGrid
// the value and the active state are that one mask).
class MaskGridBuilder {
 public:
  MaskGridBuilder() : grid_(openvdb::MaskGrid::create(false)), acc_(grid_->getAccessor()) {
    grid_->setName("voxels");
  }
  void add(std::span<const Brick> bricks) {
    for (const Brick& b : bricks) {
      const Coord3 c = morton_decode(b.code);
      const openvdb::Coord xyz(int32_t(c.x * 4), int32_t(c.y * 4), int32_t(c.z * 4));
      openvdb::MaskGrid::TreeType::LeafNodeType* leaf = acc_.touchLeaf(xyz);
      auto& mask = leaf->getValueMask();
      const uint32_t base = uint32_t((xyz.x() & 7) << 6 | (xyz.y() & 7) << 3 | (xyz.z() & 7));
      for (uint64_t bits = b.bits; bits; bits &= bits - 1) mask.setOn(base + kLocalOffsets[std::countr_zero(bits)]);
    }
  }
  openvdb::MaskGrid::Ptr grid() const { return grid_; }

 private:
  openvdb::MaskGrid::Ptr grid_;
  openvdb::MaskGrid::Accessor acc_;
};

// A temporary file name in dir, unique within this process and across processes.
std::filesystem::path temp_vdb_path(const std::filesystem::path& dir, const char* tag) {
  static std::atomic<uint64_t> counter{0};
  return dir / ("ssvdag_reference_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + "_" + tag +
                ".vdb");
}

struct RemoveOnExit {
  std::filesystem::path path;
  ~RemoveOnExit() {
    std::error_code ec;
    std::filesystem::remove(path, ec);
  }
};

// Writes the grid to path with the given compression flags (nullopt: the library's
// default) and returns the file size and the flags used.
std::pair<uint64_t, uint32_t> write_vdb(const openvdb::MaskGrid::Ptr& grid, const std::filesystem::path& path,
                                        std::optional<uint32_t> compression) {
  openvdb::io::File file(path.string());
  if (compression) file.setCompression(*compression);
  const uint32_t used = file.compression();
  file.write(openvdb::GridCPtrVec{grid});
  file.close();
  return {uint64_t(std::filesystem::file_size(path)), used};
}

void measure_openvdb(const MaskGridBuilder& builder, uint64_t voxels, uint64_t stream_hash,
                     const std::filesystem::path& tmpdir,
                     const ReferenceOptions& opt, ReferenceStorage& out) {
  const openvdb::MaskGrid::Ptr grid = builder.grid();
  out.openvdb_version = openvdb::getLibraryVersionString();

  auto t0 = Clock::now();
  if (opt.openvdb_prune) grid->tree().prune();
  out.openvdb_build_s += seconds_since(t0);
  out.openvdb_leaf_nodes = grid->tree().leafCount();
  out.openvdb_active_tiles = grid->tree().activeTileCount();

  // The voxel count and set hash, by iterating the active values (leaf voxels, tiles).
  t0 = Clock::now();
  uint64_t active = 0, hash = 0;
  auto add_voxel = [&](const openvdb::Coord& c) {
    hash += mix64(morton_encode(uint32_t(c.x()), uint32_t(c.y()), uint32_t(c.z())));
  };
  for (auto it = grid->cbeginValueOn(); it; ++it) {
    if (it.isVoxelValue()) {
      ++active;
      add_voxel(it.getCoord());
    } else {
      const openvdb::CoordBBox box = it.getBoundingBox();
      active += box.volume();
      for (auto c = box.begin(); c; ++c) add_voxel(*c);
    }
  }
  if (active != voxels)
    throw VerifyError("openvdb reference: " + std::to_string(active) + " active voxels, expected " +
                      std::to_string(voxels));
  if (hash != stream_hash)
    throw VerifyError("openvdb reference: the grid's active voxels are not the streamed voxels");
  out.openvdb_check_s += seconds_since(t0);

  out.openvdb_memory_bytes = uint64_t(grid->memUsage());
  out.openvdb_memory_bits_per_voxel = bits_per_voxel(out.openvdb_memory_bytes, voxels);

  std::filesystem::create_directories(tmpdir);
  const RemoveOnExit file{temp_vdb_path(tmpdir, "default")};
  t0 = Clock::now();
  std::tie(out.openvdb_file_bytes, out.openvdb_file_compression) = write_vdb(grid, file.path, std::nullopt);
  out.openvdb_write_s = seconds_since(t0);
  out.openvdb_file_bits_per_voxel = bits_per_voxel(out.openvdb_file_bytes, voxels);

  if (opt.openvdb_read_back) {
    t0 = Clock::now();
    openvdb::io::File in(file.path.string());
    in.open(/*delayLoad=*/false);
    const openvdb::GridBase::Ptr base = in.readGrid(grid->getName());
    in.close();
    const openvdb::MaskGrid::Ptr back = openvdb::gridPtrCast<openvdb::MaskGrid>(base);
    if (!back || !back->tree().hasSameTopology(grid->tree()) || back->activeVoxelCount() != voxels)
      throw VerifyError("openvdb reference: the written .vdb file does not read back to the same topology");
    out.openvdb_check_s += seconds_since(t0);
  }

  if (opt.openvdb_uncompressed) {
    const RemoveOnExit raw{temp_vdb_path(tmpdir, "none")};
    out.openvdb_file_uncompressed_bytes = write_vdb(grid, raw.path, uint32_t(openvdb::io::COMPRESS_NONE)).first;
    out.openvdb_file_uncompressed_bits_per_voxel = bits_per_voxel(out.openvdb_file_uncompressed_bytes, voxels);
  }
}

int resolve_zstd_level(int level) {
  if (level == 0) return kDefaultSvoZstdLevel;
  if (level == -1) return ZSTD_maxCLevel();
  if (level < 1 || level > ZSTD_maxCLevel())
    throw UsageError("zstd level " + std::to_string(level) + " outside 1.." + std::to_string(ZSTD_maxCLevel()));
  return level;
}

// Builds the pointerless SVO from the same brick stream.
struct SvoBuilder {
  StructureRequest req;
  Reducer reducer;
  explicit SvoBuilder(int levels) : req(svo_request()), reducer(reduce_options_for(req, levels)) {}
  static StructureRequest svo_request() {
    StructureRequest r;
    r.formats = {Format::kSvo};
    return r;
  }
  Structure finish(int levels) {
    const Reducer::Result r = reducer.finish();
    EncodeInput in;
    in.grid.levels = levels;
    in.grid.size = 1;
    in.voxels = r.svo.voxels;
    return std::move(encode_all(r, in, req).front());
  }
};

ReferenceStorage measure_impl(const BrickProducer& produce_bricks, uint64_t voxels, int levels,
                              const std::filesystem::path& tmpdir, const ReferenceOptions& opt,
                              const Structure* given_svo) {
  if (levels < kMinLevels || levels > kMaxLevels) throw UsageError("reference storage: levels out of range");
  const int zstd_level = resolve_zstd_level(opt.zstd_level);
  init_openvdb();

  ReferenceStorage out;
  out.voxels = voxels;
  out.levels = levels;

  MaskGridBuilder vdb;
  std::optional<SvoBuilder> svo;
  if (!given_svo) svo.emplace(levels);
  const uint64_t max_code = (uint64_t{1} << (3 * levels - 6)) - 1;  // bricks of the 2^levels grid
  double vdb_s = 0, svo_s = 0;
  uint64_t stream_hash = 0;
  produce_bricks([&](std::span<const Brick> bricks) {
    if (!bricks.empty() && bricks.back().code > max_code)
      throw InputError("reference storage: a brick lies outside the 2^" + std::to_string(levels) + " grid");
    for (const Brick& b : bricks) stream_hash += brick_hash(b);
    auto t0 = Clock::now();
    vdb.add(bricks);
    vdb_s += seconds_since(t0);
    if (svo) {
      t0 = Clock::now();
      svo->reducer.consume(bricks);
      svo_s += seconds_since(t0);
    }
  });
  out.openvdb_build_s = vdb_s;
  try {
    measure_openvdb(vdb, voxels, stream_hash, tmpdir, opt, out);
  } catch (const openvdb::Exception& e) {  // e.g. an unwritable tmpdir
    throw Error(std::string("openvdb reference: ") + e.what());
  }

  if (svo) {
    const auto t0 = Clock::now();
    const Structure s = svo->finish(levels);
    out.svo_build_s = svo_s + seconds_since(t0);
    if (s.info().voxels != voxels)
      throw VerifyError("reference storage: the SVO holds " + std::to_string(s.info().voxels) + " voxels, expected " +
                        std::to_string(voxels));
    measure_svo_zstd(s, zstd_level, out);
  } else {
    measure_svo_zstd(*given_svo, zstd_level, out);
  }
  return out;
}

}  // namespace

nlohmann::json ReferenceStorage::to_json() const {
  return {
      {"openvdb_file_bits_per_voxel", openvdb_file_bits_per_voxel},
      {"openvdb_memory_bits_per_voxel", openvdb_memory_bits_per_voxel},
      {"svo_zstd_bits_per_voxel", svo_zstd_bits_per_voxel},
      {"svo_zstd_level", svo_zstd_level},
      {"voxels", voxels},
      {"levels", levels},
      {"openvdb_file_bytes", openvdb_file_bytes},
      {"openvdb_file_compression", openvdb_file_compression},
      {"openvdb_file_uncompressed_bytes", openvdb_file_uncompressed_bytes},
      {"openvdb_file_uncompressed_bits_per_voxel", openvdb_file_uncompressed_bits_per_voxel},
      {"openvdb_memory_bytes", openvdb_memory_bytes},
      {"openvdb_leaf_nodes", openvdb_leaf_nodes},
      {"openvdb_active_tiles", openvdb_active_tiles},
      {"openvdb_version", openvdb_version},
      {"svo_bytes", svo_bytes},
      {"svo_bits_per_voxel", svo_bits_per_voxel},
      {"svo_zstd_bytes", svo_zstd_bytes},
      {"zstd_version", zstd_version},
      {"timings_s",
       {{"openvdb_build", openvdb_build_s},
        {"openvdb_write", openvdb_write_s},
        {"openvdb_check", openvdb_check_s},
        {"svo_build", svo_build_s},
        {"svo_zstd", svo_zstd_s},
        {"svo_unzstd", svo_unzstd_s}}},
  };
}

void measure_svo_zstd(const Structure& svo, int level, ReferenceStorage& out) {
  if (svo.info().format != Format::kSvo) throw UsageError("measure_svo_zstd: the structure is not an svo");
  level = resolve_zstd_level(level);
  // The node data: the level byte streams after the header words (svo_layout.h).
  const std::span<const uint32_t> words = svo.words();
  const ssv_buf_t buf{words.data()};
  const uint64_t L = words.empty() ? 0 : svo_level_count(buf);
  uint64_t n = 0;
  for (uint64_t l = 0; l < L && 1 + l < words.size(); ++l) n += svo_level_bytes(buf, uint32_t(l));
  if (words.size() < 1 + L || n != svo.info().data_bytes || (words.size() - 1 - L) * 4 < n)
    throw FormatError("measure_svo_zstd: the svo buffer does not hold its recorded node data");
  const auto* src = reinterpret_cast<const uint8_t*>(words.data() + 1 + L);  // little-endian, as encode_svo packs it

  out.zstd_version = ZSTD_versionString();
  out.svo_bytes = n;
  out.svo_zstd_level = level;
  out.svo_bits_per_voxel = bits_per_voxel(n, svo.info().voxels);

  std::unique_ptr<ZSTD_CCtx, decltype(&ZSTD_freeCCtx)> cctx(ZSTD_createCCtx(), &ZSTD_freeCCtx);
  if (!cctx) throw Error("zstd: cannot create a compression context");
  ZSTD_CCtx_setParameter(cctx.get(), ZSTD_c_compressionLevel, level);
  std::vector<uint8_t> packed(ZSTD_compressBound(n));
  auto t0 = Clock::now();
  const size_t z = ZSTD_compress2(cctx.get(), packed.data(), packed.size(), src, n);
  out.svo_zstd_s = seconds_since(t0);
  if (ZSTD_isError(z)) throw Error(std::string("zstd: ") + ZSTD_getErrorName(z));
  out.svo_zstd_bytes = z;
  out.svo_zstd_bits_per_voxel = bits_per_voxel(z, svo.info().voxels);

  // Round trip.
  if (ZSTD_getFrameContentSize(packed.data(), z) != n)
    throw VerifyError("zstd round trip: the frame does not record the input size");
  std::vector<uint8_t> back(n);
  t0 = Clock::now();
  const size_t d = ZSTD_decompress(back.data(), back.size(), packed.data(), z);
  out.svo_unzstd_s = seconds_since(t0);
  if (ZSTD_isError(d) || d != n || (n && std::memcmp(back.data(), src, n) != 0))
    throw VerifyError("zstd round trip: the decompressed bytes differ from the svo node data");
}

ReferenceStorage measure_reference_storage(const BrickProducer& produce_bricks, uint64_t voxels, int levels,
                                           const std::filesystem::path& tmpdir, const ReferenceOptions& opt) {
  return measure_impl(produce_bricks, voxels, levels, tmpdir, opt, nullptr);
}

ReferenceStorage reference_storage(const Structure& svo_or_any, const std::filesystem::path& tmpdir,
                                   const ReferenceOptions& opt) {
  const StructureInfo& info = svo_or_any.info();
  const BrickProducer produce = [&](const BrickSink& sink) { decode_bricks(svo_or_any, sink); };
  return measure_impl(produce, info.voxels, info.levels, tmpdir, opt,
                      info.format == Format::kSvo ? &svo_or_any : nullptr);
}

}  // namespace ssv
