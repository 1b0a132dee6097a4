// The format registry: complete entries, unique names and ids, lookups that agree, the
// layout headers embedded for the GL program, and an entry's options matching what its
// encoder reads.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "common/errors.h"
#include "structures/common/glsl_source.h"
#include "structures/decode.h"
#include "structures/encode_all.h"
#include "structures/registry.h"
#include "tests/test_formats.h"
#include "tests/test_build.h"
#include "tests/test_grids.h"

namespace ssv {
namespace {

TEST(Registry, EntriesAreCompleteAndUnique) {
  std::set<std::string> names;
  std::set<uint32_t> ids;
  ASSERT_FALSE(registered_formats().empty());
  for (const FormatEntry* e : registered_formats()) {
    EXPECT_TRUE(names.insert(e->name).second) << e->name;
    EXPECT_TRUE(ids.insert(uint32_t(e->id)).second) << e->name;
    EXPECT_NE(std::string(e->description), "") << e->name;
    EXPECT_TRUE(e->encode && e->validate && e->open_cursor) << e->name;
    EXPECT_EQ(find_format(e->name), e);
    EXPECT_EQ(&format_entry(e->id), e);
    EXPECT_EQ(std::string(format_name(e->id)), e->name);
    EXPECT_EQ(parse_format(e->name), e->id);
  }
  EXPECT_EQ(find_format("no-such-format"), nullptr);
  EXPECT_THROW(format_entry(Format(0xFFFF)), FormatError);
  EXPECT_STREQ(format_name(Format(0xFFFF)), "?");
}

// The GL program includes the registered header from the binary's embedded sources.
TEST(Registry, TraversableLayoutsAreEmbedded) {
  int traversable = 0;
  for (const FormatEntry* e : registered_formats()) {
    if (!e->traversable()) continue;
    ++traversable;
    const std::string src = inline_embedded(e->layout_header);
    EXPECT_NE(src.find(std::string(e->layout_prefix) + "_child_mask"), std::string::npos) << e->name;
    EXPECT_NE(src.find(std::string(e->layout_prefix) + "_has_child"), std::string::npos) << e->name;
    EXPECT_NE(src.find(std::string(e->layout_prefix) + "_leaf"), std::string::npos) << e->name;
  }
  EXPECT_GT(traversable, 0);
}

// The options an entry declares are the ones that change its bytes: an option it does not
// read leaves the buffer unchanged, and the recorded info keeps it at its default.
TEST(Registry, UndeclaredOptionsDoNotChangeTheBytes) {
  const auto codes = test::make_grid(test::GridKind::kRepeatedMirrored, 6, 9);
  for (Format f : test::all_formats()) {
    const FormatEntry& e = format_entry(f);
    auto build = [&](Matching m, EncodeOptions opt) {
      StructureRequest req;
      req.formats = {f};
      req.matching = m;
      req.encode = opt;
      const test::Reduced x = test::reduce_codes(codes, 6, req);
      Structure s = std::move(encode_all(x.r, x.in, req).front());
      validate_structure(s);
      return std::vector<uint32_t>(s.words().begin(), s.words().end());
    };
    const auto base = build(Matching::kExact, {});
    if (!e.options.matching) EXPECT_EQ(build(Matching::kPaper, {}), base) << e.name;
    if (!e.options.ordering) EXPECT_EQ(build(Matching::kExact, {Ordering::kRefsPerWord, true, {}}), base) << e.name;
    if (!e.options.compaction) EXPECT_EQ(build(Matching::kExact, {Ordering::kRefs, false, {}}), base) << e.name;
    if (!e.options.leaf_size) {
      EXPECT_EQ(build(Matching::kExact, {Ordering::kRefs, true, LeafSize::k2}), base) << e.name;
      EXPECT_EQ(build(Matching::kExact, {Ordering::kRefs, true, LeafSize::k4}), base) << e.name;
    } else {
      const LeafSize other = e.default_leaf == LeafSize::k2 ? LeafSize::k4 : LeafSize::k2;
      EXPECT_NE(build(Matching::kExact, {Ordering::kRefs, true, other}), base) << e.name;
    }
  }
}

}  // namespace
}  // namespace ssv
