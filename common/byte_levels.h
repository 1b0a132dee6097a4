#pragma once
// Per-level byte streams too large to hold in memory: the pointerless SVO's levels while
// the reducer writes them (spilled in chunks to temporary files) and when its structure
// file is read (ranges of that file). Each level is read front to back by a reader of
// its own, so a depth-first walk over the levels needs one buffer per level, never the
// whole stream.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace ssv {

// An open file descriptor, closed with its last owner. Reads use pread, never mmap, so
// streaming a file does not show up as resident memory.
class FileHandle {
 public:
  FileHandle(int fd, std::string name) : fd_(fd), name_(std::move(name)) {}
  ~FileHandle();
  FileHandle(const FileHandle&) = delete;
  FileHandle& operator=(const FileHandle&) = delete;
  // Opens an existing file for reading; throws InputError naming it.
  static std::shared_ptr<FileHandle> open_read(const std::filesystem::path& path);
  // A new anonymous file in dir, already unlinked so nothing is left behind even when
  // the process is killed; throws Error.
  static std::shared_ptr<FileHandle> create_temp(const std::filesystem::path& dir);
  uint64_t size() const;
  // Exactly n bytes at offset; throws FormatError naming the file when they are not there.
  void read_at(uint64_t offset, void* dst, size_t n) const;
  void append(const void* src, size_t n);  // throws Error (e.g. disk full)
  const std::string& name() const { return name_; }

 private:
  int fd_;
  std::string name_;
};

// A run of bytes, in memory (data) or in a file at an offset.
struct ByteRun {
  const uint8_t* data = nullptr;
  std::shared_ptr<const FileHandle> file;
  uint64_t offset = 0;
  uint64_t size = 0;
};

// Levels of bytes, each the concatenation of its runs.
struct ByteLevels {
  std::vector<std::vector<ByteRun>> levels;
  std::shared_ptr<const void> owner;  // keeps the memory runs alive (null: the caller does)

  int count() const { return int(levels.size()); }
  uint64_t size(int level) const;
  uint64_t total() const;
  bool resident() const;  // every run in memory
};

// Reads one level front to back through a fixed buffer (memory runs are not copied).
class ByteLevelReader {
 public:
  static constexpr size_t kDefaultBuffer = size_t(1) << 18;
  ByteLevelReader(const ByteLevels& levels, int level, size_t buffer_bytes = kDefaultBuffer);
  // The next byte; throws FormatError past the end of the level.
  uint8_t next() {
    if (p_ == end_) refill();
    return *p_++;
  }
  // The next up to `max` bytes; empty at the end.
  std::span<const uint8_t> next_block(size_t max);
  uint64_t remaining() const { return remaining_ + uint64_t(end_ - p_); }

 private:
  void refill();
  bool load();  // the next piece into [p_, end_); false at the end
  const std::vector<ByteRun>* runs_;
  size_t run_ = 0;
  uint64_t run_pos_ = 0;
  uint64_t remaining_;  // bytes not yet loaded into [p_, end_)
  std::vector<uint8_t> buf_;
  const uint8_t* p_ = nullptr;
  const uint8_t* end_ = nullptr;
};

struct SpillOptions {
  // Bytes held in memory before any level spills: below it nothing touches the disk.
  uint64_t resident_bytes = uint64_t(256) << 20;
  // Once spilling, a level's buffer is appended to its file whenever it reaches this.
  size_t chunk_bytes = size_t(8) << 20;
  std::filesystem::path dir;  // empty: std::filesystem::temp_directory_path()
};

// Append-only byte stores, one per level, that spill to temporary files in chunks once
// their total passes SpillOptions::resident_bytes. Memory stays near resident_bytes plus
// one chunk per level, whatever the total.
class LevelSpill {
 public:
  LevelSpill(int levels, SpillOptions opt);
  void push(int level, uint8_t byte) {
    std::vector<uint8_t>& v = tail_[size_t(level)];
    v.push_back(byte);
    if (v.size() >= check_at_[size_t(level)]) spill_check(level);
  }
  // Seals the stores: each level is its file (if it spilled) followed by its memory tail.
  ByteLevels finish() &&;

 private:
  void spill_check(int level);
  SpillOptions opt_;
  std::vector<std::vector<uint8_t>> tail_;
  std::vector<size_t> check_at_;  // tail size at which push() looks again
  std::vector<std::shared_ptr<FileHandle>> file_;
  std::vector<uint64_t> spilled_;
  bool spilling_ = false;
};

}  // namespace ssv
