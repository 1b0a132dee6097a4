#include "common/byte_levels.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "common/errors.h"

namespace ssv {

FileHandle::~FileHandle() {
  if (fd_ >= 0) ::close(fd_);
}

std::shared_ptr<FileHandle> FileHandle::open_read(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path.string() + ": is a directory, not a file");
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) throw InputError(path.string() + ": no such file");
    throw InputError(path.string() + ": cannot open for reading: " + std::strerror(errno));
  }
  return std::make_shared<FileHandle>(fd, path.string());
}

std::shared_ptr<FileHandle> FileHandle::create_temp(const std::filesystem::path& dir) {
  const std::filesystem::path d = dir.empty() ? std::filesystem::temp_directory_path() : dir;
  std::string name = (d / "ssvdag-spill-XXXXXX").string();
  const int fd = ::mkstemp(name.data());
  if (fd < 0) throw Error(d.string() + ": cannot create a spill file: " + std::strerror(errno));
  ::unlink(name.c_str());
  return std::make_shared<FileHandle>(fd, name + " (spill)");
}

uint64_t FileHandle::size() const {
  struct stat st;
  if (::fstat(fd_, &st) != 0) throw Error(name_ + ": stat failed: " + std::strerror(errno));
  return uint64_t(st.st_size);
}

void FileHandle::read_at(uint64_t offset, void* dst, size_t n) const {
  auto* p = static_cast<char*>(dst);
  while (n) {
    const ssize_t r = ::pread(fd_, p, n, off_t(offset));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw FormatError(name_ + ": read failed: " + std::strerror(errno));
    if (r == 0) throw FormatError(name_ + ": truncated (ends before offset " + std::to_string(offset) + ")");
    p += r;
    n -= size_t(r);
    offset += uint64_t(r);
  }
}

void FileHandle::append(const void* src, size_t n) {
  const auto* p = static_cast<const char*>(src);
  while (n) {
    const ssize_t w = ::write(fd_, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) throw Error(name_ + ": write failed: " + std::strerror(errno));
    p += w;
    n -= size_t(w);
  }
}

uint64_t ByteLevels::size(int level) const {
  uint64_t n = 0;
  for (const ByteRun& r : levels[size_t(level)]) n += r.size;
  return n;
}

uint64_t ByteLevels::total() const {
  uint64_t n = 0;
  for (int l = 0; l < count(); ++l) n += size(l);
  return n;
}

bool ByteLevels::resident() const {
  for (const auto& l : levels)
    for (const ByteRun& r : l)
      if (r.file) return false;
  return true;
}

ByteLevelReader::ByteLevelReader(const ByteLevels& levels, int level, size_t buffer_bytes)
    : runs_(&levels.levels[size_t(level)]), remaining_(levels.size(level)) {
  for (const ByteRun& r : *runs_)
    if (r.file) {
      buf_.resize(std::max<size_t>(buffer_bytes, 1));
      break;
    }
}

bool ByteLevelReader::load() {
  while (run_ < runs_->size() && run_pos_ == (*runs_)[run_].size) {
    ++run_;
    run_pos_ = 0;
  }
  if (run_ == runs_->size()) return false;
  const ByteRun& r = (*runs_)[run_];
  const uint64_t n = r.data ? r.size - run_pos_ : std::min<uint64_t>(buf_.size(), r.size - run_pos_);
  if (r.data) {
    p_ = r.data + run_pos_;
  } else {
    r.file->read_at(r.offset + run_pos_, buf_.data(), size_t(n));
    p_ = buf_.data();
  }
  end_ = p_ + n;
  run_pos_ += n;
  remaining_ -= n;
  return true;
}

void ByteLevelReader::refill() {
  if (!load()) throw FormatError("svo level stream read past its end");
}

std::span<const uint8_t> ByteLevelReader::next_block(size_t max) {
  if (p_ == end_ && !load()) return {};
  const size_t n = size_t(std::min<uint64_t>(max, uint64_t(end_ - p_)));
  const std::span<const uint8_t> out(p_, n);
  p_ += n;
  return out;
}

LevelSpill::LevelSpill(int levels, SpillOptions opt)
    : opt_(std::move(opt)), tail_(size_t(levels)), check_at_(size_t(levels), std::max<size_t>(opt_.chunk_bytes, 1)),
      file_(size_t(levels)), spilled_(size_t(levels), 0) {}

void LevelSpill::spill_check(int level) {
  const size_t l = size_t(level), chunk = std::max<size_t>(opt_.chunk_bytes, 1);
  if (!spilling_) {
    // Summing every level is cheap here: this runs once per chunk of growth of one level.
    uint64_t total = 0;
    for (size_t i = 0; i < tail_.size(); ++i) total += tail_[i].size() + spilled_[i];
    spilling_ = total > opt_.resident_bytes;
    if (!spilling_) {
      check_at_[l] = tail_[l].size() + chunk;
      return;
    }
  }
  if (!file_[l]) file_[l] = FileHandle::create_temp(opt_.dir);
  std::vector<uint8_t>& v = tail_[l];
  file_[l]->append(v.data(), v.size());
  spilled_[l] += v.size();
  v.clear();
  // A level that grew past many chunks before spilling began gives that memory back.
  if (v.capacity() > 2 * chunk) std::vector<uint8_t>().swap(v);
  v.reserve(chunk);
  check_at_[l] = chunk;
}

ByteLevels LevelSpill::finish() && {
  auto tails = std::make_shared<std::vector<std::vector<uint8_t>>>(std::move(tail_));
  ByteLevels out;
  out.levels.resize(tails->size());
  for (size_t l = 0; l < tails->size(); ++l) {
    if (file_[l]) out.levels[l].push_back({nullptr, file_[l], 0, spilled_[l]});
    const auto& t = (*tails)[l];
    if (!t.empty()) out.levels[l].push_back({t.data(), nullptr, 0, t.size()});
  }
  out.owner = std::move(tails);
  return out;
}

}  // namespace ssv
