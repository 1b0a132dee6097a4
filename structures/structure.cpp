#include "structures/structure.h"

#include "structures/encode.h"
#include "structures/registry.h"

namespace ssv {

const char* format_name(Format f) {
  const FormatEntry* e = find_format_id(uint32_t(f));
  return e ? e->name : "?";
}

std::optional<Format> parse_format(const std::string& name) {
  if (const FormatEntry* e = find_format(name)) return e->id;
  return std::nullopt;
}

bool format_reads_matching(Format f) { return format_entry(f).options.matching; }
bool format_reads_ordering(Format f) { return format_entry(f).options.ordering; }
bool format_reads_compaction(Format f) { return format_entry(f).options.compaction; }
bool format_reads_leaf_size(Format f) { return format_entry(f).options.leaf_size; }
bool format_is_traversable(Format f) { return format_entry(f).traversable(); }

LeafSize default_leaf_size(Format f) { return format_entry(f).default_leaf; }

std::optional<LeafSize> parse_leaf_size(const std::string& name) {
  if (name == "2") return LeafSize::k2;
  if (name == "4") return LeafSize::k4;
  return std::nullopt;
}

const char* ordering_name(Ordering o) { return o == Ordering::kRefs ? "refs" : "refs-per-word"; }

std::optional<Ordering> parse_ordering(const std::string& name) {
  if (name == "refs") return Ordering::kRefs;
  if (name == "refs-per-word") return Ordering::kRefsPerWord;
  return std::nullopt;
}

uint64_t StructureInfo::nodes() const {
  uint64_t n = 0;
  for (uint64_t c : nodes_per_level) n += c;
  return n;
}

Structure StructureFactory::make(StructureInfo info, std::vector<uint32_t> words) {
  return Structure(std::move(info), std::move(words));
}

Structure finish_encode(StructureInfo info, const EncodeInput& in, std::vector<uint64_t> nodes_per_level,
                        std::vector<uint32_t> words, void (*validate)(const Structure&)) {
  info.grid = in.grid;
  info.voxels = in.voxels;
  info.nodes_per_level = std::move(nodes_per_level);
  Structure s = StructureFactory::make(std::move(info), std::move(words));
  validate(s);
  return s;
}

}  // namespace ssv
