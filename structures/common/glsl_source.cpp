#include "structures/common/glsl_source.h"

#include <set>
#include <sstream>

#include "common/atomic_file.h"
#include "common/errors.h"

namespace ssv {
namespace {

void inline_rec(const std::filesystem::path& root, const std::string& rel, std::set<std::string>& seen,
                std::string& out) {
  if (!seen.insert(rel).second) return;
  std::istringstream in(read_file(root / rel));
  for (std::string line; std::getline(in, line);) {
    const auto p = line.find("#include \"");
    if (p != std::string::npos && line.find_first_not_of(" \t") == p) {
      const auto q = line.find('"', p + 10);
      if (q == std::string::npos) throw InputError(rel + ": malformed #include");
      inline_rec(root, line.substr(p + 10, q - p - 10), seen, out);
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
  inline_rec(source_root, relative_path, seen, out);
  return out;
}

}  // namespace ssv
