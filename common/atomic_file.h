#pragma once
// Result files are written to a temporary name beside the target and renamed into place,
// so a reader never sees a half-written file and a failed run leaves nothing behind.
// No fsync: the rename is atomic against a killed process, which is what a sweep must
// survive; durability against power loss is not worth its cost on 100 MB outputs.
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <span>
#include <string>

namespace ssv {

// Writes the concatenation of the pieces.
void write_file_atomic(const std::filesystem::path& path, std::initializer_list<std::span<const char>> pieces);
// Writes what `produce` hands its writer, in order: for output too large to assemble
// first. An exception from `produce` leaves nothing behind and is rethrown.
using ChunkWriter = std::function<void(std::span<const char>)>;
void write_file_atomic_streamed(const std::filesystem::path& path, const std::function<void(const ChunkWriter&)>& produce);
void write_file_atomic(const std::filesystem::path& path, std::span<const char> bytes);
void write_file_atomic(const std::filesystem::path& path, const std::string& text);
std::string read_file(const std::filesystem::path& path);  // throws InputError naming the file

}  // namespace ssv
