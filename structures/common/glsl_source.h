#pragma once
// Assembles GLSL from the layout headers: inlines each `#include "..."` (paths relative
// to the source root, each file once), so the shader gets the very text the C++ encoder
// and decoder compile.
#include <filesystem>
#include <string>

namespace ssv {

std::string inline_includes(const std::filesystem::path& source_root, const std::string& relative_path);

}  // namespace ssv
