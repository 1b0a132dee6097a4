#include "structures/common/glsl_source.h"

#include <set>
#include <sstream>

#include "common/atomic_file.h"
#include "common/errors.h"

namespace ssv {
namespace {

template <class Load>
void inline_rec(const Load& load, const std::string& rel, std::set<std::string>& seen, std::string& out) {
  if (!seen.insert(rel).second) return;
  std::istringstream in(load(rel));
  for (std::string line; std::getline(in, line);) {
    const auto p = line.find("#include \"");
    if (p != std::string::npos && line.find_first_not_of(" \t") == p) {
      const auto q = line.find('"', p + 10);
      if (q == std::string::npos) throw InputError(rel + ": malformed #include");
      inline_rec(load, line.substr(p + 10, q - p - 10), seen, out);
      continue;
    }
    out += line;
    out += '\n';
  }
}

}  // namespace

std::string inline_includes(const std::filesystem::path& source_root, const std::string& relative_path) {
  std::set<std::string> seen;
  std::string out;
  inline_rec([&](const std::string& rel) { return read_file(source_root / rel); }, relative_path, seen, out);
  return out;
}

std::string inline_embedded(const std::string& relative_path) {
  std::set<std::string> seen;
  std::string out;
  auto load = [](const std::string& rel) -> std::string {
    for (const EmbeddedSource* e = kEmbeddedSources; e->path; ++e)
      if (rel == e->path) return e->text;
    throw Error("shader source '" + rel + "' is not embedded (add it to SSVDAG_SHADER_FILES)");
  };
  inline_rec(load, relative_path, seen, out);
  return out;
}

}  // namespace ssv
