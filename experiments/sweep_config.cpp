#include <algorithm>
#include <climits>
#include <cstdio>
#include <set>
#include <type_traits>

#include "common/atomic_file.h"
#include "common/errors.h"
#include "experiments/sweep.h"
#include "raytrace/cpu/cpu_tracer.h"
#include "raytrace/render/camera.h"
#include "structures/registry.h"
#include "structures/structure_file.h"

namespace ssv {

nlohmann::json RunSpec::config_json() const {
  nlohmann::json j = {{"scene", scene},
                      {"levels", levels},
                      {"resolution", uint64_t(1) << levels},
                      {"structure", format_name(format)},
                      {"matching", matching_name(matching)},
                      {"ordering", ordering ? nlohmann::json(ordering_name(*ordering)) : nlohmann::json()},
                      {"pointer_compaction", compaction},
                      {"reference_storage", reference_storage}};
  if (trace) {
    j["trace"] = {{"backend", trace->backend}, {"camera", trace->camera}, {"width", trace->width},
                  {"height", trace->height}, {"frames", trace->frames}, {"shadows", trace->shadows}};
    // Only when set, so that adding the option left every existing run id unchanged.
    if (trace->accuracy) j["trace"]["accuracy"] = true;
  } else {
    j["trace"] = nullptr;
  }
  // Only for 2^3 leaves: runs with 4^3 bricks (what every run was before the option)
  // keep their ids. The record's structure.leaf_size always says which ran.
  if (format != Format::kSvo && leaf == LeafSize::k2) j["leaf_size"] = 2;
  // Only when not centred, for the same reason.
  if (placement != RootPlacement::kCentred) j["placement"] = placement_name(placement);
  return j;
}

std::string RunSpec::run_id() const {
  const std::string c = config_json().dump();  // nlohmann::json sorts object keys
  return hex64(fnv1a64(c.data(), c.size()));
}

namespace {

// A config integer. nlohmann's get<int>() casts whatever number it holds: 1e90 is undefined
// behaviour (found by fuzz/fuzz_sweep_config.cpp), 2^32 + 5 wraps to 5, 5.5 becomes 5. So an
// int field must be a JSON integer that fits an int.
int as_int(const nlohmann::json& v, const std::string& what, const std::string& origin) {
  if (v.is_number_unsigned() ? v.get<uint64_t>() <= uint64_t(INT_MAX)
                             : v.is_number_integer() && v.get<int64_t>() >= INT_MIN && v.get<int64_t>() <= INT_MAX)
    return int(v.get<int64_t>());
  throw UsageError(origin + ": " + what + " must be an integer, got " + v.dump().substr(0, 40));
}
// obj[key] as an int, or the fallback when absent.
int int_value(const nlohmann::json& obj, const char* key, int fallback, const std::string& origin) {
  if (!obj.is_object()) throw UsageError(origin + ": expected an object with '" + key + "', got " + obj.dump().substr(0, 40));
  return obj.contains(key) ? as_int(obj.at(key), std::string("'") + key + "'", origin) : fallback;
}

template <class T>
std::vector<T> list_of(const nlohmann::json& j, const char* key, std::vector<T> fallback, const std::string& origin) {
  if (!j.contains(key)) return fallback;
  const auto& v = j.at(key);
  if (!v.is_array() || v.empty()) throw UsageError(origin + ": '" + key + "' must be a non-empty array");
  if constexpr (std::is_same_v<T, int>) {
    std::vector<int> out;
    for (const auto& e : v) out.push_back(as_int(e, std::string("'") + key + "' element", origin));
    return out;
  }
  try {
    return v.get<std::vector<T>>();
  } catch (const nlohmann::json::exception&) {
    throw UsageError(origin + ": '" + key + "' has elements of the wrong type");
  }
}

// More runs than any real sweep (the paper preset has a few hundred): a config whose axes
// multiply past this is a mistake, and would otherwise take memory without bound.
constexpr size_t kMaxSweepRuns = 100000;

SweepConfig parse_sweep_config_fields(const nlohmann::json& j, const std::string& origin) {
  if (!j.is_object()) throw UsageError(origin + ": a sweep config is a JSON object");
  static const std::set<std::string> known = {"name", "description", "datasets", "levels", "structures", "axes",
                                              "trace", "reference_storage", "threads",
                                              "voxel_cache_max_levels", "repeats"};
  for (auto& [k, v] : j.items())
    if (!known.count(k)) throw UsageError(origin + ": unknown field '" + k + "'");
  SweepConfig cfg;
  cfg.name = j.value("name", std::string("sweep"));
  cfg.threads = int_value(j, "threads", 0, origin);
  cfg.voxel_cache_max_levels = int_value(j, "voxel_cache_max_levels", kMaxLevels, origin);
  std::optional<int> repeat_frames;
  if (j.contains("repeats")) {
    const auto& rp = j.at("repeats");
    if (!rp.is_object()) throw UsageError(origin + ": 'repeats' must be an object");
    for (auto& [k, v] : rp.items())
      if (k != "builds" && k != "frames" && k != "warmup" && k != "calibrations")
        throw UsageError(origin + ": unknown field 'repeats." + k + "'");
    if (rp.contains("builds")) {
      const auto& b = rp.at("builds");
      if (b.is_string() && b.get<std::string>() == "auto")
        cfg.repeats.builds = 0;
      else if (b.is_number_integer() && !b.is_number_unsigned() && b.get<int64_t>() >= 1 && b.get<int64_t>() <= 1000)
        cfg.repeats.builds = int(b.get<int64_t>());
      else if (b.is_number_unsigned() && b.get<uint64_t>() >= 1 && b.get<uint64_t>() <= 1000)
        cfg.repeats.builds = int(b.get<uint64_t>());
      else
        throw UsageError(origin + ": repeats.builds must be \"auto\" or 1 to 1000, got " + b.dump());
    }
    if (rp.contains("frames")) {
      const int f = as_int(rp.at("frames"), "repeats.frames", origin);
      if (f < 1 || f > 10000) throw UsageError(origin + ": repeats.frames must be 1 to 10000");
      repeat_frames = f;
    }
    cfg.repeats.warmup = rp.value("warmup", true);
    cfg.repeats.calibrations = int_value(rp, "calibrations", cfg.repeats.calibrations, origin);
    if (cfg.repeats.calibrations < 1 || cfg.repeats.calibrations > 100)
      throw UsageError(origin + ": repeats.calibrations must be 1 to 100");
  }
  if (!j.contains("datasets") || !j.contains("levels")) throw UsageError(origin + ": 'datasets' and 'levels' are required");
  const auto datasets = list_of<std::string>(j, "datasets", {}, origin);
  const auto levels = list_of<int>(j, "levels", {}, origin);
  for (int l : levels)
    if (l < kMinLevels || l > kMaxLevels) throw UsageError(origin + ": level " + std::to_string(l) + " out of range");
  std::vector<Format> formats;
  for (const auto& n : list_of<std::string>(j, "structures", default_format_names(), origin)) {
    const auto f = parse_format(n);
    if (!f) throw UsageError(origin + ": unknown structure '" + n + "'");
    formats.push_back(*f);
  }
  const nlohmann::json axes = j.value("axes", nlohmann::json::object());
  if (!axes.is_object()) throw UsageError(origin + ": 'axes' must be an object");
  static const std::set<std::string> known_axes = {"matching", "ordering", "pointer_compaction", "leaf_size", "symmetry", "placement"};
  for (auto& [k, v] : axes.items())
    if (!known_axes.count(k)) throw UsageError(origin + ": unknown axis '" + k + "'");
  std::vector<Matching> matchings;
  for (const auto& m : list_of<std::string>(axes, "matching", {"exact"}, origin + " axes")) {
    const auto p = parse_reflective_matching(m);
    if (!p) throw UsageError(origin + ": matching must be exact, paper or symvox, got '" + m + "'");
    matchings.push_back(*p);
  }
  std::vector<Ordering> orderings;
  for (const auto& o : list_of<std::string>(axes, "ordering", {"refs"}, origin + " axes")) {
    const auto p = parse_ordering(o);
    if (!p) throw UsageError(origin + ": ordering must be refs or refs-per-word, got '" + o + "'");
    orderings.push_back(*p);
  }
  const auto compactions = list_of<bool>(axes, "pointer_compaction", {true}, origin + " axes");
  // Leaf grouping: "paper" is each format's default (svdag/ussvdag/psvo 2^3, esvdag/ssvdag
  // 4^3), 2 and 4 force one size on every DAG format; duplicates after resolving collapse.
  std::vector<std::optional<LeafSize>> leaf_axis;
  if (axes.contains("leaf_size")) {
    const auto& v = axes.at("leaf_size");
    if (!v.is_array() || v.empty()) throw UsageError(origin + ": 'leaf_size' must be a non-empty array");
    for (const auto& e : v) {
      const std::string t = e.is_number_unsigned()  ? std::to_string(e.get<uint64_t>())
                            : e.is_number_integer() ? std::to_string(e.get<int64_t>())
                            : e.is_string()         ? e.get<std::string>()
                                                    : "";
      if (t == "paper")
        leaf_axis.push_back(std::nullopt);
      else if (const auto l = parse_leaf_size(t))
        leaf_axis.push_back(*l);
      else
        throw UsageError(origin + ": leaf_size must be \"paper\", 2 or 4, got " + e.dump());
    }
  } else {
    leaf_axis.push_back(std::nullopt);
  }
  const auto symmetry = list_of<bool>(axes, "symmetry", {false, true}, origin + " axes");
  std::vector<RootPlacement> placements;
  for (const auto& n : list_of<std::string>(axes, "placement", {"centred"}, origin + " axes")) {
    const auto p = parse_placement(n);
    if (!p) throw UsageError(origin + ": unknown placement '" + n + "' (centred or low-corner)");
    if (std::find(placements.begin(), placements.end(), *p) == placements.end()) placements.push_back(*p);
  }
  const bool sym_on = std::count(symmetry.begin(), symmetry.end(), true) > 0;
  const bool sym_off = std::count(symmetry.begin(), symmetry.end(), false) > 0;

  std::vector<TraceSpec> traces;
  int trace_max_levels = kMaxLevels;
  bool trace_all_options = false;  // else only the default options are traced
  std::vector<Format> trace_formats;
  if (j.contains("trace") && !j["trace"].is_null()) {
    const auto& t = j["trace"];
    for (const auto& b : list_of<std::string>(t, "backends", {"cpu"}, origin + " trace"))
      for (const auto& c : list_of<std::string>(t, "cameras", {"overview"}, origin + " trace")) {
        if (b != "cpu" && b != "gl") throw UsageError(origin + ": trace backend must be cpu or gl, got '" + b + "'");
        TraceSpec s;
        s.backend = b;
        s.camera = c;
        s.width = int_value(t, "width", 256, origin);
        s.height = int_value(t, "height", 144, origin);
        if (s.width < 1 || s.height < 1 || s.width > 16384 || s.height > 16384)
          throw UsageError(origin + ": trace width and height must be 1 to 16384");
        // repeats.frames, or the older trace.frames (one of them, or both equal).
        if (t.contains("frames") && repeat_frames && as_int(t.at("frames"), "trace.frames", origin) != *repeat_frames)
          throw UsageError(origin + ": trace.frames and repeats.frames differ; give repeats.frames only");
        s.frames = repeat_frames.value_or(int_value(t, "frames", TraceSpec{}.frames, origin));
        if (s.frames < 1 || s.frames > 10000) throw UsageError(origin + ": trace frames must be 1 to 10000");
        s.shadows = t.value("shadows", true);
        s.accuracy = t.value("accuracy", false) && b == "cpu";
        traces.push_back(s);
      }
    if (t.contains("views")) {
      if (!t.at("views").is_object()) throw UsageError(origin + ": trace.views must be a views object ({scene: {name: view}})");
      cfg.views_json = t.at("views").dump();
    }
    // Every traced view must exist for every dataset: found now, not after hours of building.
    for (const auto& d : datasets)
      for (const auto& tr : traces) try {
          named_view(d, tr.camera, cfg.views_json);
        } catch (const UsageError& e) {
          throw UsageError(origin + ": trace: " + e.what());
        }
    trace_max_levels = int_value(t, "max_levels", kMaxLevels, origin);
    trace_all_options = t.value("all_options", false);
    for (const auto& n : list_of<std::string>(t, "structures", {}, origin + " trace")) {
      const auto f = parse_format(n);
      if (!f) throw UsageError(origin + ": unknown structure '" + n + "' in trace.structures");
      if (!format_is_traversable(*f)) throw UsageError(origin + ": '" + n + "' in trace.structures is not traversable");
      trace_formats.push_back(*f);
    }
  }
  int ref_max_levels = -1;
  if (j.contains("reference_storage") && !j["reference_storage"].is_null())
    ref_max_levels = int_value(j["reference_storage"], "max_levels", kMaxLevels, origin);

  for (const auto& scene : datasets)
    for (int l : levels)
      for (RootPlacement place : placements)
      for (Format f : formats) {
        // The symmetry axis: structures over the reflective graph are its "on" side, the
        // other merged graphs (plain) its "off" side; the SVO and the tree are on neither.
        const SourceGraph g = format_entry(f).graph;
        if (g == SourceGraph::kReflective ? !sym_on : (!sym_off && g == SourceGraph::kPlain)) continue;
        const std::vector<Matching> ms = format_reads_matching(f) ? matchings : std::vector<Matching>{Matching::kIdentity};
        std::vector<std::optional<Ordering>> os;
        if (format_reads_ordering(f))
          for (Ordering o : orderings) os.push_back(o);
        else
          os.push_back(std::nullopt);
        const std::vector<bool> cs = format_reads_compaction(f) ? compactions : std::vector<bool>{true};
        std::vector<LeafSize> ls;
        for (const auto& l : leaf_axis) {
          const LeafSize v = !format_reads_leaf_size(f) ? LeafSize::k4 : l.value_or(default_leaf_size(f));
          if (std::find(ls.begin(), ls.end(), v) == ls.end()) ls.push_back(v);
        }
        const bool traced = !traces.empty() && format_is_traversable(f) && l <= trace_max_levels &&
                            (trace_formats.empty() || std::count(trace_formats.begin(), trace_formats.end(), f));
        for (Matching m : ms)
          for (const auto& o : os)
            for (bool c : cs)
            for (LeafSize leaf : ls) {
              RunSpec r;
              r.leaf = leaf;
              r.scene = scene;
              r.levels = l;
              r.format = f;
              r.matching = m;
              r.ordering = o;
              r.compaction = c;
              r.placement = place;
              r.reference_storage = f == Format::kSvo && l <= ref_max_levels;  // rows beside the voxel SVO
              // Both leaf sizes are traced: what grouping the leaves costs the tracer is
              // part of that ablation (the paper's section 4.2).
              const bool default_options =
                  m != Matching::kPaper && m != Matching::kSymvox && (!o || *o == Ordering::kRefs) && c;
              if (cfg.runs.size() + traces.size() + 1 > kMaxSweepRuns)
                throw UsageError(origin + ": the sweep has more than " + std::to_string(kMaxSweepRuns) + " runs");
              if (!traced || (!trace_all_options && !default_options)) {
                cfg.runs.push_back(r);
                continue;
              }
              for (const auto& t : traces) {
                r.trace = t;
                cfg.runs.push_back(r);
              }
            }
      }
  if (cfg.runs.empty()) throw UsageError(origin + ": the sweep has no runs");
  return cfg;
}

}  // namespace

SweepConfig parse_sweep_config(const nlohmann::json& j, const std::string& origin) {
  // A field of the wrong JSON type (a string "name" given as a number, a "width" given as
  // a string) makes nlohmann::json throw from j.value() and friends: a config error too.
  try {
    return parse_sweep_config_fields(j, origin);
  } catch (const nlohmann::json::exception& e) {
    throw UsageError(origin + ": a field has the wrong type: " + e.what());
  }
}

SweepConfig load_sweep_config(const std::filesystem::path& file) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_file(file), nullptr, true, /*ignore_comments=*/true);
  } catch (const nlohmann::json::exception& e) {
    throw UsageError(file.string() + ": not valid JSON: " + e.what());
  }
  SweepConfig c = parse_sweep_config(j, file.string());
  if (!j.contains("name")) c.name = file.stem().string();
  return c;
}

}  // namespace ssv
