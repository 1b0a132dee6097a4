#include "structures/registry.h"

#include <set>
#include <vector>

#include "common/errors.h"

namespace ssv {

#define SSV_STRUCTURE(name) const FormatEntry& register_##name();
#include "structures/registry_list.h"
#undef SSV_STRUCTURE

namespace {

// Built on first use (not at static initialisation), checked once: names and ids unique,
// every entry complete. A broken registration is a programming error, reported as such
// by the first command and by the registry test.
std::vector<const FormatEntry*> build_registry() {
  std::vector<const FormatEntry*> out = {
#define SSV_STRUCTURE(name) &register_##name(),
#include "structures/registry_list.h"
#undef SSV_STRUCTURE
  };
  std::set<std::string> names;
  std::set<uint32_t> ids;
  for (const FormatEntry* e : out) {
    const std::string n = e->name;
    if (n.empty() || !names.insert(n).second) throw Error("format registry: duplicate or empty name '" + n + "'");
    if (uint32_t(e->id) == 0 || !ids.insert(uint32_t(e->id)).second)
      throw Error("format registry: " + n + ": duplicate or zero format id " + std::to_string(uint32_t(e->id)));
    if (!e->encode || !e->validate || !e->open_cursor) throw Error("format registry: " + n + ": encoder, validator or cursor missing");
    if (e->traversable() && (!*e->layout_header || !*e->layout_prefix))
      throw Error("format registry: " + n + ": traversable without a layout header and prefix");
  }
  return out;
}

const std::vector<const FormatEntry*>& registry() {
  static const std::vector<const FormatEntry*> r = build_registry();
  return r;
}

}  // namespace

const char* source_graph_name(SourceGraph g) {
  switch (g) {
    case SourceGraph::kSvoStream: return "svo-stream";
    case SourceGraph::kPlain: return "plain";
    case SourceGraph::kReflective: return "reflective";
    case SourceGraph::kTree: return "tree";
  }
  return "?";
}

namespace {
template <class G>
const G& kept(const std::optional<G>& g, const char* what) {
  if (!g) throw UsageError(std::string("the reduction did not keep the ") + what + " graph");
  return *g;
}
}  // namespace

const PlainDag& plain_graph(const Reducer::Result& r) { return kept(r.plain, "plain"); }
const SymDag& reflective_graph(const Reducer::Result& r) { return kept(r.sym, "reflective"); }
const PlainDag& tree_graph(const Reducer::Result& r) { return kept(r.tree, "tree"); }

std::span<const FormatEntry* const> registered_formats() { return registry(); }

const FormatEntry* find_format_id(uint32_t id) {
  for (const FormatEntry* e : registry())
    if (uint32_t(e->id) == id) return e;
  return nullptr;
}

const FormatEntry& format_entry(Format f) {
  if (const FormatEntry* e = find_format_id(uint32_t(f))) return *e;
  throw FormatError("unknown format code " + std::to_string(uint32_t(f)));
}

const FormatEntry* find_format(std::string_view name) {
  for (const FormatEntry* e : registry())
    if (name == e->name) return e;
  return nullptr;
}

std::string format_names(bool default_build_only) {
  std::string s;
  for (const FormatEntry* e : registry()) {
    if (default_build_only && !e->default_build) continue;
    if (!s.empty()) s += ",";
    s += e->name;
  }
  return s;
}

std::vector<Format> default_formats() {
  std::vector<Format> out;
  for (const FormatEntry* e : registry())
    if (e->default_build) out.push_back(e->id);
  return out;
}

std::string traversable_format_names() {
  std::string s;
  for (const FormatEntry* e : registry())
    if (e->traversable()) {
      if (!s.empty()) s += ", ";
      s += e->name;
    }
  return s;
}

std::string format_names_reading(bool FormatOptions::*option) {
  std::string s;
  for (const FormatEntry* e : registry())
    if (e->options.*option) {
      if (!s.empty()) s += "/";
      s += e->name;
    }
  return s;
}

std::vector<std::string> default_format_names() {
  std::vector<std::string> out;
  for (Format f : default_formats()) out.push_back(format_name(f));
  return out;
}

}  // namespace ssv
