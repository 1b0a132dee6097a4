#include "common/memory_guard.h"

#include <cmath>
#include <cstdio>
#include <fstream>

#include "common/errors.h"
#include "common/machine.h"

namespace ssv {

std::string bytes_text(uint64_t bytes) {
  char buf[32];
  if (bytes < (1ull << 30)) std::snprintf(buf, sizeof buf, "%.2f MiB", double(bytes) / double(1ull << 20));
  else std::snprintf(buf, sizeof buf, "%.2f GiB", double(bytes) / double(1ull << 30));
  return buf;
}

std::optional<std::string> memory_verdict(uint64_t limit, uint64_t start, uint64_t now, double done,
                                          double min_share) {
  if (limit == 0) return std::nullopt;
  char share[32];
  std::snprintf(share, sizeof share, "%.1f %%", 100.0 * done);
  if (now > limit)
    return "resident memory " + bytes_text(now) + " passed the memory limit " + bytes_text(limit) + " after " + share +
           " of the voxelization work";
  if (done >= min_share && done > 0 && now > start) {
    const double projected = double(start) + double(now - start) / std::min(1.0, done);
    if (projected > double(limit))
      return "the build would need about " + bytes_text(uint64_t(projected)) + " (resident " + bytes_text(now) + " after " + share +
             " of the voxelization work, " + bytes_text(start) + " at its start, growing in proportion to the work) " +
             "against the memory limit " + bytes_text(limit);
  }
  return std::nullopt;
}

uint64_t default_memory_limit() {
  std::ifstream f("/proc/meminfo");
  std::string key, unit;
  uint64_t kib = 0;
  while (f >> key >> kib >> unit)
    if (key == "MemAvailable:") return current_rss_bytes() + kib * 1024;
  return 0;
}

uint64_t parse_memory_limit(const std::string& text) {
  if (text == "auto") return kMemoryLimitAuto;
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  const std::string suffix = used ? text.substr(used) : "";
  double scale = 1;
  if (suffix == "K") scale = 1024.0;
  else if (suffix == "M") scale = 1024.0 * 1024;
  else if (suffix == "G") scale = 1024.0 * 1024 * 1024;
  else if (suffix == "T") scale = 1024.0 * 1024 * 1024 * 1024;
  else if (!suffix.empty()) used = 0;
  if (!used || !std::isfinite(v) || v < 0 || v * scale >= 1.8e19)
    throw UsageError("--memory-limit: '" + text + "' is not auto, 0 or a size such as 8G or 512M");
  return uint64_t(v * scale);
}

}  // namespace ssv
