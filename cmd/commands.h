#pragma once
// The subcommands of the ssvdag executable. Each registers its options on the app and
// returns the action to run when it was selected; actions return the exit code.
#include <CLI/CLI.hpp>
#include <functional>

namespace ssv::cmd {

using Action = std::function<int()>;

// Exit codes shared by all subcommands.
enum Exit : int { kOk = 0, kVerifyFailed = 1, kUsage = 2, kInput = 3, kFormat = 4, kLimit = 5, kOther = 6 };

Action add_build(CLI::App& app);
Action add_verify(CLI::App& app);
Action add_compare(CLI::App& app);
Action add_stats(CLI::App& app);
Action add_render(CLI::App& app);
Action add_sweep(CLI::App& app);
Action add_report(CLI::App& app);
Action add_view(CLI::App& app);
Action add_accuracy(CLI::App& app);
Action add_formats(CLI::App& app);  // the structure registry
std::string formats_json_text();    // the registry as `ssvdag formats --json` prints it
Action add_import(CLI::App& app), add_export(CLI::App& app);  // SymVox files in and out

}  // namespace ssv::cmd
