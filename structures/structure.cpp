#include "structures/structure.h"

namespace ssv {

const char* format_name(Format f) {
  switch (f) {
    case Format::kSvo: return "svo";
    case Format::kSvdag: return "svdag";
    case Format::kUssvdag: return "ussvdag";
    case Format::kEsvdag: return "esvdag";
    case Format::kSsvdag: return "ssvdag";
    case Format::kPointerSvo: return "psvo";
  }
  return "?";
}

std::optional<Format> parse_format(const std::string& name) {
  for (Format f : kAllFormats)
    if (name == format_name(f)) return f;
  if (name == format_name(Format::kPointerSvo)) return Format::kPointerSvo;
  return std::nullopt;
}

bool format_is_symmetric(Format f) { return f == Format::kUssvdag || f == Format::kSsvdag; }
bool format_is_compact(Format f) { return f == Format::kEsvdag || f == Format::kSsvdag; }

LeafSize default_leaf_size(Format f) {
  return f == Format::kSvdag || f == Format::kUssvdag || f == Format::kPointerSvo ? LeafSize::k2 : LeafSize::k4;
}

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

}  // namespace ssv
