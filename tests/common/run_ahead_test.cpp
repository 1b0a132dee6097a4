// run_ahead: chunks consumed in order, each slot read before it is filled again, the same
// result for one and two threads, and an error on either side rethrown on the caller's.
#include "common/run_ahead.h"

#include <gtest/gtest.h>

#include <span>
#include <stdexcept>
#include <vector>

namespace ssv {
namespace {

std::vector<size_t> consumed(size_t chunks, int threads, size_t depth) {
  std::vector<std::vector<size_t>> slots(depth);
  std::vector<size_t> seen;
  run_ahead(chunks, threads, std::span<std::vector<size_t>>(slots),
            [](size_t k, std::vector<size_t>& s) { s.assign(100, k); },
            [&](size_t k, const std::vector<size_t>& s) {
              // A producer that ran past the window would have refilled this slot.
              for (size_t v : s) EXPECT_EQ(v, k);
              seen.push_back(s.front());
            });
  return seen;
}

TEST(RunAhead, ConsumesEveryChunkInOrderWithAnyThreadsAndDepth) {
  std::vector<size_t> expect(500);
  for (size_t k = 0; k < expect.size(); ++k) expect[k] = k;
  for (int threads : {1, 2})
    for (size_t depth : {1, 2, 4}) EXPECT_EQ(consumed(500, threads, depth), expect) << threads << " threads, depth " << depth;
  EXPECT_TRUE(consumed(0, 2, 4).empty());
  EXPECT_EQ(consumed(1, 2, 4), std::vector<size_t>{0});
}

TEST(RunAhead, RethrowsTheErrorOfEitherSide) {
  std::vector<int> slots(3);
  for (int threads : {1, 2}) {
    EXPECT_THROW(run_ahead(
                     100, threads, std::span<int>(slots),
                     [](size_t k, int&) {
                       if (k == 37) throw std::runtime_error("produce");
                     },
                     [](size_t, const int&) {}),
                 std::runtime_error);
    size_t last = 0;
    EXPECT_THROW(run_ahead(
                     100, threads, std::span<int>(slots), [](size_t, int&) {},
                     [&](size_t k, const int&) {
                       last = k;
                       if (k == 50) throw std::runtime_error("consume");
                     }),
                 std::runtime_error);
    EXPECT_EQ(last, 50u);
  }
}

}  // namespace
}  // namespace ssv
