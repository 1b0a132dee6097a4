#pragma once
// A build that would not fit in memory stops with a LimitError that names the figures
// which decided it, instead of being killed by the kernel with nothing said and nothing
// written. The guard watches the process's resident memory during the voxelization and
// reduction (where a build's memory grows) against a limit: by default what the process
// held at the start plus the machine's MemAvailable then.
#include <cstdint>
#include <optional>
#include <string>

namespace ssv {

// The decision, as a pure function of the figures (tested on its own): nullopt to go on,
// or the reason to stop. `start`: resident bytes when the stage began; `now`: resident
// bytes now; `done`: the share of the stage's work done, in (0, 1]. Stops when `now`
// passes `limit`, or once at least `min_share` of the work is done, when memory growing in
// proportion to the work would pass it: start + (now - start) / done > limit.
std::optional<std::string> memory_verdict(uint64_t limit, uint64_t start, uint64_t now, double done,
                                          double min_share = 0.2);

// The default limit: resident bytes now plus MemAvailable (0 = no limit, where
// /proc/meminfo cannot be read).
uint64_t default_memory_limit();

// "12.30 GiB", or "512.00 MiB" below a GiB.
std::string bytes_text(uint64_t bytes);

// Parses a size for --memory-limit: "auto", "0" (no limit), or a number with an optional
// K, M, G or T suffix (powers of 1024). Throws UsageError naming the text.
uint64_t parse_memory_limit(const std::string& text);

constexpr uint64_t kMemoryLimitAuto = ~uint64_t{0};

}  // namespace ssv
