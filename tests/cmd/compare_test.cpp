// `ssvdag compare`: exit codes and messages through the real executable.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <regex>

#include "tests/test_exe.h"

namespace {

namespace fs = std::filesystem;
using ssv::test::run_ssvdag;

class Compare : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ssvdag_compare_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string f(const std::string& build, const std::string& format) { return (dir_ / build / (format + ".ssv")).string(); }
  fs::path dir_;
};

TEST_F(Compare, SameVoxelsAcrossFormatsExitZero) {
  ASSERT_EQ(run_ssvdag("build proc:plant -L 6 -q -o " + (dir_ / "b").string()).code, 0);
  for (const char* other : {"svdag", "esvdag", "ussvdag", "ssvdag"}) {
    const auto r = run_ssvdag("compare " + f("b", "svo") + " " + f("b", other));
    EXPECT_EQ(r.code, 0) << other << ": " << r.out;
    EXPECT_NE(r.out.find("same voxels"), std::string::npos) << r.out;
  }
}

TEST_F(Compare, DifferentScenesNameTheVoxelVerifyNamesAndBothCounts) {
  ASSERT_EQ(run_ssvdag("build proc:statue -L 6 -q --structures svdag,ssvdag -o " + (dir_ / "b").string()).code, 0);
  ASSERT_EQ(run_ssvdag("build proc:atrium -L 6 -q --structures svo,ssvdag -o " + (dir_ / "c").string()).code, 0);
  const auto r = run_ssvdag("compare " + f("b", "svdag") + " " + f("c", "svo"));
  EXPECT_EQ(r.code, 1) << r.out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex(R"(voxel (\(\d+, \d+, \d+\)) is in )"))) << r.out;
  const std::string voxel = m[1];
  // Both counts, each as its file's header records it.
  for (const auto& [build, format] : {std::pair{"b", "svdag"}, std::pair{"c", "svo"}}) {
    const auto s = run_ssvdag("stats --json " + f(build, format));
    std::smatch v;
    ASSERT_TRUE(std::regex_search(s.out, v, std::regex(R"("voxels": (\d+))"))) << s.out;
    EXPECT_NE(r.out.find(f(build, format) + ": " + v[1].str() + " voxels"), std::string::npos) << r.out;
  }
  // verify compares the voxelizer's stream with the swapped-in structure: the first
  // difference it names is the same voxel (statue's svdag is its voxelization).
  fs::copy_file(f("c", "ssvdag"), f("b", "ssvdag"), fs::copy_options::overwrite_existing);
  const auto v = run_ssvdag("verify " + (dir_ / "b").string());
  EXPECT_EQ(v.code, 1) << v.out;
  const auto c2 = run_ssvdag("compare " + f("b", "svdag") + " " + f("b", "ssvdag"));
  EXPECT_EQ(c2.code, 1);
  EXPECT_NE(v.out.find("ssvdag   FAILED: voxel " + voxel), std::string::npos) << v.out << r.out;
  EXPECT_NE(c2.out.find("voxel " + voxel), std::string::npos) << c2.out;
}

TEST_F(Compare, OtherGridsAndMissingFiles) {
  ASSERT_EQ(run_ssvdag("build proc:plant -L 5 -q --structures svo -o " + (dir_ / "a").string()).code, 0);
  ASSERT_EQ(run_ssvdag("build proc:plant -L 6 -q --structures svo -o " + (dir_ / "b").string()).code, 0);
  const auto r = run_ssvdag("compare " + f("a", "svo") + " " + f("b", "svo"));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("different grids"), std::string::npos) << r.out;
  const auto m = run_ssvdag("compare " + f("a", "svo") + " " + (dir_ / "absent.ssv").string());
  EXPECT_EQ(m.code, 3) << m.out;
  EXPECT_NE(m.out.find("absent.ssv"), std::string::npos) << m.out;
  EXPECT_EQ(run_ssvdag("compare " + f("a", "svo")).code, 2);
}

}  // namespace
