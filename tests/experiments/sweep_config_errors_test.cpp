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

TEST(SweepConfigErrors, AProductOfAxesPastTheRunLimitIsAnError) {
  std::string datasets, levels;
  for (int i = 0; i < 400; ++i) datasets += (i ? ",\"proc:a" : "\"proc:a") + std::to_string(i) + "\"";
  for (int i = 0; i < 300; ++i) levels += (i ? ",5" : "5");
  const std::string e = usage_error("{\"datasets\": [" + datasets + "], \"levels\": [" + levels + "]}");
  EXPECT_NE(e.find("more than 100000 runs"), std::string::npos) << e.substr(0, 200);
}

}  // namespace
}  // namespace ssv
