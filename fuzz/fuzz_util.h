#pragma once
// What every fuzz target checks: any input ends in a valid result or a typed ssv::Error
// (the command line's exits 2-5). Another exception type, a crash, a sanitizer report, a
// hang (-timeout) or an allocation past -rss_limit_mb / -malloc_limit_mb is a finding.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "common/errors.h"

namespace ssv::fuzz {

template <class F>
void expect_clear_outcome(F&& f) {
  try {
    f();
  } catch (const ssv::Error&) {
    // The promised outcome for bad input.
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: an exception that is not an ssv::Error escaped: %s\n", e.what());
    std::abort();
  }
}

// Writes the input to this process's own temporary file `name` (for readers that take a
// path); the folder is removed at exit.
inline std::filesystem::path temp_file(const std::string& name, const uint8_t* data, size_t size) {
  // On the heap and never destroyed: the exit handler is registered before the path is
  // constructed, so it would run after a static path's destructor (scripts/fuzz.sh found
  // the use after free when libFuzzer ended through exit()).
  static const std::filesystem::path& dir = *[] {
    const char* t = std::getenv("TMPDIR");
    auto* d = new std::filesystem::path(std::filesystem::path(t && *t ? t : "/tmp") /
                                        ("ssvdag-fuzz-" + std::to_string(::getpid())));
    std::filesystem::create_directories(*d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    });
    return d;
  }();
  const std::filesystem::path p = dir / name;
  std::ofstream o(p, std::ios::binary | std::ios::trunc);
  o.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  if (!o) std::abort();  // the machine, not the input
  return p;
}

}  // namespace ssv::fuzz
