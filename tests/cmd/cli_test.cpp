// Drives the real ssvdag executable: exit codes, messages, no half-written output, and
// byte-identical structure files for any thread count.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/test_exe.h"

namespace {

namespace fs = std::filesystem;

using ssv::test::ExeRun;
ExeRun run(const std::string& args) { return ssv::test::run_ssvdag(args); }

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ssvdag_cli_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void write(const std::string& name, const std::string& text) { std::ofstream(dir_ / name, std::ios::binary) << text; }
  fs::path dir_;
};

TEST_F(Cli, BuildVerifyStatsOnAProceduralScene) {
  const auto b = run("build proc:plant --levels 7 --out " + (dir_ / "b").string());
  ASSERT_EQ(b.code, 0) << b.out;
  for (const char* f : {"svo", "svdag", "esvdag", "ussvdag", "ssvdag"}) {
    EXPECT_TRUE(fs::exists(dir_ / "b" / (std::string(f) + ".ssv"))) << f;
    EXPECT_NE(b.out.find(f), std::string::npos);
  }
  const auto rec = nlohmann::json::parse(slurp(dir_ / "b" / "build.json"));
  EXPECT_EQ(rec["schema_version"], 1);
  EXPECT_EQ(rec["resolution"], 128);
  EXPECT_GT(rec["voxels"].get<uint64_t>(), 1000u);
  for (const char* k : {"read", "voxelize", "reduce", "encode", "write", "total"}) EXPECT_TRUE(rec["timings_s"].contains(k)) << k;
  EXPECT_EQ(rec["structures"]["ssvdag"]["matching"], "exact");
  EXPECT_EQ(rec["structures"]["ssvdag"]["ordering"], "refs");
  EXPECT_LE(rec["structures"]["ssvdag"]["nodes"].get<uint64_t>(), rec["structures"]["svdag"]["nodes"].get<uint64_t>());
  const auto v = run("verify " + (dir_ / "b").string());
  EXPECT_EQ(v.code, 0) << v.out;
  EXPECT_EQ(std::count(v.out.begin(), v.out.end(), '\n'), 5) << v.out;
  const auto s = run("stats --json " + (dir_ / "b" / "ssvdag.ssv").string());
  ASSERT_EQ(s.code, 0) << s.out;
  EXPECT_EQ(nlohmann::json::parse(s.out)["nodes"], rec["structures"]["ssvdag"]["nodes"]);
}

// The placement is recorded and verify re-voxelizes with it: the same build checked as
// if it were centred fails where the two placements give different voxels.
TEST_F(Cli, LowCornerPlacementIsRecordedAndVerified) {
  const auto b = run("build proc:plant --levels 6 --structures svdag,ssvdag --placement low-corner --out " + (dir_ / "b").string());
  ASSERT_EQ(b.code, 0) << b.out;
  auto rec = nlohmann::json::parse(slurp(dir_ / "b" / "build.json"));
  EXPECT_EQ(rec["grid"]["placement"], "low-corner");
  EXPECT_EQ(rec["grid"]["origin"], rec["input"]["bounds_min"]);
  EXPECT_EQ(run("verify " + (dir_ / "b").string()).code, 0);
  const auto c = run("build proc:plant --levels 6 --structures svdag --out " + (dir_ / "c").string());
  ASSERT_EQ(c.code, 0) << c.out;
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "c" / "build.json"))["grid"]["placement"], "centred");
  rec["grid"]["placement"] = "centred";
  write("b/build.json", rec.dump());
  EXPECT_EQ(run("verify " + (dir_ / "b").string()).code, 1);
  EXPECT_NE(run("build proc:plant --levels 6 --placement middle --out " + (dir_ / "d").string()).code, 0);
}

TEST_F(Cli, VerifyNamesTheFirstDifferingVoxel) {
  ASSERT_EQ(run("build proc:statue -L 6 --structures svdag,ssvdag -o " + (dir_ / "b").string()).code, 0);
  // Swap in a structure of another scene at the same level: loads fine, decodes wrong.
  ASSERT_EQ(run("build proc:atrium -L 6 --structures ssvdag -o " + (dir_ / "c").string()).code, 0);
  fs::copy_file(dir_ / "c" / "ssvdag.ssv", dir_ / "b" / "ssvdag.ssv", fs::copy_options::overwrite_existing);
  const auto v = run("verify " + (dir_ / "b").string());
  EXPECT_EQ(v.code, 1) << v.out;
  EXPECT_NE(v.out.find("svdag    OK"), std::string::npos) << v.out;
  EXPECT_NE(v.out.find("ssvdag   FAILED: voxel ("), std::string::npos) << v.out;
}

