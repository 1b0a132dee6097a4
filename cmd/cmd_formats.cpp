// ssvdag formats: the registry (structures/registry.h), as a table or as JSON.
#include <cstdio>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "cmd/commands.h"
#include "structures/registry.h"

namespace ssv::cmd {

nlohmann::json formats_json() {
  nlohmann::json list = nlohmann::json::array();
  for (const FormatEntry* e : registered_formats()) {
    nlohmann::json opts = nlohmann::json::array();
    if (e->options.matching) opts.push_back("matching");
    if (e->options.ordering) opts.push_back("ordering");
    if (e->options.compaction) opts.push_back("pointer_compaction");
    if (e->options.leaf_size) opts.push_back("leaf_size");
    nlohmann::json j = {{"name", e->name},
                        {"id", uint32_t(e->id)},
                        {"description", e->description},
                        {"graph", source_graph_name(e->graph)},
                        {"options", opts},
                        {"default_build", e->default_build},
                        {"traversable", e->traversable()},
                        {"layout_header", e->layout_header}};
    j["default_leaf_size"] = e->options.leaf_size ? nlohmann::json(leaf_side(e->default_leaf)) : nlohmann::json();
    list.push_back(j);
  }
  return {{"formats", list}};
}

std::string formats_json_text() { return formats_json().dump(2) + "\n"; }

Action add_formats(CLI::App& app) {
  auto* sub = app.add_subcommand("formats", "List the registered structures (name, graph, options, layout)");
  auto json = std::make_shared<bool>(false);
  sub->add_flag("--json", *json, "Print the registry as JSON");
  return [json]() {
    const nlohmann::json j = formats_json();
    if (*json) {
      std::fputs(formats_json_text().c_str(), stdout);
      return int(kOk);
    }
    std::printf("%-8s %-3s %-11s %-5s %-8s %-5s %s\n", "name", "id", "graph", "trace", "default", "leaf", "options");
    for (const auto& f : j["formats"]) {
      std::string opts;
      for (const auto& o : f["options"]) {
        if (!opts.empty()) opts += ",";
        opts += o.get<std::string>();
      }
      const std::string leaf = f["default_leaf_size"].is_null() ? "-" : std::to_string(f["default_leaf_size"].get<int>()) + "^3";
      std::printf("%-8s %-3u %-11s %-5s %-8s %-5s %s\n", f["name"].get<std::string>().c_str(), f["id"].get<unsigned>(),
                  f["graph"].get<std::string>().c_str(), f["traversable"].get<bool>() ? "yes" : "no",
                  f["default_build"].get<bool>() ? "yes" : "no", leaf.c_str(), opts.empty() ? "-" : opts.c_str());
      std::printf("         %s\n", f["description"].get<std::string>().c_str());
    }
    return int(kOk);
  };
}

}  // namespace ssv::cmd
