// The command line's own surface: --help, an unknown subcommand, psvo wherever
// structures are listed, render --json, and the progress lines (under a pseudo-terminal,
// since they are shown only when stderr is one).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/test_exe.h"

namespace {

namespace fs = std::filesystem;
using ssv::test::run_shell;
using ssv::test::run_ssvdag;

const char* const kSubcommands[] = {"build", "verify", "compare", "stats", "render", "accuracy",
                                    "view",  "import", "export",  "sweep", "report"};

class CliUsage : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ssvdag_cli_usage_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string at(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(CliUsage, HelpListsEverySubcommand) {
  const auto r = run_ssvdag("--help");
  EXPECT_EQ(r.code, 0) << r.out;
  for (const char* s : kSubcommands) EXPECT_NE(r.out.find(s), std::string::npos) << s << " missing from:\n" << r.out;
  const auto b = run_ssvdag("build --help");
  EXPECT_EQ(b.code, 0) << b.out;
  EXPECT_NE(b.out.find("psvo"), std::string::npos) << b.out;
}

TEST_F(CliUsage, UnknownSubcommandIsNamedWithTheKnownOnes) {
  const auto r = run_ssvdag("bogus --levels 3");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("unknown subcommand 'bogus'"), std::string::npos) << r.out;
  for (const char* s : kSubcommands) EXPECT_NE(r.out.find(s), std::string::npos) << s << " missing from: " << r.out;
  // No subcommand at all is still CLI11's usage error.
  EXPECT_EQ(run_ssvdag("").code, 2);
}

TEST_F(CliUsage, PsvoIsListedInTheErrorAndTheSummaryTable) {
  const auto bad = run_ssvdag("build proc:plant -L 4 --structures svdag,octree -o " + at("x"));
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.out.find("unknown structure 'octree'"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("psvo"), std::string::npos) << bad.out;
  const auto ok = run_ssvdag("build proc:plant -L 5 -j 1 --structures svdag,psvo -o " + at("b"));
  ASSERT_EQ(ok.code, 0) << ok.out;
  EXPECT_NE(ok.out.find("\n  psvo "), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find("\n  svdag "), std::string::npos) << ok.out;
}

TEST_F(CliUsage, RenderJsonIsOneRecordOfTheRun) {
  ASSERT_EQ(run_ssvdag("build proc:plant -L 5 -j 1 -q --structures ssvdag -o " + at("b")).code, 0);
  const auto r = run_ssvdag("render " + at("b/ssvdag.ssv") + " --backend cpu --width 48 --height 27 --frames 2 --out " +
                            at("r.png") + " --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);  // the whole output: one JSON object
  EXPECT_EQ(j["backend"], "cpu");
  EXPECT_EQ(j["width"], 48);
  EXPECT_EQ(j["height"], 27);
  EXPECT_EQ(j["frames"], 2);
  EXPECT_EQ(j["structure"]["format"], "ssvdag");
  EXPECT_EQ(j["primary_rays"], 48 * 27);  // per frame
  EXPECT_GT(j["hit_pixels"].get<uint64_t>(), 0u);
  EXPECT_LE(j["hit_pixels"].get<uint64_t>(), 48u * 27u);
  EXPECT_EQ(j["hit_voxel_hash"].get<std::string>().size(), 16u);
  EXPECT_TRUE(fs::exists(at("r.png")));
}

TEST_F(CliUsage, ProgressLinesShowOnATerminalOnly) {
  if (run_shell("command -v script").code != 0) GTEST_SKIP() << "no script(1) to give the command a terminal";
  const std::string build = ssv::test::ssvdag_exe() + " build proc:plant -L 6 -j 1 -o " + at("b");
  const auto tty = run_shell("script -qec '" + build + "' /dev/null");
  ASSERT_EQ(tty.code, 0) << tty.out;
  EXPECT_NE(tty.out.find("\rvoxelize + reduce: "), std::string::npos) << tty.out;
  const auto pipe = run_shell(build + "2");
  ASSERT_EQ(pipe.code, 0) << pipe.out;
  EXPECT_EQ(pipe.out.find("voxelize + reduce"), std::string::npos) << pipe.out;
  // The sweep's line: done/total and what runs.
  const std::string cfg = at("s.json");
  ASSERT_EQ(run_shell("printf '%s' '{\"datasets\": [\"proc:plant\"], \"levels\": [4], \"structures\": [\"svdag\"]}' > " +
                      cfg).code, 0);
  const auto sweep = run_shell("script -qec '" + ssv::test::ssvdag_exe() + " sweep " + cfg + " --out " + at("o") +
                               "' /dev/null");
  ASSERT_EQ(sweep.code, 0) << sweep.out;
  EXPECT_NE(sweep.out.find("\r[0/1] building proc:plant L4"), std::string::npos) << sweep.out;
  EXPECT_NE(sweep.out.find("\r[1/1] proc:plant L4 "), std::string::npos) << sweep.out;
}

}  // namespace
