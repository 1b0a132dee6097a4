#include <cstdio>
#include <memory>
#include <thread>

#include "builders/mesh/scene_load.h"
#include "cmd/commands.h"
#include "experiments/build_run.h"

namespace ssv::cmd {

Action add_verify(CLI::App& app) {
  auto* sub = app.add_subcommand("verify", "Check every structure in a build directory against a fresh voxelization");
  struct Opts {
    std::string dir, data_root;
    int threads = 0;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("dir", o->dir, "Directory written by `ssvdag build`")->required();
  sub->add_option("--threads,-j", o->threads, "Worker threads for the voxelization");
  sub->add_option("--data-root", o->data_root, "Where relative mesh paths are looked up");
  return [o]() {
    const int threads = o->threads > 0 ? o->threads : int(std::max(1u, std::thread::hardware_concurrency()));
    const auto items = verify_build_dir(o->dir, threads, default_data_root(o->data_root));
    bool ok = !items.empty();
    for (const auto& i : items) {
      std::printf("%-8s %s%s%s\n", format_name(i.format), i.ok ? "OK" : "FAILED", i.ok ? "" : ": ", i.message.c_str());
      ok = ok && i.ok;
    }
    if (items.empty()) std::fprintf(stderr, "ssvdag: %s lists no structures\n", o->dir.c_str());
    return ok ? int(kOk) : int(kVerifyFailed);
  };
}

}  // namespace ssv::cmd
