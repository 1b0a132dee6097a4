#include "experiments/build_run.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>

#include "builders/mesh/scene_load.h"
#include "builders/voxelize/voxelize.h"
#include "common/atomic_file.h"
#include "common/errors.h"
#include "common/machine.h"
#include "common/morton.h"
#include "common/version.h"
#include "structures/brick_cursor.h"
#include "structures/decode.h"
#include "structures/structure_file.h"

namespace ssv {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

nlohmann::json structure_json(const Structure& s) {
  const StructureInfo& i = s.info();
  nlohmann::json j = {{"file", structure_file_name(i.format)},
                      {"nodes", i.nodes()},
                      {"nodes_per_level", i.nodes_per_level},
                      {"bytes", i.data_bytes},
                      {"mib", i.mib()},
                      {"bits_per_voxel", i.bits_per_voxel()},
                      {"buffer_bytes", s.buffer_words() * 4},
                      {"content_hash", hex64(content_hash(s))}};
  j["matching"] = format_reads_matching(i.format) ? matching_name(i.matching) : "identity";
  if (format_reads_ordering(i.format)) j["ordering"] = ordering_name(i.ordering);
  if (format_reads_compaction(i.format)) j["pointer_compaction"] = i.compact_pointers;
  if (!format_is_traversable(i.format)) j["traversable"] = false;
  if (format_reads_leaf_size(i.format)) j["leaf_size"] = leaf_side(i.leaf);
  return j;
}

class Progress {
 public:
  Progress(bool on, double every_s) : on_(on || every_s > 0), every_s_(every_s), start_(Clock::now()) {}
  // `done`: the share of the stage's work done (0 when not known yet).
  void update(const char* phase, uint64_t voxels, double done) {
    if (!on_) return;
    const auto now = Clock::now();
    const double elapsed = seconds_since(start_);
    if (every_s_ > 0) {
      if (elapsed < next_log_) return;
      next_log_ = elapsed + every_s_;
      char eta[48] = "?";
      // Projected from 1 % on: before, the binning and the first chunks decide it.
      if (done >= 0.01) std::snprintf(eta, sizeof eta, "%.0f s", elapsed * (1 - done) / done);
      std::fprintf(stderr, "%s: %.2f %% done, %.1f M voxels, %.0f s elapsed, about %s to go (projected), %s resident\n",
                   phase, 100 * done, double(voxels) / 1e6, elapsed, eta, bytes_text(current_rss_bytes()).c_str());
      std::fflush(stderr);
      return;
    }
    if (now - last_ < std::chrono::milliseconds(200)) return;
    last_ = now;
    std::fprintf(stderr, "\r%s: %.1f M voxels, %.1f s   ", phase, double(voxels) / 1e6, elapsed);
    std::fflush(stderr);
  }
  void done() {
    if (on_ && every_s_ <= 0) std::fprintf(stderr, "\r%60s\r", "");
  }

 private:
  bool on_;
  double every_s_, next_log_ = 0;
  Clock::time_point start_, last_{};
};

}  // namespace

// Describes the first difference between two bricks at the same stream position; a
// null side means that stream has ended.
std::string describe_mismatch(const VoxelDifference& d) {
  const Coord3 c = morton_decode(d.morton);
  return "voxel (" + std::to_string(c.x) + ", " + std::to_string(c.y) + ", " + std::to_string(c.z) + ") " +
         (d.in_first ? "is in the voxelization but not in the structure" : "is in the structure but not in the voxelization");
}

std::string first_difference(const std::vector<Brick>& a, const std::vector<Brick>& b) {
  size_t i = 0;
  while (i < a.size() && i < b.size() && a[i] == b[i]) ++i;
  if (i == a.size() && i == b.size()) return {};
  return describe_mismatch(first_voxel_difference(i < a.size() ? &a[i] : nullptr, i < b.size() ? &b[i] : nullptr));
}

