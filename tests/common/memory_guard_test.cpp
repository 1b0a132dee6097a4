// The memory guard: its decision on given figures, the --memory-limit syntax, and a build
// that passes its limit ending in a LimitError (exit 5) that names the figures, with
// nothing written.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "common/errors.h"
#include "common/memory_guard.h"
#include "tests/test_exe.h"

namespace ssv {
namespace {

constexpr uint64_t G = 1ull << 30;

TEST(MemoryGuard, StopsWhenResidentPassesTheLimit) {
  EXPECT_EQ(memory_verdict(4 * G, 1 * G, 4 * G, 0.01), std::nullopt);  // at the limit: fine
  const auto why = memory_verdict(4 * G, 1 * G, 4 * G + 1, 0.01);
  ASSERT_TRUE(why);
  EXPECT_NE(why->find("passed the memory limit 4.00 GiB"), std::string::npos) << *why;
  EXPECT_NE(why->find("1.0 %"), std::string::npos) << *why;
}

TEST(MemoryGuard, ProjectsGrowthOnlyOnceEnoughWorkIsDone) {
  // 1 GiB at the start, 2 GiB after 20 %: 1 + 1 / 0.2 = 6 GiB projected.
  const auto why = memory_verdict(5 * G, 1 * G, 2 * G, 0.2);
  ASSERT_TRUE(why);
  EXPECT_NE(why->find("would need about 6.00 GiB"), std::string::npos) << *why;
  EXPECT_EQ(memory_verdict(6 * G, 1 * G, 2 * G, 0.2), std::nullopt);       // projected = limit
  EXPECT_EQ(memory_verdict(5 * G, 1 * G, 2 * G, 0.19), std::nullopt);      // too early to project
  EXPECT_EQ(memory_verdict(5 * G, 1 * G, 2 * G, 0.1, 0.05).has_value(), true);  // 11 GiB projected
  EXPECT_EQ(memory_verdict(5 * G, 2 * G, 1 * G, 0.5), std::nullopt);       // memory went down
  EXPECT_EQ(memory_verdict(0, 1 * G, 100 * G, 0.5), std::nullopt);         // no limit
}

TEST(MemoryGuard, LimitSyntax) {
  EXPECT_EQ(parse_memory_limit("auto"), kMemoryLimitAuto);
  EXPECT_EQ(parse_memory_limit("0"), 0u);
  EXPECT_EQ(parse_memory_limit("8G"), 8 * G);
  EXPECT_EQ(parse_memory_limit("512M"), 512ull << 20);
  EXPECT_EQ(parse_memory_limit("1.5G"), 3 * G / 2);
  EXPECT_EQ(parse_memory_limit("4096"), 4096u);
  for (const char* bad : {"", "G", "8X", "-1G", "8 G", "nan", "1e30T"})
    EXPECT_THROW(parse_memory_limit(bad), UsageError) << bad;
  EXPECT_GT(default_memory_limit(), 0u);  // /proc/meminfo is readable on Linux
}

TEST(MemoryGuard, BuildPastTheLimitIsALimitErrorWithNothingWritten) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("ssvdag-memguard-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const auto r = test::run_ssvdag("build proc:statue -L 8 --memory-limit 1M --quiet --out " + dir.string() + " 2>&1");
  EXPECT_EQ(r.code, 5) << r.out;
  EXPECT_NE(r.out.find("proc:statue at level 8: resident memory"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("passed the memory limit 1.00 MiB"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "build.json"));
  EXPECT_TRUE(!fs::exists(dir) || fs::is_empty(dir));
  EXPECT_EQ(test::run_ssvdag("build proc:statue -L 8 --memory-limit 12Q --out " + dir.string()).code, 2);
  // With no limit the same build succeeds and says so in its record.
  const auto ok = test::run_ssvdag("build proc:statue -L 8 --memory-limit 0 --quiet --out " + dir.string());
  EXPECT_EQ(ok.code, 0) << ok.out;
  EXPECT_TRUE(fs::exists(dir / "build.json"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace ssv
