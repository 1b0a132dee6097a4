#pragma once
// Result files are written to a temporary name beside the target and renamed into place,
// so a reader never sees a half-written file and a failed run leaves nothing behind.
#include <filesystem>
#include <span>
#include <string>

namespace ssv {

void write_file_atomic(const std::filesystem::path& path, std::span<const char> bytes);
void write_file_atomic(const std::filesystem::path& path, const std::string& text);
std::string read_file(const std::filesystem::path& path);  // throws InputError naming the file

}  // namespace ssv
