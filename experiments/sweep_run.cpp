#include <algorithm>
#include <cctype>
#include <cmath>
#include <chrono>
#include <ctime>
#include <thread>
#include <tuple>
#include <cstdio>
#include <map>
#include <set>

#include "builders/mesh/scene_load.h"
#include "builders/voxelize/voxelize.h"
#include "common/atomic_file.h"
#include "common/errors.h"
#include "common/machine.h"
#include "common/version.h"
#include "experiments/code_version.h"
#include "experiments/reference_storage.h"
#include "raytrace/accuracy/accuracy.h"
#include "raytrace/accuracy/embree_scene.h"
#include "experiments/sweep.h"
#include "raytrace/render/render.h"
#include "raytrace/render/render_gl.h"
#include "structures/decode.h"
#include "structures/encode_all.h"
#include "structures/structure_file.h"

namespace ssv {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
// CPU time (user + system) of the process, all threads, and of the calling thread: what
// the work itself took, without the time other processes had the cores.
double clock_seconds(clockid_t c) {
  timespec ts{};
  clock_gettime(c, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}
double cpu_seconds() { return clock_seconds(CLOCK_PROCESS_CPUTIME_ID); }
double thread_cpu_seconds() { return clock_seconds(CLOCK_THREAD_CPUTIME_ID); }


// What a cached structure is: the options that change its bytes.
std::string cache_name(const RunSpec& r) {
  std::string n = format_name(r.format);
  if (format_reads_matching(r.format)) n += std::string("-") + matching_name(r.matching);
  if (format_reads_ordering(r.format)) n += std::string("-") + ordering_name(*r.ordering);
  if (format_reads_compaction(r.format)) n += r.compaction ? "-pc" : "-nopc";
  if (format_reads_leaf_size(r.format)) n += "-leaf" + std::to_string(leaf_side(r.leaf));
  return n;
}

// A fixed pure-CPU workload that shares no code with the project (xorshift, sort and a
// hash over 4 Mi words), timed in the same process as the builds and traces: throughput
// is compared across runs and machines as a ratio to it, so a slowdown of the project's
// own code is not hidden by the calibration slowing down with it.
struct Calibration {
  std::vector<double> wall, cpu;
};
Calibration calibration_seconds(int repeats) {
  Calibration c;
  for (int i = 0; i < repeats; ++i) {
    const auto t = Clock::now();
    const double c0 = cpu_seconds();
    std::vector<uint64_t> v(size_t(1) << 22);
    uint64_t s = 0x9E3779B97F4A7C15ull;
    for (auto& x : v) {
      s ^= s << 13, s ^= s >> 7, s ^= s << 17;
      x = s;
    }
    std::sort(v.begin(), v.end());
    uint64_t h = 0;
    for (uint64_t x : v) h = (h ^ x) * 0x100000001B3ull;
    if (h == 0) throw Error("calibration workload failed");
    c.wall.push_back(since(t));
    c.cpu.push_back(cpu_seconds() - c0);
  }
  return c;
}

// Peak RSS of one (scene, levels) group: Linux resets a process's high-water mark (VmHWM)
// when 5 is written to /proc/self/clear_refs. Where that fails, the records hold the
// process's peak so far (getrusage) and say so ("peak_rss_scope": "process").
bool reset_peak_rss() {
  std::FILE* f = std::fopen("/proc/self/clear_refs", "w");
  if (!f) return false;
  const bool ok = std::fputs("5", f) >= 0;
  return std::fclose(f) == 0 && ok;
}

uint64_t group_peak_rss_bytes(bool reset_ok) {
  if (reset_ok)
    if (std::FILE* f = std::fopen("/proc/self/status", "r")) {
      char line[256];
      unsigned long long kb = 0;
      bool found = false;
      while (!found && std::fgets(line, sizeof line, f)) found = std::sscanf(line, "VmHWM: %llu kB", &kb) == 1;
      std::fclose(f);
      if (found) return uint64_t(kb) * 1024;
    }
  return peak_rss_bytes();
}

struct Scene {
  std::string key;  // content hash of the input, for the cache
  SceneInfo info;
  std::optional<TriangleSoup> soup;
};

Scene open_scene(const std::string& spec, const fs::path& data_root) {
  Scene sc;
  if (spec.rfind("proc:", 0) == 0) {
    sc.soup = load_scene(spec, data_root, &sc.info);
    uint64_t h = fnv1a64(sc.soup->vertices.data(), sc.soup->vertices.size() * sizeof(sc.soup->vertices[0]));
    h = fnv1a64(sc.soup->triangles.data(), sc.soup->triangles.size() * sizeof(sc.soup->triangles[0]), h);
    sc.key = hex64(h);
    return sc;
  }
  fs::path p = spec;
  if (!fs::exists(p) && p.is_relative() && !data_root.empty()) p = data_root / p;
  sc.key = sha256_of_bytes(read_file(p)).substr(0, 16);
  return sc;
}

std::string slug(const std::string& spec) {
  std::string s;
  for (char c : fs::path(spec).filename().string()) s += std::isalnum((unsigned char)c) ? c : '_';
  return s;
}

class Progress {
 public:
  Progress(bool on, size_t total) : on_(on), total_(total), start_(Clock::now()) {}
  void show(size_t done, const std::string& what) {
    if (!on_) return;
    const double el = since(start_);
    const double eta = done ? el / double(done) * double(total_ - done) : 0;
    std::fprintf(stderr, "\r[%zu/%zu] %-60.60s elapsed %5.0fs, left ~%5.0fs", done, total_, what.c_str(), el, eta);
    std::fflush(stderr);
  }
  void end() {
    if (on_) std::fprintf(stderr, "\n");
  }

 private:
  bool on_;
  size_t total_;
  Clock::time_point start_;
};

std::string describe(const RunSpec& r) {
  std::string d = r.scene + " L" + std::to_string(r.levels) + " " + cache_name(r);
  if (r.placement != RootPlacement::kCentred) d += std::string(" ") + placement_name(r.placement);
  if (r.trace) d += " " + r.trace->backend + ":" + r.trace->camera;
  return d;
}

// Wall and CPU seconds of the stages of one build of a group, per structure.
struct StageTimes {
  double read = 0, vox = 0, reduce = 0, encode = 0;
  double total() const { return read + vox + reduce + encode; }
};
struct BuiltOne {
  std::vector<StageTimes> wall, cpu;  // every build of the group, the warm-up first where there is one
  uint64_t hash = 0;                  // content hash of the first build's structure
};

nlohmann::json stage_json(const StageTimes& t) {
  return {{"read", t.read}, {"voxelize", t.vox}, {"reduce", t.reduce}, {"encode", t.encode}, {"total", t.total()}};
}

// Medians over the timed builds (`timings_s`, `cpu_s`) and every timed build raw.
void put_stage_times(nlohmann::json& meta, const std::vector<StageTimes>& wall, const std::vector<StageTimes>& cpu,
                     size_t first_timed) {
  for (const auto& [key, raw_key, v] : {std::tuple{"timings_s", "timings_raw_s", &wall}, std::tuple{"cpu_s", "cpu_raw_s", &cpu}}) {
    nlohmann::json med = nlohmann::json::object(), raw = nlohmann::json::object();
    for (const char* f : {"read", "voxelize", "reduce", "encode", "total"}) {
      std::vector<double> xs;
      for (size_t i = first_timed; i < v->size(); ++i) xs.push_back(stage_json((*v)[i])[f].get<double>());
      med[f] = median(xs);
      raw[f] = xs;
    }
    meta[key] = med;
    meta[raw_key] = raw;
  }
  if (first_timed) meta["warmup_timings_s"] = stage_json(wall.front());
}

// Builds every structure of `need` for one (scene, levels) into dir, with one pass over
// the voxels that feeds one reducer per matching. The voxelization is cached too (up to
// cache_voxels), as the pointerless SVO (it decodes to exactly the voxelizer's bricks),
// so a later sweep asking for new options of the same scene skips reading and voxelizing.
// The whole group build is repeated (Repeats): the first build writes the structures, every
// later one must reproduce each structure's content hash.
void build_group(Scene& sc, const std::string& spec, int levels, RootPlacement placement, const std::vector<RunSpec>& need,
                 const fs::path& dir,
                 const fs::path& data_root, int threads, bool cache_voxels, bool force, const Repeats& repeats) {
  fs::create_directories(dir);
  const bool group_rss = reset_peak_rss();
  const fs::path vox_file = dir / "svo.ssv";
  const bool have_vox = !force && fs::exists(vox_file) && fs::exists(dir / "svo.json");
  nlohmann::json base;
  std::optional<Structure> vox;
  if (have_vox) {
    vox = load_structure(vox_file);
    base = nlohmann::json::parse(read_file(dir / "svo.json"));
  }
  // One reducer per matching (the plain graph and the SVO ride along the first).
  std::map<Matching, std::vector<RunSpec>> by_matching;
  for (const RunSpec& r : need) by_matching[format_reads_matching(r.format) ? r.matching : Matching::kExact].push_back(r);
  const bool write_vox_cache = !vox && cache_voxels;
  std::map<std::string, BuiltOne> built;  // by cache name
  std::map<std::string, uint64_t> svo_nodes;
  nlohmann::json input;
  // One build of the whole group; `first`: the one that checks, writes and caches.
  auto one_build = [&](bool first) {
    struct Pass {
      std::vector<RunSpec> runs;
      StructureRequest req;
      std::unique_ptr<Reducer> red;
      double t_sink = 0, c_sink = 0;  // wall and CPU time inside this reduction while the voxels stream in
    };
    std::vector<Pass> passes;
    for (auto& [m, runs] : by_matching) {
      Pass p;
      p.runs = runs;
      p.req.matching = m;
      p.req.formats.clear();
      for (const RunSpec& r : runs)
        if (std::find(p.req.formats.begin(), p.req.formats.end(), r.format) == p.req.formats.end())
          p.req.formats.push_back(r.format);
      const bool has_svo = std::find(p.req.formats.begin(), p.req.formats.end(), Format::kSvo) != p.req.formats.end();
      if (first && passes.empty() && write_vox_cache && !has_svo) p.req.formats.push_back(Format::kSvo);
      p.red = std::make_unique<Reducer>(reduce_options_for(p.req, levels));
      passes.push_back(std::move(p));
    }
    const auto t0 = Clock::now();
    const double c0 = cpu_seconds();
    double t_read = 0, c_read = 0;
    // Every structure is checked lossless against the stream it was built from: equal
    // 64-bit hashes of the brick streams (codes and bits) before it is cached.
    uint64_t stream_hash = 0xCBF29CE484222325ull;
    double t_hash = 0, c_hash = 0;
    auto consume = [&](std::span<const Brick> b) {
      auto ts = Clock::now();
      double cs = thread_cpu_seconds();
      stream_hash = fnv1a64(b.data(), b.size() * sizeof(Brick), stream_hash);
      t_hash += since(ts);
      c_hash += thread_cpu_seconds() - cs;
      for (Pass& p : passes) {
        ts = Clock::now();
        cs = thread_cpu_seconds();
        p.red->consume(b);
        p.t_sink += since(ts);
        p.c_sink += thread_cpu_seconds() - cs;
      }
    };
    GridSpec grid;
    if (vox) {
      grid = vox->info().grid;
      decode_bricks(*vox, consume);
    } else {
      // A repeat reads a mesh file again (a procedural scene is made once, by open_scene).
      if (!first && spec.rfind("proc:", 0) != 0) sc.soup.reset();
      if (!sc.soup) sc.soup = load_scene(spec, data_root, &sc.info);
      t_read = since(t0);
      c_read = cpu_seconds() - c0;
      std::array<double, 3> lo, hi;
      sc.soup->bounds(lo, hi);
      grid = grid_for_bounds(lo, hi, levels, placement);
      voxelize(*sc.soup, grid, threads, consume);
    }
    double t_vox = since(t0) - t_read - t_hash, c_vox = cpu_seconds() - c0 - c_read - c_hash;
    for (const Pass& p : passes) t_vox -= p.t_sink, c_vox -= p.c_sink;
    if (first)
      input = vox ? base["input"]
                  : nlohmann::json{{"spec", spec}, {"path", sc.info.resolved}, {"sha256", sc.info.sha256},
                                   {"triangles", sc.info.triangles}, {"degenerate_triangles", sc.info.degenerate}};
    for (Pass& p : passes) {
      const auto t1 = Clock::now();
      const double c1 = cpu_seconds();
      auto result = p.red->finish();
      p.red.reset();
      const double t_reduce = p.t_sink + since(t1), c_reduce = p.c_sink + cpu_seconds() - c1;
      // The first build checks each structure against the stream it was built from and
      // writes it; a repeat must reproduce its content hash.
      auto store = [&](const Structure& st, const std::string& name, double t_enc, double c_enc) {
        BuiltOne& b = built[name];
        b.wall.push_back({t_read, t_vox, t_reduce, t_enc});
        b.cpu.push_back({c_read, c_vox, c_reduce, c_enc});
        const uint64_t ch = content_hash(st);
        if (!first) {
          if (ch != b.hash)
            throw VerifyError(spec + " L" + std::to_string(levels) + ": " + name +
                              " is not byte-identical across repeated builds (content hash " + hex64(ch) + ", first " +
                              hex64(b.hash) + ")");
          return;
        }
        b.hash = ch;
        uint64_t h = 0xCBF29CE484222325ull;
        decode_bricks(st, [&](std::span<const Brick> x) { h = fnv1a64(x.data(), x.size() * sizeof(Brick), h); });
        if (h != stream_hash)
          throw VerifyError(spec + " L" + std::to_string(levels) + ": " + name + " does not decode to the voxels it was built from");
        write_structure(dir / (name + ".ssv"), st);
        // The pointerless SVO's size is its node count (one byte each), known without
        // writing it: Table 2's SVO row where the SVO itself is too large to store.
        svo_nodes[name] = result.svo.total();
      };
      // Encode (and, the first time, write) each structure with the options of the runs that need it.
      std::set<std::string> written;
      for (const RunSpec& r : p.runs) {
        const std::string name = cache_name(r);
        if (written.count(name)) continue;
        written.insert(name);
        StructureRequest one = p.req;
        one.formats = {r.format};
        one.encode.ordering = r.ordering.value_or(Ordering::kRefs);
        one.encode.compact_pointers = r.compaction;
        one.encode.leaf = r.leaf;
        const auto te = Clock::now();
        const double ce = cpu_seconds();
        const auto st = encode_all(result, EncodeInput{grid, result.svo.voxels, threads}, one);
        store(st[0], name, since(te), cpu_seconds() - ce);
      }
      if (first && &p == &passes.front() && write_vox_cache && !written.count("svo")) {
        // The voxelization cache, written even when no run asked for the SVO.
        StructureRequest v = p.req;
        v.formats = {Format::kSvo};
        const auto te = Clock::now();
        const double ce = cpu_seconds();
        const auto st = encode_all(result, EncodeInput{grid, result.svo.voxels, threads}, v);
        store(st[0], "svo", since(te), cpu_seconds() - ce);
      }
    }
    return since(t0);
  };
  const double first_s = one_build(true);
  // A short first build is a warm-up; a long one is the first timed build.
  const bool warmup = repeats.warmup && first_s < Repeats::kWarmupBuildSeconds;
  const int timed = repeats.builds > 0 ? repeats.builds
                                       : first_s < Repeats::kWarmupBuildSeconds ? Repeats::kAutoBuilds : 1;
  for (int i = warmup ? 0 : 1; i < timed; ++i) one_build(false);
  for (const auto& [name, b] : built) {
    // The cache-only SVO is built once: its one build is its timing.
    const size_t first_timed = warmup && b.wall.size() > 1 ? 1 : 0;
    nlohmann::json meta = {
        {"input", input},
        {"voxelization_from_cache", bool(vox)},
        {"matchings_in_pass", by_matching.size()},
        {"svo_nodes", svo_nodes[name]},
        {"verified_lossless", true},
        {"repeats", {{"timed_builds", b.wall.size() - first_timed}, {"warmup", first_timed == 1},
                     {"byte_identical", true}}},
        {"peak_rss_bytes", group_peak_rss_bytes(group_rss)},
        {"peak_rss_scope", group_rss ? "group" : "process"},
        {"threads", threads},
        {"git_revision", git_revision()}};
    put_stage_times(meta, b.wall, b.cpu, first_timed);
    write_file_atomic(dir / (name + ".json"), meta.dump(2));
  }
}

RenderRequest trace_request(const RunSpec& r, const std::string& views, int threads) {
  RenderRequest req;
  req.width = r.trace->width;
  req.height = r.trace->height;
  req.frames = r.trace->frames;
  req.shadows = r.trace->shadows;
  req.threads = threads;
  req.view = named_view(r.scene, r.trace->camera, views);
  return req;
}

// A view that mostly misses the scene, or whose light is walled off, times the background
// and the sky rather than the traversal: refused, not recorded as a benchmark.
void refuse_unfit_view(const RunSpec& r, const RenderOutput& o) {
  const double hit = hit_fraction(o), lit = lit_fraction(o);
  if (hit >= kMinViewHitFraction && (!r.trace->shadows || lit >= kMinViewLitFraction)) return;
  char b[160];
  std::snprintf(b, sizeof b, "%.1f %% of pixels hit (%.0f %% needed), %.1f %% of those lit (%.0f %% needed)", 100 * hit,
                100 * kMinViewHitFraction, 100 * lit, 100 * kMinViewLitFraction);
  throw InputError(r.scene + " L" + std::to_string(r.levels) + " camera '" + r.trace->camera + "': " + b +
                   ": the view is unfit for benchmarking; aim it at the scene, with its light where it reaches "
                   "the surfaces seen (raytrace/views/<scene>.json)");
}

// The frames of one traced run, timed interleaved with the other structures of its view.
struct TracedRun {
  View view;         // the camera and light traced, recorded with the run
  RenderOutput out;  // the image and counts of its last frame; frame_seconds: every timed frame
  std::vector<double> cpu, warmup;
  std::vector<std::string> order;  // the run ids of one round
  size_t position = 0;
};

// Every traced run of a group that shares a view (backend, camera, image, shadows and
// frames) is traced in rounds, one frame of each structure per round: A B C A B C ...
// after one warm-up round, on the same rays, so that frame k of A and frame k of B are a
// pair measured under the same machine state. A GL frame is a render of its own (context
// and upload each time), so with warm-ups on each such call renders a warm-up frame first.
// Every frame of a structure must find the same hit voxels.
std::map<std::string, TracedRun> trace_interleaved(const std::vector<RunSpec>& runs, const fs::path& dir,
                                                   const std::string& views, int threads, bool warmup) {
  std::map<std::string, std::vector<const RunSpec*>> by_view;
  std::vector<std::string> view_order;
  for (const RunSpec& r : runs) {
    if (!r.trace) continue;
    const std::string k = r.config_json()["trace"].dump();
    if (!by_view.count(k)) view_order.push_back(k);
    by_view[k].push_back(&r);
  }
  std::map<std::string, TracedRun> out;
  for (const std::string& k : view_order) {
    const auto& rs = by_view[k];
    std::vector<Structure> ss;
    for (const RunSpec* r : rs) ss.push_back(load_structure(dir / (cache_name(*r) + ".ssv")));
    const std::string backend = rs.front()->trace->backend;
    RenderRequest req = trace_request(*rs.front(), views, threads);
    const int frames = req.frames;
    req.frames = backend == "gl" && warmup ? 2 : 1;
    std::vector<TracedRun*> t;
    std::vector<std::string> order;
    for (const RunSpec* r : rs) order.push_back(r->run_id());
    for (size_t i = 0; i < rs.size(); ++i) {
      TracedRun& x = out[order[i]];
      x.order = order;
      x.position = i;
      x.view = req.view;
      t.push_back(&x);
    }
    // The CPU start pass's setup (the splat's node boxes, or the beam's pyramid), once per
    // structure and view group: each frame below is a render of its own, and would build
    // it again inside its CPU time (conference 64K^3: 4.7 s against a 0.27 s frame).
    std::vector<std::shared_ptr<const StartPassSetup>> setups(ss.size());
    if (backend == "cpu")
      for (size_t i = 0; i < ss.size(); ++i)
        setups[i] = std::make_shared<const StartPassSetup>(start_pass_setup(ss[i], req.beam, req.splat));
    std::vector<uint64_t> hash(rs.size());
    std::vector<std::vector<double>> secs(rs.size());
    auto frame = [&](size_t i, bool timed) {
      req.setup = setups[i];
      const double c0 = cpu_seconds();
      RenderOutput o = backend == "gl" ? render_gl(ss[i], req) : render_cpu(ss[i], req);
      const double c = cpu_seconds() - c0;
      if (o.bound_reached) throw Error("a ray reached the traversal's iteration bound");
      if (!hash[i]) refuse_unfit_view(*rs[i], o);
      const uint64_t h = hit_voxel_hash(o.hits);
      if (!hash[i]) hash[i] = h;
      if (h != hash[i]) throw VerifyError(describe(*rs[i]) + ": frames of one view found different hit voxels");
      if (!timed) return t[i]->warmup.push_back(o.frame_seconds.back());
      secs[i].push_back(o.frame_seconds.back());
      t[i]->cpu.push_back(c);
      t[i]->out = std::move(o);
    };
    if (warmup)
      for (size_t i = 0; i < ss.size(); ++i) frame(i, false);
    for (int f = 0; f < frames; ++f)
      for (size_t i = 0; i < ss.size(); ++i) frame(i, true);
    for (size_t i = 0; i < ss.size(); ++i) {
      t[i]->out.frame_seconds = secs[i];
      t[i]->out.wall_seconds.clear();
    }
  }
  return out;
}

nlohmann::json trace_record(const TracedRun& t) {
  const RenderOutput& o = t.out;
  if (o.bound_reached) throw Error("a ray reached the traversal's iteration bound");
  const double med = median(o.frame_seconds);
  return {{"backend", o.backend},
          {"device", o.device},
          {"driver", o.driver},
          {"clock", o.clock},
          {"frame_seconds", o.frame_seconds},
          {"frame_cpu_seconds", t.cpu},
          {"warmup_frame_seconds", t.warmup},
          {"interleaved", {{"runs", t.order}, {"position", t.position}}},
          {"median_frame_seconds", med},
          {"fps", med > 0 ? 1 / med : 0.0},
          {"rays_per_second", med > 0 ? double(o.primary_rays + o.shadow_rays) / med : 0.0},
          {"primary_rays", o.primary_rays},
          {"shadow_rays", o.shadow_rays},
          {"hit_pixels", o.hit_pixels},
          {"lit_pixels", o.lit_pixels},
          {"hit_fraction", hit_fraction(o)},
          {"lit_fraction", o.shadow_rays ? nlohmann::json(lit_fraction(o)) : nlohmann::json()},
          {"view", {{"eye", t.view.eye}, {"target", t.view.target}, {"up", t.view.up}, {"fov", t.view.fov_y_deg},
                    {"light", t.view.light}, {"interior", t.view.interior}}},
          {"start_pass", start_pass_name(o)},
          {"beam", beam_json(o)},
          {"beam_setup_seconds", o.beam_setup_seconds},
          {"splat_setup_seconds", o.splat_setup_seconds},
          {"splat_visits", o.splat_visits},
          {"hit_voxel_hash", hex64(hit_voxel_hash(o.hits))}};
}

}  // namespace

double group_cost(const std::vector<RunSpec>& group) {
  if (group.empty()) return 0;
  std::set<Matching> passes;
  for (const RunSpec& r : group) passes.insert(format_reads_matching(r.format) ? r.matching : Matching::kExact);
  return std::ldexp(double(passes.size()), 2 * group.front().levels);  // passes x 4^levels
}

std::vector<size_t> shard_runs(const SweepConfig& cfg, int index, int count) {
  if (count < 1 || index < 0 || index >= count) throw UsageError("--shard i/n needs 0 <= i < n");
  // (scene, levels, placement) groups in config order.
  std::vector<std::vector<size_t>> groups;
  std::map<GroupKey, size_t> slot;
  for (size_t i = 0; i < cfg.runs.size(); ++i) {
    const GroupKey k = group_key(cfg.runs[i]);
    auto [it, fresh] = slot.emplace(k, groups.size());
    if (fresh) groups.emplace_back();
    groups[it->second].push_back(i);
  }
  std::vector<double> cost(groups.size());
  for (size_t g = 0; g < groups.size(); ++g) {
    std::vector<RunSpec> runs;
    for (size_t i : groups[g]) runs.push_back(cfg.runs[i]);
    cost[g] = group_cost(runs);
  }
  std::vector<size_t> by_cost(groups.size());
  for (size_t g = 0; g < by_cost.size(); ++g) by_cost[g] = g;
  std::stable_sort(by_cost.begin(), by_cost.end(), [&](size_t a, size_t b) { return cost[a] > cost[b]; });
  std::vector<double> load(size_t(count), 0.0);
  std::vector<char> mine(groups.size(), 0);
  for (size_t g : by_cost) {
    const size_t s = size_t(std::min_element(load.begin(), load.end()) - load.begin());  // first of the least loaded
    load[s] += cost[g];
    mine[g] = s == size_t(index);
  }
  std::vector<size_t> out;
  for (size_t g = 0; g < groups.size(); ++g)
    if (mine[g]) out.insert(out.end(), groups[g].begin(), groups[g].end());
  std::sort(out.begin(), out.end());
  return out;
}

SweepSummary run_sweep(const SweepConfig& cfg, const SweepOptions& opt) {
  const auto t_start = Clock::now();
  const std::vector<size_t> shard = shard_runs(cfg, opt.shard_index, opt.shard_count);
  const int threads = cfg.threads > 0 ? cfg.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  SweepSummary sum;
  std::vector<RunSpec> mine;
  for (size_t i : shard) mine.push_back(cfg.runs[i]);
  sum.runs = mine.size();
  const fs::path records = opt.out / "records";
  std::vector<RunSpec> todo;
  for (const RunSpec& r : mine) {
    const fs::path f = records / (r.run_id() + ".json");
    bool done = false;
    if (!opt.force && fs::exists(f)) {
      try {
        done = nlohmann::json::parse(read_file(f)).value("schema_version", 0) == 1;
      } catch (const std::exception&) {
        done = false;  // unreadable: redo it
      }
    }
    if (opt.dry_run) std::printf("%s %-5s %s\n", r.run_id().c_str(), done ? "done" : "todo", describe(r).c_str());
    if (done)
      ++sum.done_before;
    else
      todo.push_back(r);
  }
  if (opt.dry_run || todo.empty()) {
    sum.seconds = since(t_start);
    return sum;
  }
  fs::create_directories(records);
  const Calibration calibration = calibration_seconds(cfg.repeats.calibrations);
  const nlohmann::json machine = to_json(machine_info());
  Progress progress(opt.progress, todo.size());
  size_t n_done = 0;
  // Group by (scene, levels, placement), keeping the config order inside each group.
  std::vector<GroupKey> order;
  std::map<GroupKey, std::vector<RunSpec>> groups;
  for (const RunSpec& r : todo) {
    const GroupKey k = group_key(r);
    if (!groups.count(k)) order.push_back(k);
    groups[k].push_back(r);
  }
  for (const auto& k : order) {
    const auto& runs = groups[k];
    Scene sc = open_scene(k.scene, opt.data_root);
    // The code part of the key hashes each stage's sources (experiments/code_version.h):
    // structures and voxels cached by other code are never reused.
    // std::string("L"), not "L" + ...: GCC 12 warns -Wrestrict on operator+(const char*, string&&)
    // (a false positive, GCC bug 105329).
    const fs::path dir = opt.out / "cache" / (slug(k.scene) + "-" + sc.key + "-" + build_code_key(build_code_versions())) /
                         (std::string("L") + std::to_string(k.levels) +
                          (k.placement == RootPlacement::kCentred ? "" : std::string("-") + placement_name(k.placement)));
    std::vector<RunSpec> need;
    std::set<std::string> names;
    for (const RunSpec& r : runs) {
      const std::string n = cache_name(r);
      if (names.insert(n).second && (opt.force || !fs::exists(dir / (n + ".ssv")) || !fs::exists(dir / (n + ".json"))))
        need.push_back(r);
    }
    std::set<std::string> built;
    if (!need.empty()) {
      progress.show(n_done, "building " + k.scene + " L" + std::to_string(k.levels));
      build_group(sc, k.scene, k.levels, k.placement, need, dir, opt.data_root, threads, k.levels <= cfg.voxel_cache_max_levels, opt.force,
                  cfg.repeats);
      ++sum.builds;
      for (const RunSpec& r : need) built.insert(cache_name(r));
    }
    progress.show(n_done, "tracing " + k.scene + " L" + std::to_string(k.levels));
    const std::map<std::string, TracedRun> traced = trace_interleaved(runs, dir, cfg.views_json, threads, cfg.repeats.warmup);
    std::unique_ptr<EmbreeScene> mesh;  // ground truth, built once per group when asked for
    for (const RunSpec& r : runs) {
      progress.show(n_done, describe(r));
      const std::string n = cache_name(r);
      const Structure s = load_structure(dir / (n + ".ssv"));
      const nlohmann::json meta = nlohmann::json::parse(read_file(dir / (n + ".json")));
      const StructureInfo& i = s.info();
      nlohmann::json rec;
      rec["schema_version"] = 1;
      rec["kind"] = "sweep_run";
      rec["run_id"] = r.run_id();
      rec["sweep"] = cfg.name;
      rec["config"] = r.config_json();
      rec["tool"] = {{"name", "ssvdag"}, {"version", project_version()}, {"git_revision", git_revision()}};
      rec["machine"] = machine;
      rec["input"] = meta["input"];
      rec["voxels"] = i.voxels;
      rec["structure"] = {{"nodes", i.nodes()},
                          {"nodes_per_level", i.nodes_per_level},
                          {"bytes", i.data_bytes},
                          {"mib", i.mib()},
                          {"bits_per_voxel", i.bits_per_voxel()},
                          {"leaf_size", !format_reads_leaf_size(i.format) ? nlohmann::json() : nlohmann::json(leaf_side(i.leaf))},
                          {"content_hash", hex64(content_hash(s))}};
      const bool cached = !built.count(n);
      if (cached) ++sum.cache_hits;
      rec["build"] = {{"cached", cached},
                      {"timings_s", meta["timings_s"]},
                      {"voxelization_from_cache", meta.value("voxelization_from_cache", false)},
                      {"verified_lossless", meta.value("verified_lossless", false)},
                      {"peak_rss_bytes", meta["peak_rss_bytes"]},
                      {"peak_rss_scope", meta.value("peak_rss_scope", "process")},
                      {"threads", meta["threads"]},
                      {"svo_nodes", meta.value("svo_nodes", nlohmann::json())},
                      {"timings_raw_s", meta.value("timings_raw_s", nlohmann::json())},
                      {"cpu_s", meta.value("cpu_s", nlohmann::json())},
                      {"cpu_raw_s", meta.value("cpu_raw_s", nlohmann::json())},
                      {"warmup_timings_s", meta.value("warmup_timings_s", nlohmann::json())},
                      {"repeats", meta.value("repeats", nlohmann::json())},
                      {"calibration_s", median(calibration.wall)},
                      {"calibration_raw_s", calibration.wall},
                      {"calibration_cpu_s", median(calibration.cpu)},
                      {"calibration_cpu_raw_s", calibration.cpu}};
      rec["trace"] = r.trace ? trace_record(traced.at(r.run_id())) : nlohmann::json();
      if (r.trace && r.trace->accuracy) {
        if (!sc.soup) sc.soup = load_scene(k.scene, opt.data_root, &sc.info);
        if (!mesh) mesh = std::make_unique<EmbreeScene>(*sc.soup, i.grid, threads);
        AccuracyRequest areq;
        areq.view = named_view(r.scene, r.trace->camera, cfg.views_json);
        areq.width = r.trace->width;
        areq.height = r.trace->height;
        areq.frames = r.trace->frames;
        areq.threads = threads;
        AccuracyLevel level;
        level.levels = r.levels;
        level.structure = i;
        level.result = measure_accuracy(s, *mesh, mesh_diagonal_voxels(*sc.soup, i.grid), areq);
        rec["accuracy"] = accuracy_json(r.scene, level, areq);
      }
      rec["reference_storage"] = r.reference_storage ? reference_storage(s, dir).to_json() : nlohmann::json();
      write_file_atomic(records / (r.run_id() + ".json"), rec.dump(2) + "\n");
      ++sum.executed;
      progress.show(++n_done, describe(r));
    }
  }
  progress.end();
  sum.seconds = since(t_start);
  return sum;
}

}  // namespace ssv
