#pragma once
// Assembles GLSL from the layout headers: inlines each `#include "..."` (paths relative
// to the source root, each file once), so the shader gets the very text the C++ encoder
// and decoder compile.
#include <filesystem>
#include <string>

namespace ssv {

std::string inline_includes(const std::filesystem::path& source_root, const std::string& relative_path);

// The shared headers as compiled into the binary (CMakeLists.txt embeds them), so the
// GL backend needs no source tree at run time.
struct EmbeddedSource {
  const char* path;
  const char* text;
};
extern const EmbeddedSource kEmbeddedSources[];  // ends with {nullptr, nullptr}
std::string inline_embedded(const std::string& relative_path);

}  // namespace ssv