TEST_F(Cli, VerifyRejectsACorruptFile) {
  ASSERT_EQ(run("build proc:plant -L 6 --structures esvdag -o " + (dir_ / "b").string()).code, 0);
  std::string bytes = slurp(dir_ / "b" / "esvdag.ssv");
  bytes[bytes.size() / 2] ^= 1;
  std::ofstream(dir_ / "b" / "esvdag.ssv", std::ios::binary) << bytes;
  const auto v = run("verify " + (dir_ / "b").string());
  EXPECT_EQ(v.code, 1) << v.out;
  EXPECT_NE(v.out.find("checksum"), std::string::npos) << v.out;
  const auto s = run("stats " + (dir_ / "b" / "esvdag.ssv").string());
  EXPECT_EQ(s.code, 4) << s.out;
  EXPECT_NE(s.out.find("esvdag.ssv"), std::string::npos) << s.out;
}

TEST_F(Cli, BadInputFailsCleanlyNamingTheFile) {
  write("empty.obj", "# nothing\n");
  write("nan.obj", "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n");
  write("point.obj", "v 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3\n");
  write("mesh.xyz", "v 0 0 0\n");
  for (const char* name : {"empty.obj", "nan.obj", "point.obj", "mesh.xyz", "absent.obj"}) {
    const fs::path out = dir_ / (std::string("out_") + name);
    const auto r = run("build " + (dir_ / name).string() + " -L 5 -o " + out.string());
    EXPECT_EQ(r.code, 3) << name << ": " << r.out;
    EXPECT_NE(r.out.find(name), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(out / "build.json")) << name;
    EXPECT_FALSE(fs::exists(out / "svdag.ssv")) << name;
  }
  EXPECT_EQ(run("build proc:nope -L 5 -o " + (dir_ / "x").string()).code, 3);
  EXPECT_EQ(run("build proc:plant -L 5 --structures svdag,octree -o " + (dir_ / "x").string()).code, 2);
  EXPECT_EQ(run("build proc:plant -L 40 -o " + (dir_ / "x").string()).code, 2);
  EXPECT_EQ(run("frobnicate").code, 2);
}

TEST_F(Cli, StructureFilesAreByteIdenticalForAnyThreadCount) {
  for (const char* opts : {"", " --matching paper --ordering refs-per-word --no-pointer-compaction"}) {
    ASSERT_EQ(run(std::string("build proc:atrium -L 8 -j 1 -q -o ") + (dir_ / "t1").string() + opts).code, 0);
    ASSERT_EQ(run(std::string("build proc:atrium -L 8 -j 2 -q -o ") + (dir_ / "t2").string() + opts).code, 0);
    ASSERT_EQ(run(std::string("build proc:atrium -L 8 -j 2 -q -o ") + (dir_ / "t3").string() + opts).code, 0);
    for (const char* f : {"svo", "svdag", "esvdag", "ussvdag", "ssvdag"}) {
      const std::string a = slurp(dir_ / "t1" / (std::string(f) + ".ssv"));
      EXPECT_FALSE(a.empty());
      EXPECT_EQ(a, slurp(dir_ / "t2" / (std::string(f) + ".ssv"))) << f << opts;
      EXPECT_EQ(a, slurp(dir_ / "t3" / (std::string(f) + ".ssv"))) << f << opts;
    }
    // -j 2 reduces the reflective graph on a thread of its own, -j 1 does not.
    const auto r1 = nlohmann::json::parse(slurp(dir_ / "t1" / "build.json"));
    const auto r2 = nlohmann::json::parse(slurp(dir_ / "t2" / "build.json"));
    EXPECT_FALSE(r1["reducer"]["threaded"].get<bool>());
    EXPECT_EQ(r1["reducer"]["worker_cpu_s"].get<double>(), 0.0);
    EXPECT_TRUE(r2["reducer"]["threaded"].get<bool>());
    EXPECT_GT(r2["reducer"]["worker_cpu_s"].get<double>(), 0.0);
  }
}

