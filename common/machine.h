#pragma once
// What a result record says about the machine and process that produced it.
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

namespace ssv {

struct MachineInfo {
  std::string hostname, cpu, os;
  unsigned hardware_threads = 0;
  uint64_t memory_bytes = 0;
};
MachineInfo machine_info();
nlohmann::json to_json(const MachineInfo& m);

uint64_t peak_rss_bytes();     // of this process so far
uint64_t current_rss_bytes();  // resident now (0 where /proc/self/statm cannot be read)
bool stderr_is_terminal();

}  // namespace ssv
