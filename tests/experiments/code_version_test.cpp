// The sweep cache key's code versions: derived from each stage's sources at build time
// (scripts/code_hash.cmake), so changing a voxelizer, reducer or encoder source changes the
// key without anyone bumping a constant.
#include "experiments/code_version.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "experiments/sweep.h"

namespace ssv {
namespace {

namespace fs = std::filesystem;

const std::string kA(64, 'a'), kB(64, 'b');

TEST(CodeVersion, KeyChangesWhenAnyStageChanges) {
  const StageCodeVersions base{kA, kA, kA};
  EXPECT_EQ(build_code_key(base), build_code_key(StageCodeVersions{kA, kA, kA}));
  const StageCodeVersions vox{kB, kA, kA}, red{kA, kB, kA}, enc{kA, kA, kB};
  EXPECT_NE(build_code_key(vox), build_code_key(base));
  EXPECT_NE(build_code_key(red), build_code_key(base));
  EXPECT_NE(build_code_key(enc), build_code_key(base));
  EXPECT_NE(build_code_key(vox), build_code_key(red));
  EXPECT_NE(build_code_key(red), build_code_key(enc));
  // A change anywhere in a stage's hash prefix shows.
  std::string one = kA;
  one[11] = 'c';
  EXPECT_NE(build_code_key(StageCodeVersions{kA, one, kA}), build_code_key(base));
}

TEST(CodeVersion, ThisBuildHasAHashPerStage) {
  const StageCodeVersions& v = build_code_versions();
  const std::regex hex("[0-9a-f]{64}");
  EXPECT_TRUE(std::regex_match(v.voxelize, hex)) << v.voxelize;
  EXPECT_TRUE(std::regex_match(v.reduce, hex)) << v.reduce;
  EXPECT_TRUE(std::regex_match(v.encode, hex)) << v.encode;
  EXPECT_NE(v.voxelize, v.reduce);
  EXPECT_NE(v.reduce, v.encode);
}

// Runs scripts/code_hash.cmake on a small tree; returns {voxelize, reduce, encode}.
std::vector<std::string> hash_tree(const fs::path& src, const fs::path& out) {
  const std::string cmd = std::string("\"") + SSVDAG_CMAKE_COMMAND + "\" -DSRC=" + src.string() + " -DOUT=" + out.string() +
                          " -P " + SSVDAG_SOURCE_DIR + "/scripts/code_hash.cmake";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::stringstream ss;
  ss << std::ifstream(out).rdbuf();
  const std::string text = ss.str();
  std::vector<std::string> h;
  const std::regex q("\"([0-9a-f]{64})\"");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), q); it != std::sregex_iterator(); ++it)
    h.push_back((*it)[1]);
  EXPECT_EQ(h.size(), 3u) << text;
  h.resize(3);
  return h;
}

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

TEST(CodeVersion, EachStageHashFollowsItsOwnSources) {
  const fs::path dir = fs::temp_directory_path() / ("ssvdag_code_hash_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const fs::path src = dir / "src", out = dir / "gen.cpp";
  write(src / "builders/voxelize/voxelize.cpp", "v1");
  write(src / "builders/mesh/mesh_read.cpp", "m1");
  write(src / "common/morton.h", "mo1");
  write(src / "builders/reduce/reduce.cpp", "r1");
  write(src / "structures/svdag/svdag_encode.cpp", "e1");
  write(src / "raytrace/cpu/cpu_tracer.cpp", "t1");
  const auto h0 = hash_tree(src, out);
  EXPECT_EQ(hash_tree(src, out), h0) << "deterministic";
  write(src / "builders/reduce/reduce.cpp", "r2");
  const auto h1 = hash_tree(src, out);
  EXPECT_EQ(h1[0], h0[0]);
  EXPECT_NE(h1[1], h0[1]);
  EXPECT_EQ(h1[2], h0[2]);
  write(src / "structures/ssvdag/ssvdag_layout.h", "new file");  // a new file, two folders deep
  const auto h2 = hash_tree(src, out);
  EXPECT_EQ(h2[0], h1[0]);
  EXPECT_EQ(h2[1], h1[1]);
  EXPECT_NE(h2[2], h1[2]);
  write(src / "common/morton.h", "mo2");
  const auto h3 = hash_tree(src, out);
  EXPECT_NE(h3[0], h2[0]);
  EXPECT_EQ(h3[1], h2[1]);
  EXPECT_EQ(h3[2], h2[2]);
  fs::rename(src / "builders/mesh/mesh_read.cpp", src / "builders/mesh/mesh_parse.cpp");  // same content, new name
  EXPECT_NE(hash_tree(src, out)[0], h3[0]);
  write(src / "raytrace/cpu/cpu_tracer.cpp", "t2");  // not a build stage
  const auto h4 = hash_tree(src, out);
  write(src / "raytrace/cpu/cpu_tracer.cpp", "t3");
  EXPECT_EQ(hash_tree(src, out), h4);
  fs::remove_all(dir);
}

TEST(CodeVersion, SweepCacheFolderCarriesTheKey) {
  const fs::path dir = fs::temp_directory_path() / ("ssvdag_code_key_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const auto cfg = nlohmann::json::parse(R"({"name": "t", "datasets": ["proc:plant"], "levels": [5],
                                           "structures": ["svdag"], "repeats": {"calibrations": 1}})");
  SweepOptions o;
  o.out = dir;
  run_sweep(parse_sweep_config(cfg, "t"), o);
  const std::string key = build_code_key(build_code_versions());
  size_t folders = 0, keyed = 0;
  for (auto& e : fs::directory_iterator(dir / "cache")) {
    ++folders;
    const std::string name = e.path().filename().string();
    keyed += name.size() > key.size() && name.compare(name.size() - key.size(), key.size(), key) == 0;
  }
  EXPECT_EQ(folders, 1u);
  EXPECT_EQ(keyed, 1u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace ssv
