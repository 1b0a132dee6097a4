#pragma once
// Running the real ssvdag executable from a test: its path, a shell command's exit code
// and combined stdout/stderr.
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <string>

namespace ssv::test {

inline std::string ssvdag_exe() {
  const char* e = std::getenv("SSVDAG_EXE");
  return e ? e : std::string(SSVDAG_BINARY_DIR) + "/ssvdag";
}

struct ExeRun {
  int code;
  std::string out;
};

inline ExeRun run_shell(const std::string& cmd) {
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  std::string out;
  char buf[4096];
  while (size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int status = ::pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

inline ExeRun run_ssvdag(const std::string& args) { return run_shell(ssvdag_exe() + " " + args); }

}  // namespace ssv::test
