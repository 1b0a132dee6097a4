// Sweep configs the fuzzer (fuzz/fuzz_sweep_config.cpp) showed to escape as something
// other than a config error: a field of the wrong JSON type, axes whose product has no
// bound. Each must be a UsageError naming the file.
#include <gtest/gtest.h>

#include <string>

#include <nlohmann/json.hpp>

#include "common/errors.h"
#include "experiments/sweep.h"

namespace ssv {
namespace {

std::string usage_error(const std::string& text) {
  try {
    parse_sweep_config(nlohmann::json::parse(text), "cfg.json");
  } catch (const UsageError& e) {
    return e.what();
  }
  return "(no UsageError)";
}

TEST(SweepConfigErrors, FieldsOfTheWrongTypeAreConfigErrors) {
  for (const char* text : {
           R"({"name": 5, "datasets": ["proc:plant"], "levels": [5]})",
           R"({"threads": "two", "datasets": ["proc:plant"], "levels": [5]})",
           R"({"datasets": ["proc:plant"], "levels": [5], "trace": {"width": "wide"}})",
           R"({"datasets": ["proc:plant"], "levels": [5], "trace": {"max_levels": [8]}})",
           R"({"datasets": ["proc:plant"], "levels": [5], "trace": 3})",
           R"({"datasets": ["proc:plant"], "levels": [5], "reference_storage": {"max_levels": "all"}})",
       }) {
    const std::string e = usage_error(text);
    EXPECT_EQ(e.rfind("cfg.json: ", 0), 0u) << text << " -> " << e;
  }
}

TEST(SweepConfigErrors, IntegersMustBeJsonIntegersThatFitAnInt) {
  // fuzz/corpus/sweep_config/crash-level-1e90-d77f81d8.json: a level of 6.7e89 reached
  // nlohmann's double -> int cast (undefined behaviour; UBSan aborted). 2^32 + 5 wrapped to a
  // valid level 5 and 5.5 was read as 5, silently.
  for (const char* level : {"666666666666666666666666666666666666666666666666666666666666666666666666", "4294967301",
                            "5.5", "-4294967291", "1e3"}) {
    const std::string e = usage_error(std::string(R"({"datasets": ["proc:plant"], "levels": [)") + level + "]}");
    EXPECT_NE(e.find("'levels' element must be an integer"), std::string::npos) << level << " -> " << e;
  }
  const std::string base = R"({"datasets": ["proc:plant"], "levels": [5], )";
  EXPECT_NE(usage_error(base + R"("threads": 1e90})").find("'threads' must be an integer"), std::string::npos);
  EXPECT_NE(usage_error(base + R"("trace": {"width": 4294967297}})").find("'width' must be an integer"), std::string::npos);
  EXPECT_NE(usage_error(base + R"("trace": {"width": 0}})").find("width and height must be 1 to 16384"), std::string::npos);
  EXPECT_NE(usage_error(base + R"("trace": {"frames": -1}})").find("frames must be 1 to 10000"), std::string::npos);
  EXPECT_NE(usage_error(base + R"("repeats": {"builds": 4294967297}})").find("repeats.builds"), std::string::npos);
  EXPECT_NE(usage_error(base + R"("axes": {"leaf_size": [4294967298]}})").find("leaf_size"), std::string::npos);
  EXPECT_NE(usage_error(base + R"("reference_storage": {"max_levels": 9e99}})").find("'max_levels' must be an integer"),
            std::string::npos);
  // Plain integers still read.
  EXPECT_EQ(parse_sweep_config(nlohmann::json::parse(base + R"("threads": 3})"), "t").threads, 3);
}

TEST(SweepConfigErrors, AProductOfAxesPastTheRunLimitIsAnError) {
  std::string datasets, levels;
  for (int i = 0; i < 400; ++i) datasets += (i ? ",\"proc:a" : "\"proc:a") + std::to_string(i) + "\"";
  for (int i = 0; i < 300; ++i) levels += (i ? ",5" : "5");
  const std::string e = usage_error("{\"datasets\": [" + datasets + "], \"levels\": [" + levels + "]}");
  EXPECT_NE(e.find("more than 100000 runs"), std::string::npos) << e.substr(0, 200);
}

}  // namespace
}  // namespace ssv
