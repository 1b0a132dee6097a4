#include <cstdio>
#include <memory>

#include "cmd/commands.h"
#include "common/morton.h"
#include "structures/brick_cursor.h"
#include "structures/structure_file.h"

namespace ssv::cmd {

Action add_compare(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "compare", "Whether two structure files (any formats) hold the same voxels: exit 0 if so, else 1 and the first difference");
  struct Opts {
    std::string a, b;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("a", o->a, "A structure file")->required();
  sub->add_option("b", o->b, "Another structure file")->required();
  return [o]() {
    // Both stream: an SVO of any size is read level by level, never held.
    const Structure a = load_structure(o->a);
    const Structure b = load_structure(o->b);
    const StructureInfo &ia = a.info(), &ib = b.info();
    if (ia.levels != ib.levels) {
      std::printf("different grids: %s has %d levels (%llu^3), %s has %d (%llu^3)\n", o->a.c_str(), ia.levels,
                  (unsigned long long)ia.grid.resolution(), o->b.c_str(), ib.levels, (unsigned long long)ib.grid.resolution());
      return int(kVerifyFailed);
    }
    // Voxels are compared as grid cells; a differing world placement is worth knowing.
    if (ia.grid.origin != ib.grid.origin || ia.grid.size != ib.grid.size)
      std::fprintf(stderr, "ssvdag: note: the two grids sit differently in world space; voxels are compared by index\n");
    const Comparison c = compare_structures(a, b);
    if (!c.difference) {
      std::printf("same voxels: %llu voxels (%s %s, %s %s)\n", (unsigned long long)c.voxels_a, o->a.c_str(),
                  format_name(ia.format), o->b.c_str(), format_name(ib.format));
      return int(kOk);
    }
    const Coord3 v = morton_decode(c.difference->morton);
    const std::string& in = c.difference->in_first ? o->a : o->b;
    const std::string& out = c.difference->in_first ? o->b : o->a;
    std::printf("different voxels: voxel (%u, %u, %u) is in %s but not in %s\n", v.x, v.y, v.z, in.c_str(), out.c_str());
    std::printf("  %s: %llu voxels\n  %s: %llu voxels\n", o->a.c_str(), (unsigned long long)c.voxels_a, o->b.c_str(),
                (unsigned long long)c.voxels_b);
    return int(kVerifyFailed);
  };
}

}  // namespace ssv::cmd