namespace {

// Resident and peak memory at the end of a stage, so a record says which stage set the
// peak (the peak is monotone: the first stage where it reaches its final value set it).
nlohmann::json memory_mark(const char* stage) {
  return {{"stage", stage}, {"resident_bytes", current_rss_bytes()}, {"peak_bytes", peak_rss_bytes()}};
}

// The build, handing each structure to `sink` as soon as it is encoded (with its record
// entry already made), and returning the record. `sink_seconds` is the time spent in the
// sink, kept out of the encode time.
nlohmann::json run_build_each(const BuildConfig& cfg, const std::function<void(Structure&&)>& sink,
                              double* sink_seconds) {
  const auto t_all = Clock::now();
  if (cfg.threads < 1) throw UsageError("--threads must be at least 1");
  if (cfg.request.formats.empty()) throw UsageError("no structures requested");
  auto t = Clock::now();
  SceneInfo scene;
  const TriangleSoup soup = load_scene(cfg.input, cfg.data_root, &scene);
  const double t_read = seconds_since(t);

  std::array<double, 3> lo, hi;
  soup.bounds(lo, hi);
  GridSpec grid;
  try {
    grid = grid_for_bounds(lo, hi, cfg.levels, cfg.placement);
  } catch (const InputError& e) {
    throw InputError(scene.name + ": " + e.what());
  }
  nlohmann::json memory = nlohmann::json::array({memory_mark("read")});

  t = Clock::now();
  ReduceOptions ropt = reduce_options_for(cfg.request, cfg.levels);
  ropt.threads = cfg.threads;
  Reducer reducer(ropt);
  double t_sink = 0;
  uint64_t voxels_so_far = 0;
  Progress progress(cfg.progress, cfg.progress_every_s);
  const uint64_t limit = cfg.memory_limit == kMemoryLimitAuto ? default_memory_limit() : cfg.memory_limit;
  // The guard's baseline is taken at the first chunk, after the voxelizer's binning: the
  // bins are a fixed cost, what grows with the work from there is the reduction.
  VoxelizeProgress vp;
  uint64_t rss_start = 0;
  double next_check = 0;
  const VoxelizeStats vs = voxelize(soup, grid, cfg.threads, [&](std::span<const Brick> bricks) {
    const auto ts = Clock::now();
    reducer.consume(bricks);
    for (const Brick& b : bricks) voxels_so_far += uint64_t(__builtin_popcountll(b.bits));
    const double done = vp.entries_total ? double(vp.entries_done) / double(vp.entries_total) : 0.0;
    progress.update("voxelize + reduce", voxels_so_far, done);
    if (limit && vp.entries_total) {
      if (rss_start == 0) rss_start = current_rss_bytes();
      if (done >= next_check) {  // every 0.1 % of the work: a /proc read each time
        next_check = done + 1e-3;
        if (auto why = memory_verdict(limit, rss_start, current_rss_bytes(), done))
          throw LimitError(scene.name + " at level " + std::to_string(cfg.levels) + ": " + *why +
                           " (--memory-limit sets the limit; 0: none)");
      }
    }
    t_sink += seconds_since(ts);
  }, &vp);
  const double t_vox_total = seconds_since(t);
  memory.push_back(memory_mark("voxelize_reduce"));
  nlohmann::json reducer_bytes = nlohmann::json::object();
  for (const auto& [part, bytes] : reducer.memory_use()) reducer_bytes[part] = bytes;
  t = Clock::now();
  Reducer::Result red = reducer.finish();
  const double t_reduce = t_sink + seconds_since(t);
  progress.done();
  memory.push_back(memory_mark("reduce_finish"));

  t = Clock::now();
  EncodeInput in{grid, red.svo.voxels, cfg.threads};
  nlohmann::json st = nlohmann::json::object();
  double t_out = 0;
  encode_each_consuming(red, in, cfg.request, [&](size_t, Structure&& s) {
    const std::string name = format_name(s.info().format);
    st[name] = structure_json(s);
    memory.push_back(memory_mark(("encode_" + name).c_str()));
    const auto ts = Clock::now();
    sink(std::move(s));
    t_out += seconds_since(ts);
  });
  const double t_encode = seconds_since(t) - t_out;
  if (sink_seconds) *sink_seconds = t_out;

  nlohmann::json j;
  j["schema_version"] = kBuildSchemaVersion;
  j["tool"] = {{"name", "ssvdag"}, {"version", project_version()}, {"git_revision", git_revision()}};
  j["machine"] = to_json(machine_info());
  const bool proc = cfg.input.rfind("proc:", 0) == 0;
  j["input"] = {{"spec", cfg.input},
                {"kind", proc ? "procedural" : "mesh"},
                {"path", scene.resolved},
                {"sha256", scene.sha256},
                {"triangles", scene.triangles},
                {"polygons", scene.polygons},
                {"degenerate_triangles", scene.degenerate},
                {"bounds_min", lo},
                {"bounds_max", hi}};
  j["levels"] = cfg.levels;
  j["resolution"] = grid.resolution();
  j["grid"] = {{"origin", grid.origin},
               {"size", grid.size},
               {"voxel_size", grid.voxel_size()},
               {"placement", placement_name(cfg.placement)}};
  j["voxels"] = red.svo.voxels;
  std::vector<std::string> names;
  for (Format f : cfg.request.formats) names.push_back(format_name(f));
  j["options"] = {{"structures", names},
                  {"matching", matching_name(cfg.request.matching)},
                  {"ordering", ordering_name(cfg.request.encode.ordering)},
                  {"pointer_compaction", cfg.request.encode.compact_pointers},
                  {"leaf_size", cfg.request.encode.leaf ? nlohmann::json(leaf_side(*cfg.request.encode.leaf))
                                                        : nlohmann::json("paper")},
                  {"threads", cfg.threads}};
  // The SVO's node counts are always known, even when its bytes were not requested.
  j["svo_nodes_per_level"] = red.svo.nodes_per_level;
  j["svo_nodes"] = red.svo.total();
  j["structures"] = st;
  j["voxelizer"] = {{"bricks", vs.bricks}, {"chunks", vs.chunks}, {"bin_entries", vs.bin_entries}};
  j["timings_s"] = {{"read", t_read},
                    {"voxelize", t_vox_total - t_sink},
                    {"reduce", t_reduce},
                    {"encode", t_encode},
                    {"total", seconds_since(t_all) - t_out}};
  j["throughput_voxels_per_s"] = double(red.svo.voxels) / std::max(1e-9, seconds_since(t_all) - t_out);
  // With two or more threads the reflective graph is reduced on a thread of its own
  // beside the voxelizer: "reduce" above is then the time the reduction kept the stream's
  // consumer (and finish) busy, and this is the CPU time of that reducer thread.
  j["reducer"] = {{"threaded", reducer.threaded()}, {"worker_cpu_s", reducer.worker_cpu_seconds()}};
  j["memory_by_stage"] = memory;
  j["reducer_bytes"] = reducer_bytes;  // before the reducer's finish
  j["peak_rss_bytes"] = peak_rss_bytes();
  j["memory_limit"] = {{"bytes", limit},
                       {"source", cfg.memory_limit == kMemoryLimitAuto ? "auto: resident + MemAvailable at the start"
                                  : cfg.memory_limit == 0                ? "none"
                                                                         : "--memory-limit"}};
  return j;
}

}  // namespace

