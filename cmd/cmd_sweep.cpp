#include <cstdio>
#include <cstdlib>
#include <memory>

#include <sys/wait.h>
#include <unistd.h>

#include "builders/mesh/scene_load.h"
#include "cmd/commands.h"
#include "common/atomic_file.h"
#include "common/errors.h"
#include "common/machine.h"
#include "experiments/sweep.h"

namespace ssv::cmd {

Action add_sweep(CLI::App& app) {
  auto* sub = app.add_subcommand("sweep", "Run a sweep config: datasets x resolutions x structures x options, resumable");
  struct Opts {
    std::string config, out, shard = "0/1", data_root;
    bool force = false, dry_run = false, quiet = false;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("config", o->config, "Sweep config JSON (see experiments/*.json)")->required();
  sub->add_option("--out,-o", o->out, "Output directory (default out/<sweep name>)");
  sub->add_option("--shard", o->shard, "i/n: run shard i of n (0 <= i < n): whole (scene, level) groups, balanced by estimated cost");
  sub->add_option("--data-root", o->data_root, "Where relative mesh paths are looked up ($SSVDAG_DATA, ../shared/data/meshes)");
  sub->add_flag("--force", o->force, "Redo runs and rebuild cached structures");
  sub->add_flag("--dry-run", o->dry_run, "List the runs and whether each is done; run nothing");
  sub->add_flag("--quiet,-q", o->quiet, "No progress line");
  return [o]() {
    const SweepConfig cfg = load_sweep_config(o->config);
    SweepOptions opt;
    opt.out = o->out.empty() ? std::filesystem::path("out") / cfg.name : std::filesystem::path(o->out);
    opt.data_root = default_data_root(o->data_root);
    if (std::sscanf(o->shard.c_str(), "%d/%d", &opt.shard_index, &opt.shard_count) != 2)
      throw UsageError("--shard expects i/n, got '" + o->shard + "'");
    opt.force = o->force;
    opt.dry_run = o->dry_run;
    opt.progress = !o->quiet && stderr_is_terminal();
    const SweepSummary s = run_sweep(cfg, opt);
    std::printf("sweep %s: %zu runs in this shard, %zu already done, %zu run now (%zu builds, %zu from cache), %.1f s -> %s\n",
                cfg.name.c_str(), s.runs, s.done_before, s.executed, s.builds, s.cache_hits, s.seconds, opt.out.c_str());
    return int(kOk);
  };
}

Action add_report(CLI::App& app) {
  auto* sub = app.add_subcommand("report", "Merge sweep records (of one or more shard directories) into report.md and plots");
  struct Opts {
    std::vector<std::string> dirs;
    std::string out;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("dirs", o->dirs, "Sweep output directories")->required();
  sub->add_option("--out,-o", o->out, "Where report.md and the plots go (default: the first directory)");
  return [o]() {
    const char* env = std::getenv("SSVDAG_SOURCE_DIR");
    const std::filesystem::path src = env ? env : SSVDAG_SOURCE_DIR;
    const auto script = src / "experiments" / "report.py";
    if (!std::filesystem::exists(script)) throw InputError(script.string() + ": report script not found (set SSVDAG_SOURCE_DIR)");
    // Debian's interpreter has python3-matplotlib; a python3 earlier on PATH may not.
    const std::string py = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
    std::string cmd = py + " '" + script.string() + "'";
    for (const auto& d : o->dirs) cmd += " '" + d + "'";
    // The report takes the structures (names, graphs, options) from this binary's registry.
    const auto formats = std::filesystem::temp_directory_path() / ("ssvdag_formats_" + std::to_string(::getpid()) + ".json");
    write_file_atomic(formats, formats_json_text());
    cmd = "SSVDAG_FORMATS='" + formats.string() + "' " + cmd;
    if (!o->out.empty()) cmd += " --out '" + o->out + "'";
    // The script's exit status passes through (3: no usable records in the directories).
    const int rc = std::system(cmd.c_str());
    std::error_code ec;
    std::filesystem::remove(formats, ec);
    if (rc == 0) return int(kOk);
    const int code = rc > 0 && WIFEXITED(rc) ? WEXITSTATUS(rc) : int(kOther);
    return code >= int(kVerifyFailed) && code <= int(kOther) ? code : int(kOther);
  };
}

}  // namespace ssv::cmd
