#include <algorithm>
#include <cstdio>
#include <iterator>
#include <memory>
#include <sstream>
#include <thread>

#include "builders/mesh/scene_load.h"
#include "cmd/commands.h"
#include "common/errors.h"
#include "common/machine.h"
#include "experiments/build_run.h"
#include "structures/registry.h"

namespace ssv::cmd {
namespace {

std::vector<Format> parse_formats(const std::string& list) {
  std::vector<Format> out;
  std::stringstream ss(list);
  for (std::string name; std::getline(ss, name, ',');) {
    if (name.empty()) continue;
    const auto f = parse_format(name);
    if (!f) throw UsageError("unknown structure '" + name + "' (known: " + format_names() + "; see ssvdag formats)");
    if (std::find(out.begin(), out.end(), *f) == out.end()) out.push_back(*f);
  }
  if (out.empty()) throw UsageError("--structures lists no structure");
  return out;
}

void print_table(const nlohmann::json& rec) {
  std::printf("%s at %llu^3: %llu voxels, %llu triangles (%llu degenerate), %.2f s\n",
              rec["input"]["spec"].get<std::string>().c_str(), (unsigned long long)rec["resolution"].get<uint64_t>(),
              (unsigned long long)rec["voxels"].get<uint64_t>(),
              (unsigned long long)rec["input"]["triangles"].get<uint64_t>(),
              (unsigned long long)rec["input"]["degenerate_triangles"].get<uint64_t>(),
              rec["timings_s"]["total"].get<double>());
  std::printf("  %-8s %14s %12s %10s\n", "format", "nodes", "MiB", "bits/vox");
  for (const FormatEntry* e : registered_formats()) {
    const std::string name = e->name;
    if (!rec["structures"].contains(name)) continue;
    const auto& s = rec["structures"][name];
    std::printf("  %-8s %14llu %12.3f %10.4f\n", name.c_str(), (unsigned long long)s["nodes"].get<uint64_t>(),
                s["mib"].get<double>(), s["bits_per_voxel"].get<double>());
  }
}

}  // namespace

Action add_build(CLI::App& app) {
  auto* sub = app.add_subcommand("build", "Voxelize a mesh or procedural scene and encode the structures");
  struct Opts {
    std::string input, structures = format_names(true), matching = "exact", ordering = "refs", out,
                       data_root, leaf_size = "paper", placement = "centred",
                       memory_limit = "auto";
    int levels = 0, threads = 0;
    bool no_compaction = false, quiet = false;
    double progress_every = 0;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("input", o->input, "Mesh file (obj, ply, off, stl; .gz/.zip) or proc:plant|statue|atrium")->required();
  sub->add_option("--levels,-L", o->levels, "Octree levels: resolution 2^L per axis")->required()->check(CLI::Range(2, 20));
  sub->add_option("--structures", o->structures,
                  "Comma-separated, of: " + format_names() + " (default " + format_names(true) + "; see ssvdag formats)");
  sub->add_option("--matching", o->matching, "Reflection matching for " + format_names_reading(&FormatOptions::matching))
      ->check(CLI::IsMember({"exact", "paper", "symvox"}));
  sub->add_option("--ordering", o->ordering, "Node order in the levels of " + format_names_reading(&FormatOptions::ordering))
      ->check(CLI::IsMember({"refs", "refs-per-word"}));
  sub->add_option("--leaf-size", o->leaf_size,
                  "Leaves of " + format_names_reading(&FormatOptions::leaf_size) + ": paper (each one's default, see ssvdag formats), 2 or 4")
      ->check(CLI::IsMember({"paper", "2", "4"}));
  sub->add_flag("--no-pointer-compaction", o->no_compaction, "All pointers of " + format_names_reading(&FormatOptions::compaction) + " 32-bit (ablation)");
  sub->add_option("--placement", o->placement,
                  "Root cube on the bounding box: centred (the SSVDAG authors') or low-corner (cuda_voxelizer's)")
      ->check(CLI::IsMember({"centred", "low-corner"}));
  sub->add_option("--threads,-j", o->threads, "Worker threads (default: all hardware threads)");
  sub->add_option("--data-root", o->data_root, "Where relative mesh paths are looked up (default $SSVDAG_DATA or ../shared/data/meshes)");
  sub->add_option("--out,-o", o->out, "Output directory")->required();
  sub->add_option("--memory-limit", o->memory_limit,
                  "Stop with a clear error when the build's memory passes this, or would (projected from the "
                  "work done): auto (resident + MemAvailable at the start, default), 0 (none), or a size: 8G, 512M");
  sub->add_flag("--quiet,-q", o->quiet, "No progress line and no table");
  sub->add_option("--progress-every", o->progress_every,
                  "A progress line (share done, projected time left, memory) every this many seconds, "
                  "as lines for a log, also with --quiet or no terminal")
      ->check(CLI::PositiveNumber);
  return [o]() {
    BuildConfig cfg;
    cfg.memory_limit = parse_memory_limit(o->memory_limit);
    cfg.input = o->input;
    cfg.data_root = default_data_root(o->data_root);
    cfg.levels = o->levels;
    cfg.request.formats = parse_formats(o->structures);
    cfg.request.matching = *parse_reflective_matching(o->matching);
    cfg.request.encode.ordering = *parse_ordering(o->ordering);
    cfg.request.encode.compact_pointers = !o->no_compaction;
    if (o->leaf_size != "paper") cfg.request.encode.leaf = parse_leaf_size(o->leaf_size);
    cfg.placement = *parse_placement(o->placement);  // checked by IsMember
    cfg.threads = o->threads > 0 ? o->threads : int(std::max(1u, std::thread::hardware_concurrency()));
    cfg.progress = !o->quiet && stderr_is_terminal();
    cfg.progress_every_s = o->progress_every;
    // Each structure is written as soon as it is encoded, so they are never all in memory.
    const nlohmann::json record = build_to_dir(cfg, o->out);
    if (!o->quiet) print_table(record);
    return int(kOk);
  };
}

}  // namespace ssv::cmd