BuildOutcome run_build(const BuildConfig& cfg) {
  BuildOutcome out;
  out.record = run_build_each(cfg, [&](Structure&& s) { out.structures.push_back(std::move(s)); }, nullptr);
  return out;
}

void write_build(const std::filesystem::path& dir, BuildOutcome& outcome) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(dir.string() + ": cannot create directory: " + ec.message());
  std::vector<std::filesystem::path> written;
  try {
    const auto t = Clock::now();
    for (const Structure& s : outcome.structures) {
      const auto p = dir / structure_file_name(s.info().format);
      write_structure(p, s);
      written.push_back(p);
    }
    outcome.record["timings_s"]["write"] = seconds_since(t);
    outcome.record["peak_rss_bytes"] = peak_rss_bytes();
    write_file_atomic(dir / "build.json", outcome.record.dump(2) + "\n");
  } catch (...) {
    for (const auto& p : written) std::filesystem::remove(p, ec);
    throw;
  }
}

nlohmann::json build_to_dir(const BuildConfig& cfg, const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(dir.string() + ": cannot create directory: " + ec.message());
  std::vector<std::filesystem::path> written;
  try {
    double t_write = 0;
    nlohmann::json rec = run_build_each(
        cfg,
        [&](Structure&& s) {
          const Structure held = std::move(s);  // dropped when this returns
          const auto p = dir / structure_file_name(held.info().format);
          write_structure(p, held);
          written.push_back(p);
        },
        &t_write);
    rec["timings_s"]["write"] = t_write;
    rec["peak_rss_bytes"] = peak_rss_bytes();
    write_file_atomic(dir / "build.json", rec.dump(2) + "\n");
    return rec;
  } catch (...) {
    for (const auto& p : written) std::filesystem::remove(p, ec);
    throw;
  }
}

