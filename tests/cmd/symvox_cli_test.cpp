// `ssvdag import` and `ssvdag export --to symvox` through the real executable: every
// format round-trips a built scene voxel for voxel, and a damaged file is exit 4 with a
// message naming it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "structures/decode.h"
#include "structures/structure_file.h"
#include "tests/test_exe.h"

namespace {

namespace fs = std::filesystem;
using ssv::test::run_ssvdag;

std::vector<ssv::Brick> bricks_of(const fs::path& p) {
  const ssv::Structure s = ssv::load_structure(p);
  std::vector<ssv::Brick> all;
  ssv::decode_bricks(s, [&](std::span<const ssv::Brick> b) { all.insert(all.end(), b.begin(), b.end()); });
  return all;
}

class SymvoxCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ssvdag_symvox_cli_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string at(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(SymvoxCli, ExportImportEveryFormatKeepsTheVoxels) {
  ASSERT_EQ(run_ssvdag("build proc:statue -L 6 -q --structures svo,svdag,ussvdag,ssvdag -o " + at("b")).code, 0);
  const auto expect = bricks_of(dir_ / "b" / "svo.ssv");
  ASSERT_FALSE(expect.empty());
  for (const std::string from : {"svo", "svdag", "ussvdag", "ssvdag"})
    for (const std::string ext : {"svdag", "ussvdag", "ssvdag"}) {
      const std::string theirs = at(from + "." + ext), back = at(from + "_" + ext + ".ssv");
      const auto e = run_ssvdag("export " + at("b/" + from + ".ssv") + " --to symvox --out " + theirs);
      ASSERT_EQ(e.code, 0) << e.out;
      EXPECT_NE(e.out.find("." + ext + ", 6 levels"), std::string::npos) << e.out;
      const auto i = run_ssvdag("import " + theirs + " --out " + back);
      ASSERT_EQ(i.code, 0) << i.out;
      EXPECT_NE(i.out.find("their nodes per level: 1 "), std::string::npos) << i.out;
      EXPECT_EQ(bricks_of(back), expect) << from << " -> " << ext;
      EXPECT_EQ(ssv::load_structure(back).info().format, *ssv::parse_format(ext));
    }
  // Into another of our structures than the file's own.
  ASSERT_EQ(run_ssvdag("import " + at("svdag.ssvdag") + " --structure svo -q --out " + at("x.ssv")).code, 0);
  EXPECT_EQ(bricks_of(dir_ / "x.ssv"), expect);
}

TEST_F(SymvoxCli, DamagedFilesExitFourNamingTheFile) {
  ASSERT_EQ(run_ssvdag("build proc:plant -L 5 -q --structures svdag -o " + at("b")).code, 0);
  ASSERT_EQ(run_ssvdag("export " + at("b/svdag.ssv") + " --to symvox -q --out " + at("ok.svdag")).code, 0);
  std::string bytes;
  {
    std::ifstream f(at("ok.svdag"), std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(f), {});
  }
  std::ofstream(at("cut.svdag"), std::ios::binary) << bytes.substr(0, bytes.size() - 3);
  const auto r = run_ssvdag("import " + at("cut.svdag") + " --out " + at("x.ssv"));
  EXPECT_EQ(r.code, 4) << r.out;
  EXPECT_NE(r.out.find(at("cut.svdag") + ": truncated"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "x.ssv"));
  // A .svdag read as .ssvdag: the counts do not fit.
  fs::copy_file(at("ok.svdag"), at("ok.ssvdag"));
  EXPECT_EQ(run_ssvdag("import " + at("ok.ssvdag") + " --out " + at("x.ssv")).code, 4);
  EXPECT_EQ(run_ssvdag("import " + at("missing.svdag") + " --out " + at("x.ssv")).code, 3);
  EXPECT_EQ(run_ssvdag("import " + at("ok.bin") + " --out " + at("x.ssv")).code, 2);
  EXPECT_EQ(run_ssvdag("export " + at("b/svdag.ssv") + " --to symvox --out " + at("t.bin")).code, 2);
  EXPECT_EQ(run_ssvdag("export " + at("b/svdag.ssv") + " --to vdb --out " + at("t.svdag")).code, 2);
}

}  // namespace
