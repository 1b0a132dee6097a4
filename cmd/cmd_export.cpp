// ssvdag export: one of our structure files into the SSVDAG authors' file format
// (SymVox v0.1), reduced again to the graph that format is defined over.
#include <cstdio>
#include <memory>

#include "cmd/commands.h"
#include "common/errors.h"
#include "structures/structure_file.h"
#include "structures/symvox/symvox_format.h"

namespace ssv::cmd {

Action add_export(CLI::App& app) {
  auto* sub = app.add_subcommand("export", "Write a structure file in another tool's format (symvox: the SSVDAG authors')");
  struct Opts {
    std::string input, to, out, format, matching;
    bool quiet = false;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("file", o->input, "A .ssv structure file")->required();
  sub->add_option("--to", o->to, "Target tool")->required()->check(CLI::IsMember({"symvox"}));
  sub->add_option("--out,-o", o->out, "FILE.svdag, FILE.ussvdag or FILE.ssvdag")->required();
  sub->add_option("--format", o->format, "Their format, when the extension does not say it")
      ->check(CLI::IsMember({"svdag", "ussvdag", "ssvdag"}));
  sub->add_option("--matching", o->matching, "Reflection matching for ussvdag/ssvdag (default: the structure's, else exact)")
      ->check(CLI::IsMember({"exact", "paper", "symvox"}));
  sub->add_flag("--quiet,-q", o->quiet, "Print nothing on success");
  return [o]() {
    const auto to = o->format.empty() ? symvox_format_for_path(o->out) : parse_symvox_format(o->format);
    if (!to) throw UsageError("cannot tell the format of '" + o->out + "' from its extension; pass --format");
    const Structure s = load_structure(o->input);
    Matching m = s.info().matching == Matching::kIdentity ? Matching::kExact : s.info().matching;
    if (!o->matching.empty()) {
      const auto p = parse_reflective_matching(o->matching);
      if (!p) throw UsageError("unknown matching '" + o->matching + "'");
      m = *p;
    }
    const uint64_t bytes = export_symvox(s, o->out, *to, m);
    if (!o->quiet)
      std::printf("%s: .%s, %d levels, %llu voxels, %llu node bytes (%.3f MiB)\n", o->out.c_str(), symvox_name(*to),
                  s.info().levels, (unsigned long long)s.info().voxels, (unsigned long long)bytes,
                  double(bytes) / (1024.0 * 1024.0));
    return int(kOk);
  };
}

}  // namespace ssv::cmd
