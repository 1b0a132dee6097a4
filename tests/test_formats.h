#pragma once
// The registered formats for typed tests: every test that runs "each format" takes its
// list from the registry, so a new structure is tested without editing the tests.
#include <vector>

#include "structures/registry.h"

namespace ssv::test {

template <class Pred>
std::vector<Format> formats_where(Pred p) {
  std::vector<Format> out;
  for (const FormatEntry* e : registered_formats())
    if (p(*e)) out.push_back(e->id);
  return out;
}

inline std::vector<Format> all_formats() {
  return formats_where([](const FormatEntry&) { return true; });
}
inline std::vector<Format> default_build_formats() {
  return formats_where([](const FormatEntry& e) { return e.default_build; });
}
inline std::vector<Format> traversable_formats() {
  return formats_where([](const FormatEntry& e) { return e.traversable(); });
}
inline std::vector<Format> leaf_sized_formats() {
  return formats_where([](const FormatEntry& e) { return e.options.leaf_size; });
}

}  // namespace ssv::test
