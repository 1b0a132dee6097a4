// The sweep traces only views that exercise the structure: one that looks away from the
// scene is refused with an error naming scene, camera, level and fractions; records carry
// the hit and lit fractions and the view itself.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "common/atomic_file.h"
#include "common/errors.h"
#include "experiments/sweep.h"

namespace ssv {
namespace {

namespace fs = std::filesystem;

class SweepViews : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ssvdag_sweep_views_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  SweepConfig config(const std::string& camera) {
    auto j = nlohmann::json::parse(R"({
      "name": "v", "datasets": ["proc:plant"], "levels": [5], "structures": ["svdag"], "threads": 2,
      "trace": {"cameras": ["overview"], "width": 32, "height": 18, "frames": 1,
                "views": {"proc:plant": {
                  "overview": {"eye": [1.45, 1.10, 1.65], "target": [0.5, 0.42, 0.5], "fov": 30, "light": [1.6, 2.2, 0.9]},
                  "away": {"eye": [0.5, 0.5, 2.0], "target": [0.5, 0.5, 3.0], "light": [0.5, 2.0, 2.0]},
                  "dark": {"eye": [1.45, 1.10, 1.65], "target": [0.5, 0.42, 0.5], "fov": 30, "light": [0.5, -1.0, 0.5]}}}},
      "repeats": {"calibrations": 1}
    })");
    j["trace"]["cameras"] = {camera};
    return parse_sweep_config(j, "test");
  }
  SweepOptions options() {
    SweepOptions o;
    o.out = dir_;
    return o;
  }
  fs::path dir_;
};

std::string refusal(const SweepConfig& c, const SweepOptions& o) {
  try {
    run_sweep(c, o);
  } catch (const InputError& e) {
    return e.what();
  }
  return {};
}

TEST_F(SweepViews, RefusesAViewThatLooksAwayFromTheScene) {
  const std::string why = refusal(config("away"), options());
  ASSERT_FALSE(why.empty()) << "a view with no hit pixel was benchmarked";
  for (const char* part : {"proc:plant", "L5", "'away'", "0.0 % of pixels hit", "unfit"})
    EXPECT_NE(why.find(part), std::string::npos) << part << " missing from: " << why;
  EXPECT_FALSE(fs::exists(dir_ / "records") && !fs::is_empty(dir_ / "records")) << "no record of a refused view";
}

TEST_F(SweepViews, RefusesAViewItsLightDoesNotReach) {
  // Lit from below the floor: the plant's base plate shadows everything seen from above.
  const std::string why = refusal(config("dark"), options());
  ASSERT_FALSE(why.empty()) << "a view with no lit pixel was benchmarked";
  EXPECT_NE(why.find("of those lit"), std::string::npos) << why;
  // Without shadow rays the light does not matter.
  SweepConfig c = config("dark");
  for (auto& r : c.runs) r.trace->shadows = false;
  EXPECT_NO_THROW(run_sweep(c, options()));
}

TEST_F(SweepViews, RecordsCarryTheFractionsAndTheView) {
  run_sweep(config("overview"), options());
  size_t traced = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "records")) {
    const auto j = nlohmann::json::parse(read_file(e.path()));
    if (!j["trace"].is_object()) continue;
    ++traced;
    const auto& t = j["trace"];
    EXPECT_GE(t["hit_fraction"].get<double>(), kMinViewHitFraction);
    EXPECT_DOUBLE_EQ(t["hit_fraction"].get<double>(), t["hit_pixels"].get<double>() / t["primary_rays"].get<double>());
    EXPECT_DOUBLE_EQ(t["lit_fraction"].get<double>(), t["lit_pixels"].get<double>() / t["hit_pixels"].get<double>());
    EXPECT_GE(t["lit_fraction"].get<double>(), kMinViewLitFraction);
    EXPECT_EQ(t["view"]["fov"].get<double>(), 30.0);
  }
  EXPECT_EQ(traced, 1u);
}

TEST(SweepViewsConfig, AnUnknownCameraIsAConfigError) {
  // Checked when the config is read (meshes are not loaded for it), not after the builds.
  auto j = nlohmann::json::parse(R"({"datasets": ["conference/conference.obj.gz"], "levels": [5],
      "trace": {"cameras": ["center"]}})");
  EXPECT_NO_THROW(parse_sweep_config(j, "cfg"));
  j["datasets"].push_back("stanford-bunny/stanford-bunny.obj");
  try {
    parse_sweep_config(j, "cfg");
    FAIL() << "the bunny has no center view";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("no view named 'center' for stanford-bunny"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ssv
