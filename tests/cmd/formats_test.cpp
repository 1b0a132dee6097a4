// `ssvdag formats`: the registry as the user sees it, and experiments/formats.json (what
// the report reads for records without a binary at hand) equal to the binary's output.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "common/atomic_file.h"
#include "structures/registry.h"
#include "tests/test_exe.h"

namespace ssv {
namespace {

TEST(FormatsCommand, JsonListsEveryRegisteredStructure) {
  const auto r = test::run_shell(test::ssvdag_exe() + " formats --json 2>/dev/null");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["formats"].size(), registered_formats().size());
  size_t i = 0;
  for (const FormatEntry* e : registered_formats()) {
    const auto& f = j["formats"][i++];
    EXPECT_EQ(f["name"], e->name);
    EXPECT_EQ(f["id"], uint32_t(e->id));
    EXPECT_EQ(f["graph"], source_graph_name(e->graph));
    EXPECT_EQ(f["traversable"], e->traversable());
  }
}

TEST(FormatsCommand, TableNamesEveryStructure) {
  const auto r = test::run_ssvdag("formats");
  ASSERT_EQ(r.code, 0) << r.out;
  for (const FormatEntry* e : registered_formats()) EXPECT_NE(r.out.find(e->description), std::string::npos) << e->name;
}

TEST(FormatsCommand, CommittedRegistryJsonIsCurrent) {
  const auto r = test::run_shell(test::ssvdag_exe() + " formats --json 2>/dev/null");
  ASSERT_EQ(r.code, 0);
  EXPECT_EQ(read_file(std::string(SSVDAG_SOURCE_DIR) + "/experiments/formats.json"), r.out)
      << "regenerate it: build/ssvdag formats --json > experiments/formats.json";
}

}  // namespace
}  // namespace ssv