std::vector<VerifyItem> verify_build_dir(const std::filesystem::path& dir, int threads,
                                         const std::filesystem::path& data_root) {
  const auto json_path = dir / "build.json";
  nlohmann::json rec;
  try {
    rec = nlohmann::json::parse(read_file(json_path));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(json_path.string() + ": not valid JSON: " + e.what());
  }
  if (rec.value("schema_version", 0) != kBuildSchemaVersion)
    throw InputError(json_path.string() + ": unsupported schema_version");
  const std::string spec = rec.at("input").at("spec");
  std::string path = rec.at("input").value("path", "");
  SceneInfo scene;
  // Prefer the recorded absolute path; fall back to the spec and the data root.
  const bool proc = spec.rfind("proc:", 0) == 0;
  const TriangleSoup soup =
      load_scene(!proc && !path.empty() && std::filesystem::exists(path) ? path : spec, data_root, &scene);
  if (!proc && scene.sha256 != rec.at("input").value("sha256", ""))
    throw InputError(scene.resolved + ": sha256 differs from the one recorded in " + json_path.string() +
                     " (the input changed since the build)");
  const int levels = rec.at("levels");
  std::array<double, 3> lo, hi;
  soup.bounds(lo, hi);
  // A record without a placement was built centred (before the option existed).
  const std::string placement = rec.at("grid").value("placement", "centred");
  const auto place = parse_placement(placement);
  if (!place) throw InputError(json_path.string() + ": unknown root placement '" + placement + "'");
  const GridSpec grid = grid_for_bounds(lo, hi, levels, *place);

  // Every structure is loaded (a large SVO as a stream) and pulled by a cursor from
  // inside the voxelizer's sink, all in lockstep with one voxelization: memory is the
  // structures plus a batch each, never the voxels.
  std::vector<VerifyItem> items;
  std::vector<std::unique_ptr<Structure>> loaded;
  std::vector<std::unique_ptr<StreamComparer>> cmp;
  for (auto& [name, s] : rec.at("structures").items()) {
    VerifyItem item;
    const auto f = parse_format(name);
    if (!f) throw InputError(json_path.string() + ": unknown structure '" + name + "'");
    item.format = *f;
    item.file = (dir / s.at("file").get<std::string>()).string();
    std::unique_ptr<Structure> st;
    std::unique_ptr<StreamComparer> c;
    try {
      st = std::make_unique<Structure>(load_structure(item.file));
      if (st->info().format != *f || st->info().levels != levels) throw FormatError(item.file + ": format or levels differ from build.json");
      c = std::make_unique<StreamComparer>(open_brick_cursor(*st));
    } catch (const Error& e) {
      item.message = e.what();
      st.reset();
      c.reset();
    }
    items.push_back(item);
    loaded.push_back(std::move(st));
    cmp.push_back(std::move(c));
  }
  // A structure whose decoding fails (e.g. its file cannot be read) drops out alone.
  auto guarded = [&](size_t i, auto&& step) {
    if (!cmp[i]) return;
    try {
      step(*cmp[i]);
    } catch (const Error& e) {
      items[i].message = e.what();
      cmp[i].reset();
    }
  };
  voxelize(soup, grid, threads, [&](std::span<const Brick> b) {
    for (size_t i = 0; i < cmp.size(); ++i) guarded(i, [&](StreamComparer& c) { c.feed(b); });
  });
  const uint64_t recorded = rec.at("voxels").get<uint64_t>();
  for (size_t i = 0; i < cmp.size(); ++i) {
    guarded(i, [](StreamComparer& c) { c.finish(); });
    VerifyItem& item = items[i];
    if (!cmp[i]) continue;
    if (cmp[i]->difference())
      item.message = describe_mismatch(*cmp[i]->difference());
    else if (loaded[i]->info().voxels != recorded)
      item.message = "voxel count in the file differs from build.json";
    item.ok = item.message.empty();
  }
  return items;
}

}  // namespace ssv
