// Chunked, pipelined voxelization driver. Triangles are binned to cubic chunks of C^3
// voxels (C = 128 from 1K^3 on, 64 below: voxelize_chunk_bits) by the same scan at chunk
// granularity (candidates only: a superset of the chunks holding any of the triangle's
// voxels); the sorted bins are then processed chunk by chunk in Morton order, each chunk
// into a dense bitmap indexed by local voxel Morton code, whose non-zero 64-bit words are
// the chunk's bricks.
#include "builders/voxelize/voxelize.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "builders/voxelize/voxelize_triangle.h"
#include "common/errors.h"
#include "common/morton.h"

namespace ssv {
namespace {

struct BinEntry {
  uint64_t chunk;  // chunk Morton code
  uint32_t tri;
  friend bool operator<(const BinEntry& a, const BinEntry& b) {
    return a.chunk != b.chunk ? a.chunk < b.chunk : a.tri < b.tri;
  }
};

// A chunk's triangles are tris_[begin, next chunk's begin).
struct ChunkRange {
  uint64_t code;
  uint64_t begin;
};

// Runs fn(worker) on `threads` workers (the caller is worker 0); rethrows the first error.
template <class Fn>
void run_workers(int threads, Fn&& fn) {
  std::exception_ptr err;
  std::mutex mu;
  auto guarded = [&](int wi) {
    try {
      fn(wi);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu);
      if (!err) err = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(guarded, i);
  guarded(0);
  for (auto& t : pool) t.join();
  if (err) std::rethrow_exception(err);
}

bool finite_triangle(const GridTriangle& t) {
  for (const auto& p : t.v)
    for (double c : p)
      if (!std::isfinite(c)) return false;
  return true;
}

constexpr int kMaxChunkBits = 7;
constexpr uint32_t kMaxChunkSide = 1u << kMaxChunkBits;

// Per-worker chunk state: the dense bitmap, a summary of its non-zero words, and the
// per-axis local Morton tables.
struct ChunkWorker {
  int cbits = 0;  // log2(C)
  std::vector<uint64_t> words, summary;
  uint32_t tab[3][kMaxChunkSide];
  uint64_t umask[3][4][4];  // bits of local u-range [a, b] in a brick, per axis
  explicit ChunkWorker(int cb) : cbits(cb) {
    const size_t nwords = size_t{1} << std::max(0, 3 * cb - 6);
    words.assign(nwords, 0);
    summary.assign(std::max<size_t>(1, nwords / 64), 0);
    for (int a = 0; a < 3; ++a)
      for (uint32_t i = 0; i < kMaxChunkSide; ++i) tab[a][i] = static_cast<uint32_t>(morton_spread(i) << a);
    for (int a = 0; a < 3; ++a)
      for (uint32_t lo = 0; lo < 4; ++lo)
        for (uint32_t hi = 0; hi < 4; ++hi) {
          uint64_t m = 0;
          for (uint32_t x = lo; x <= hi; ++x) m |= uint64_t{1} << (morton_spread(x) << a);
          umask[a][lo][hi] = m;
        }
  }
};

// Sets the scan's voxels in a chunk bitmap (local Morton order) and marks the words.
struct ChunkSetter {
  uint64_t* words;
  uint64_t* summary;
  const uint32_t *tu, *tv, *tw;
  const uint64_t (*umask)[4];
  uint32_t mask;
  void col(int64_t iu, int64_t iv, int64_t k0, int64_t k1) {
    const uint32_t b = tu[static_cast<uint32_t>(iu) & mask] | tv[static_cast<uint32_t>(iv) & mask];
    for (int64_t k = k0; k <= k1; ++k) {
      const uint32_t idx = b | tw[static_cast<uint32_t>(k) & mask];
      const uint32_t wd = idx >> 6;
      words[wd] |= uint64_t{1} << (idx & 63);
      summary[wd >> 6] |= uint64_t{1} << (wd & 63);
    }
  }
  void urun(int64_t iu0, int64_t iu1, int64_t iv, int64_t k0, int64_t k1) {
    const uint32_t u0 = static_cast<uint32_t>(iu0) & mask, u1 = static_cast<uint32_t>(iu1) & mask;
    const uint32_t bv = tv[static_cast<uint32_t>(iv) & mask];
    for (int64_t k = k0; k <= k1; ++k) {
      const uint32_t vw = bv | tw[static_cast<uint32_t>(k) & mask];
      const uint32_t wbase = vw >> 6, lb = vw & 63;
      for (uint32_t u = u0; u <= u1;) {
        const uint32_t g1 = std::min(u1, u | 3u);
        const uint32_t wd = (tu[u] >> 6) | wbase;
        words[wd] |= umask[u & 3][g1 & 3] << lb;
        summary[wd >> 6] |= uint64_t{1} << (wd & 63);
        u = g1 + 1;
      }
    }
  }
};

class Voxelizer {
 public:
  void set_progress(VoxelizeProgress* p) { progress_ = p; }
  Voxelizer(const TriangleSoup& soup, const GridSpec& grid, int threads, int chunk_bits)
      : soup_(soup), grid_(grid), threads_(std::max(1, threads)) {
    if (grid.levels < kMinLevels || grid.levels > kMaxLevels)
      throw UsageError("voxelize: levels out of range");
    if (!(grid.size > 0) || !std::isfinite(grid.size)) throw UsageError("voxelize: bad grid size");
    if (chunk_bits < 2 || chunk_bits > kMaxChunkBits) throw UsageError("voxelize: chunk bits out of range");
    N_ = grid.resolution();
    cbits_ = std::min(chunk_bits, grid.levels);
    C_ = int64_t{1} << cbits_;
    NC_ = static_cast<int64_t>(N_ >> cbits_);
  }

  VoxelizeStats run(const BrickSink& sink) {
    bin();
    stats_.bin_entries = tris_.size();
    stats_.chunks = chunk_count();
    process(sink);
    return stats_;
  }

 private:
  void bin() {
    const size_t T = soup_.triangle_count();
    if (T > UINT32_MAX) throw LimitError("voxelize: more than 2^32-1 triangles");
    const size_t kBlock = 4096;
    const size_t nblocks = (T + kBlock - 1) / kBlock;
    std::vector<std::vector<BinEntry>> local(threads_);
    std::atomic<size_t> next{0};
    const double inv_c = 1.0 / static_cast<double>(C_);
    const vox::ClipBox clip{{0, 0, 0}, {NC_ - 1, NC_ - 1, NC_ - 1}};
    run_workers(threads_, [&](int wi) {
      auto& out = local[wi];
      vox::ScanSetup s;
      for (;;) {
        const size_t b = next.fetch_add(1);
        if (b >= nblocks) break;
        const size_t t1 = std::min(T, (b + 1) * kBlock);
        for (size_t t = b * kBlock; t < t1; ++t) {
          GridTriangle g = to_grid_space(soup_, t, grid_);
          if (!finite_triangle(g)) continue;
          for (auto& p : g.v)
            for (double& c : p) c *= inv_c;  // exact: C is a power of two
          vox::prepare_scan(vox::make_core(g), static_cast<double>(NC_), s);
          struct Binner {
            std::vector<BinEntry>& out;
            int U, V, W;
            uint32_t ti;
            void col(int64_t iu, int64_t iv, int64_t k0, int64_t k1) {
              uint32_t xyz[3];
              xyz[U] = static_cast<uint32_t>(iu);
              xyz[V] = static_cast<uint32_t>(iv);
              for (int64_t k = k0; k <= k1; ++k) {
                xyz[W] = static_cast<uint32_t>(k);
                out.push_back({morton_encode(xyz[0], xyz[1], xyz[2]), ti});
              }
            }
            void urun(int64_t iu0, int64_t iu1, int64_t iv, int64_t k0, int64_t k1) {
              for (int64_t iu = iu0; iu <= iu1; ++iu) col(iu, iv, k0, k1);
            }
          } binner{out, s.u, s.v, s.w, static_cast<uint32_t>(t)};
          vox::scan_triangle<false>(s, clip, binner);
        }
      }
    });
    size_t total = 0;
    for (auto& l : local) total += l.size();
    bins_.clear();
    bins_.reserve(total);
    for (auto& l : local) {
      bins_.insert(bins_.end(), l.begin(), l.end());
      std::vector<BinEntry>().swap(l);
    }
    std::sort(bins_.begin(), bins_.end());
    // The sorted bins live through the whole voxelization, beside the reducer's graphs
    // at their largest, so they shrink to a triangle index each (a quarter) and the
    // chunk codes.
    chunks_.clear();
    tris_.clear();
    tris_.reserve(bins_.size());
    for (size_t i = 0; i < bins_.size(); ++i) {
      if (i == 0 || bins_[i].chunk != bins_[i - 1].chunk) chunks_.push_back({bins_[i].chunk, i});
      tris_.push_back(bins_[i].tri);
    }
    chunks_.push_back({~uint64_t{0}, tris_.size()});  // sentinel: the end of the last chunk
    std::vector<BinEntry>().swap(bins_);
  }

  size_t chunk_count() const { return chunks_.size() - 1; }

  // Voxelizes chunk g into `out` (cleared first).
  void do_chunk(size_t g, ChunkWorker& cw, vox::ScanSetup& s, std::vector<Brick>& out) const {
    out.clear();
    const ChunkRange& ch = chunks_[g];
    const Coord3 cc = morton_decode(ch.code);
    const int64_t base[3] = {int64_t{cc.x} << cbits_, int64_t{cc.y} << cbits_, int64_t{cc.z} << cbits_};
    const vox::ClipBox clip{{base[0], base[1], base[2]}, {base[0] + C_ - 1, base[1] + C_ - 1, base[2] + C_ - 1}};
    const uint32_t mask = static_cast<uint32_t>(C_ - 1);
    uint64_t* words = cw.words.data();
    uint64_t* summary = cw.summary.data();
    const double extent = static_cast<double>(N_);
    for (size_t i = ch.begin; i < chunks_[g + 1].begin; ++i) {
      const GridTriangle g3 = to_grid_space(soup_, tris_[i], grid_);
      vox::prepare_scan(vox::make_core(g3), extent, s);
      ChunkSetter set{words, summary, cw.tab[s.u], cw.tab[s.v], cw.tab[s.w], cw.umask[s.u], mask};
      vox::scan_triangle<true>(s, clip, set);
    }
    const int shift = std::max(0, 3 * cbits_ - 6);
    const uint64_t code_base = ch.code << shift;
    for (size_t si = 0; si < cw.summary.size(); ++si) {
      uint64_t m = summary[si];
      summary[si] = 0;
      while (m) {
        const size_t wd = si * 64 + static_cast<size_t>(std::countr_zero(m));
        m &= m - 1;
        out.push_back({code_base | wd, words[wd]});
        words[wd] = 0;
      }
    }
  }

  void consume(size_t g, const std::vector<Brick>& bricks, const BrickSink& sink) {
    if (progress_) {
      progress_->chunks_done = g + 1;
      progress_->chunks_total = chunk_count();
      progress_->entries_done = chunks_[g + 1].begin;
      progress_->entries_total = tris_.size();
    }
    if (bricks.empty()) return;
    stats_.bricks += bricks.size();
    for (const Brick& b : bricks) stats_.voxels += static_cast<uint64_t>(std::popcount(b.bits));
    sink(std::span<const Brick>(bricks.data(), bricks.size()));
  }

  void process(const BrickSink& sink) {
    const size_t M = chunk_count();
    if (M == 0) return;
    if (threads_ == 1) {
      ChunkWorker cw(cbits_);
      vox::ScanSetup s;
      std::vector<Brick> out;
      for (size_t g = 0; g < M; ++g) {
        do_chunk(g, cw, s, out);
        consume(g, out, sink);
      }
      return;
    }
    // Sliding window of W chunk outputs: workers voxelize chunk g once g < consumed + W;
    // the caller sinks chunks in order and helps voxelize while the next one is not ready.
    const size_t W = static_cast<size_t>(std::max(64, 16 * threads_));
    struct Slot {
      std::vector<Brick> bricks;
      std::atomic<uint64_t> ready{~uint64_t{0}};  // index of the chunk held, or ~0
    };
    std::vector<Slot> slots(W);
    std::atomic<size_t> next{0};
    std::atomic<size_t> consumed{0};
    std::atomic<bool> abort{false};
    std::exception_ptr err;
    std::mutex err_mu;
    auto fail = [&](std::exception_ptr e) {
      {
        std::lock_guard<std::mutex> lock(err_mu);
        if (!err) err = e;
      }
      abort.store(true);
      consumed.store(M + W);  // releases window waits
      consumed.notify_all();
      for (auto& sl : slots) {
        sl.ready.store(~uint64_t{1});
        sl.ready.notify_all();
      }
    };
    auto work_one = [&](size_t g, ChunkWorker& cw, vox::ScanSetup& s) {
      Slot& sl = slots[g % W];
      do_chunk(g, cw, s, sl.bricks);
      sl.ready.store(g, std::memory_order_release);
      sl.ready.notify_all();
    };
    auto worker = [&]() {
      try {
        ChunkWorker cw(cbits_);
        vox::ScanSetup s;
        for (;;) {
          if (abort.load()) return;
          const size_t g = next.fetch_add(1);
          if (g >= M) return;
          size_t c = consumed.load(std::memory_order_acquire);
          while (g >= c + W && !abort.load()) {
            consumed.wait(c);
            c = consumed.load(std::memory_order_acquire);
          }
          if (abort.load()) return;
          work_one(g, cw, s);
        }
      } catch (...) {
        fail(std::current_exception());
      }
    };
    std::vector<std::thread> pool;
    for (int i = 1; i < threads_; ++i) pool.emplace_back(worker);
    try {
      ChunkWorker cw(cbits_);
      vox::ScanSetup s;
      for (size_t g = 0; g < M && !abort.load(); ++g) {
        Slot& sl = slots[g % W];
        for (;;) {
          const uint64_t r = sl.ready.load(std::memory_order_acquire);
          if (r == g || abort.load()) break;
          size_t h = next.load();
          if (h < M && h < g + W) {
            if (next.compare_exchange_weak(h, h + 1)) work_one(h, cw, s);
            continue;
          }
          sl.ready.wait(r, std::memory_order_acquire);
        }
        if (abort.load()) break;
        consume(g, sl.bricks, sink);
        consumed.store(g + 1, std::memory_order_release);
        consumed.notify_all();
      }
    } catch (...) {
      fail(std::current_exception());
    }
    if (abort.load()) {  // wake any worker still waiting on the window
      consumed.store(M + W);
      consumed.notify_all();
    }
    for (auto& t : pool) t.join();
    if (err) std::rethrow_exception(err);
  }

  const TriangleSoup& soup_;
  const GridSpec& grid_;
  int threads_;
  uint64_t N_ = 0;
  int cbits_ = 0;
  int64_t C_ = 0, NC_ = 0;
  std::vector<BinEntry> bins_;  // during binning only
  std::vector<uint32_t> tris_;
  std::vector<ChunkRange> chunks_;
  VoxelizeStats stats_;
  VoxelizeProgress* progress_ = nullptr;
};

}  // namespace

int voxelize_chunk_bits(int levels) { return levels >= kLargeChunkLevels ? 7 : 6; }

VoxelizeStats voxelize(const TriangleSoup& soup, const GridSpec& grid, int threads, const BrickSink& sink,
                       VoxelizeProgress* progress) {
  return voxelize_with_chunk_bits(soup, grid, threads, voxelize_chunk_bits(grid.levels), sink, progress);
}

VoxelizeStats voxelize_with_chunk_bits(const TriangleSoup& soup, const GridSpec& grid, int threads, int chunk_bits,
                                       const BrickSink& sink, VoxelizeProgress* progress) {
  Voxelizer v(soup, grid, threads, chunk_bits);
  v.set_progress(progress);
  return v.run(sink);
}

}  // namespace ssv
