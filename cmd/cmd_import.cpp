// ssvdag import: the SSVDAG authors' .svdag / .ussvdag / .ssvdag file (SymVox v0.1) into
// our structure file, holding exactly their voxels, grid and level count.
#include <cstdio>
#include <memory>

#include "cmd/commands.h"
#include "common/errors.h"
#include "structures/structure_file.h"
#include "structures/symvox/symvox_format.h"

namespace ssv::cmd {

Action add_import(CLI::App& app) {
  auto* sub = app.add_subcommand("import", "Read an SSVDAG authors' file (.svdag, .ussvdag, .ssvdag) into a structure file");
  struct Opts {
    std::string input, out, from, structure, matching = "exact";
    bool quiet = false;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("file", o->input, "Their file: FILE.svdag, FILE.ussvdag or FILE.ssvdag")->required();
  sub->add_option("--out,-o", o->out, "The structure file to write (.ssv)")->required();
  sub->add_option("--from", o->from, "Their format, when the extension does not say it")
      ->check(CLI::IsMember({"svdag", "ussvdag", "ssvdag"}));
  sub->add_option("--structure", o->structure, "Our structure to encode (default: the one of the same name)")
      ->check(CLI::IsMember({"svo", "svdag", "esvdag", "ussvdag", "ssvdag"}));
  sub->add_option("--matching", o->matching, "Reflection matching when the structure is ussvdag/ssvdag")
      ->check(CLI::IsMember({"exact", "paper", "symvox"}));
  sub->add_flag("--quiet,-q", o->quiet, "Print nothing on success");
  return [o]() {
    const auto from = o->from.empty() ? symvox_format_for_path(o->input) : parse_symvox_format(o->from);
    if (!from) throw UsageError("cannot tell the format of '" + o->input + "' from its extension; pass --from");
    const Format to = o->structure.empty() ? symvox_native_format(*from) : *parse_format(o->structure);
    const auto matching = parse_reflective_matching(o->matching);
    if (!matching) throw UsageError("unknown matching '" + o->matching + "'");
    const SymvoxImport imp = import_symvox(o->input, *from, {to}, *matching);
    const Structure& s = imp.structures.at(0);
    write_structure(o->out, s);
    if (o->quiet) return int(kOk);
    const SymvoxHeader& h = imp.graph.header;
    const GridSpec g = h.grid();
    std::printf("%s: .%s, %u levels (%llu^3), %llu node bytes; root cube origin (%g, %g, %g) side %g\n",
                o->input.c_str(), symvox_name(*from), h.levels, (unsigned long long)g.resolution(),
                (unsigned long long)imp.graph.file_bytes, g.origin[0], g.origin[1], g.origin[2], g.size);
    std::printf("  their nodes per level:");
    for (uint64_t c : imp.graph.nodes_per_level()) std::printf(" %llu", (unsigned long long)c);
    std::printf("  (header: %u)\n", h.nodes);
    const StructureInfo& i = s.info();
    std::printf("%s: %s, %llu voxels, %llu nodes, %.3f MiB\n", o->out.c_str(), format_name(i.format),
                (unsigned long long)i.voxels, (unsigned long long)i.nodes(), i.mib());
    return int(kOk);
  };
}

}  // namespace ssv::cmd
