// ssvdag: build, verify and inspect compressed voxel structures.
#include <cstdio>
#include <exception>
#include <map>
#include <string>

#include "cmd/commands.h"
#include "common/errors.h"
#include "common/version.h"

int main(int argc, char** argv) {
  using namespace ssv;
  CLI::App app{"ssvdag: lossless compressed voxel geometry (SVO, SVDAG, ESVDAG, USSVDAG, SSVDAG)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(project_version()) + " (" + git_revision() + ")");
  std::map<CLI::App*, cmd::Action> actions;
  for (auto add : {cmd::add_build, cmd::add_verify, cmd::add_compare, cmd::add_stats, cmd::add_render, cmd::add_accuracy, cmd::add_view, cmd::add_import, cmd::add_export, cmd::add_sweep, cmd::add_report, cmd::add_formats}) {
    const size_t before = app.get_subcommands({}).size();
    cmd::Action a = add(app);
    actions[app.get_subcommands({})[before]] = std::move(a);
  }
  // CLI11 answers an unknown first word with "A subcommand is required"; name it instead.
  if (argc > 1 && argv[1][0] != '-') {
    std::string known;
    bool found = false;
    for (CLI::App* sub : app.get_subcommands({})) {
      known += (known.empty() ? "" : ", ") + sub->get_name();
      found = found || sub->check_name(argv[1]);
    }
    if (!found) {
      std::fprintf(stderr, "ssvdag: unknown subcommand '%s' (known: %s); see ssvdag --help\n", argv[1], known.c_str());
      return cmd::kUsage;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : cmd::kUsage;
  }
  try {
    for (auto& [sub, action] : actions)
      if (sub->parsed()) return action();
  } catch (const UsageError& e) {
    std::fprintf(stderr, "ssvdag: %s\n", e.what());
    return cmd::kUsage;
  } catch (const InputError& e) {
    std::fprintf(stderr, "ssvdag: error: %s\n", e.what());
    return cmd::kInput;
  } catch (const FormatError& e) {
    std::fprintf(stderr, "ssvdag: error: %s\n", e.what());
    return cmd::kFormat;
  } catch (const LimitError& e) {
    std::fprintf(stderr, "ssvdag: error: %s\n", e.what());
    return cmd::kLimit;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ssvdag: error: %s\n", e.what());
    return cmd::kOther;
  }
  return cmd::kUsage;
}