TEST_F(Cli, ProgressEveryLogsLinesWithTheProjectedTime) {
  const auto b = run("build proc:statue -L 9 -q --progress-every 0.0001 -o " + (dir_ / "p").string() + " 2>&1");
  ASSERT_EQ(b.code, 0) << b.out;
  EXPECT_EQ(b.out.find('\r'), std::string::npos);  // lines for a log, no redraws
  EXPECT_NE(b.out.find("voxelize + reduce: "), std::string::npos) << b.out;
  EXPECT_NE(b.out.find(" % done, "), std::string::npos) << b.out;
  EXPECT_NE(b.out.find("to go (projected)"), std::string::npos) << b.out;
  EXPECT_NE(b.out.find(" s to go"), std::string::npos) << b.out;  // a projection once work is done
  EXPECT_NE(b.out.find("about ? to go"), std::string::npos) << b.out;  // none from the first chunk
  EXPECT_NE(b.out.find("resident\n"), std::string::npos) << b.out;
  EXPECT_EQ(run("build proc:statue -L 6 -q --progress-every 0 -o " + (dir_ / "q").string()).code, 2);
}

TEST_F(Cli, SymvoxMatchingBuildsVerifiesAndIsThreadIndependent) {
  const std::string common = "build proc:atrium -L 8 -q --structures ussvdag,ssvdag -o ";
  ASSERT_EQ(run(common + (dir_ / "s1").string() + " -j 1 --matching symvox").code, 0);
  ASSERT_EQ(run(common + (dir_ / "s2").string() + " -j 2 --matching symvox").code, 0);
  ASSERT_EQ(run(common + (dir_ / "e").string()).code, 0);
  for (const char* f : {"ussvdag", "ssvdag"})
    EXPECT_EQ(slurp(dir_ / "s1" / (std::string(f) + ".ssv")), slurp(dir_ / "s2" / (std::string(f) + ".ssv"))) << f;
  const auto s = nlohmann::json::parse(slurp(dir_ / "s1" / "build.json"));
  const auto e = nlohmann::json::parse(slurp(dir_ / "e" / "build.json"));
  EXPECT_EQ(s["structures"]["ssvdag"]["matching"], "symvox");
  const auto& sn = s["structures"]["ssvdag"]["nodes_per_level"];
  const auto& en = e["structures"]["ssvdag"]["nodes_per_level"];
  for (size_t l = 0; l < en.size(); ++l) EXPECT_GE(sn[l].get<uint64_t>(), en[l].get<uint64_t>()) << l;
  const auto v = run("verify " + (dir_ / "s1").string());
  EXPECT_EQ(v.code, 0) << v.out;
  const auto st = run("stats --json " + (dir_ / "s1" / "ssvdag.ssv").string());
  ASSERT_EQ(st.code, 0) << st.out;
  EXPECT_EQ(nlohmann::json::parse(st.out)["matching"], "symvox");
}

TEST_F(Cli, ExactMatchingNeverHasMoreNodesThanPaper) {
  for (const char* scene : {"plant", "statue", "atrium"}) {
    ASSERT_EQ(run(std::string("build proc:") + scene + " -L 8 -q --structures ussvdag,ssvdag -o " + (dir_ / "e").string()).code, 0);
    ASSERT_EQ(run(std::string("build proc:") + scene + " -L 8 -q --matching paper --structures ussvdag,ssvdag -o " +
                  (dir_ / "p").string()).code, 0);
    const auto e = nlohmann::json::parse(slurp(dir_ / "e" / "build.json"));
    const auto p = nlohmann::json::parse(slurp(dir_ / "p" / "build.json"));
    EXPECT_EQ(p["structures"]["ssvdag"]["matching"], "paper");
    const auto& en = e["structures"]["ssvdag"]["nodes_per_level"];
    const auto& pn = p["structures"]["ssvdag"]["nodes_per_level"];
    for (size_t l = 0; l < en.size(); ++l) EXPECT_LE(en[l].get<uint64_t>(), pn[l].get<uint64_t>()) << scene << " level " << l;
  }
}

}  // namespace
