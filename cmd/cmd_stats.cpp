#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "cmd/commands.h"
#include "structures/structure_file.h"

namespace ssv::cmd {

Action add_stats(CLI::App& app) {
  auto* sub = app.add_subcommand("stats", "Print the figures of a structure file");
  struct Opts {
    std::string file;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("file", o->file, "A .ssv structure file")->required();
  sub->add_flag("--json", o->json, "One JSON object instead of text");
  return [o]() {
    const Structure s = load_structure(o->file);
    const StructureInfo& i = s.info();
    nlohmann::json j = {{"file", o->file},
                        {"format", format_name(i.format)},
                        {"levels", i.levels},
                        {"resolution", i.grid.resolution()},
                        {"voxels", i.voxels},
                        {"nodes", i.nodes()},
                        {"nodes_per_level", i.nodes_per_level},
                        {"bytes", i.data_bytes},
                        {"mib", i.mib()},
                        {"bits_per_voxel", i.bits_per_voxel()},
                        {"matching", matching_name(i.matching)},
                        {"world_origin", i.grid.origin},
                        {"world_size", i.grid.size}};
    if (format_reads_leaf_size(i.format)) j["leaf_size"] = leaf_side(i.leaf);
    if (format_reads_ordering(i.format)) j["ordering"] = ordering_name(i.ordering);
    if (format_reads_compaction(i.format)) j["pointer_compaction"] = i.compact_pointers;
    if (o->json) {
      std::printf("%s\n", j.dump(2).c_str());
      return int(kOk);
    }
    std::printf("%s: %s, %d levels (%llu^3), %llu voxels\n", o->file.c_str(), format_name(i.format), i.levels,
                (unsigned long long)i.grid.resolution(), (unsigned long long)i.voxels);
    std::printf("  nodes %llu, bytes %llu (%.3f MiB), %.4f bits/voxel, matching %s\n", (unsigned long long)i.nodes(),
                (unsigned long long)i.data_bytes, i.mib(), i.bits_per_voxel(), matching_name(i.matching));
    if (format_reads_leaf_size(i.format)) std::printf("  leaves %d^3\n", leaf_side(i.leaf));
    std::string opts;
    if (format_reads_ordering(i.format)) opts += std::string("ordering ") + ordering_name(i.ordering);
    if (format_reads_compaction(i.format))
      opts += std::string(opts.empty() ? "" : ", ") + "pointer compaction " + (i.compact_pointers ? "on" : "off");
    if (!opts.empty()) std::printf("  %s\n", opts.c_str());
    std::printf("  nodes per level:");
    for (uint64_t c : i.nodes_per_level) std::printf(" %llu", (unsigned long long)c);
    std::printf("\n");
    return int(kOk);
  };
}

}  // namespace ssv::cmd
