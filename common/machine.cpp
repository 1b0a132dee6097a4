#include "common/machine.h"

#include <sys/resource.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <fstream>
#include <thread>

namespace ssv {

MachineInfo machine_info() {
  MachineInfo m;
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) == 0) m.hostname = host;
  std::ifstream cpu("/proc/cpuinfo");
  for (std::string line; std::getline(cpu, line);)
    if (line.rfind("model name", 0) == 0) {
      m.cpu = line.substr(line.find(':') + 2);
      break;
    }
  utsname u{};
  if (::uname(&u) == 0) m.os = std::string(u.sysname) + " " + u.release + " " + u.machine;
  m.hardware_threads = std::thread::hardware_concurrency();
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  if (pages > 0 && page > 0) m.memory_bytes = uint64_t(pages) * uint64_t(page);
  return m;
}

nlohmann::json to_json(const MachineInfo& m) {
  return {{"hostname", m.hostname}, {"cpu", m.cpu}, {"os", m.os}, {"hardware_threads", m.hardware_threads},
          {"memory_bytes", m.memory_bytes}};
}

uint64_t peak_rss_bytes() {
  rusage r{};
  ::getrusage(RUSAGE_SELF, &r);
  return uint64_t(r.ru_maxrss) * 1024;
}

uint64_t current_rss_bytes() {
  std::ifstream statm("/proc/self/statm");
  uint64_t size = 0, resident = 0;
  if (!(statm >> size >> resident)) return 0;
  const long page = ::sysconf(_SC_PAGESIZE);
  return page > 0 ? resident * uint64_t(page) : 0;
}

bool stderr_is_terminal() { return ::isatty(STDERR_FILENO) == 1; }

}  // namespace ssv
