// Root cube placement: centred on the bounding box (default) or anchored at its low corner.
#include <gtest/gtest.h>

#include "common/errors.h"
#include "common/grid.h"

namespace ssv {
namespace {

TEST(GridForBounds, CentredAndLowCornerPlaceTheSameCube) {
  const std::array<double, 3> lo{1, -2, 3}, hi{5, 0, 4};  // extents 4, 2, 1
  const GridSpec c = grid_for_bounds(lo, hi, 5);
  const GridSpec k = grid_for_bounds(lo, hi, 5, RootPlacement::kLowCorner);
  EXPECT_EQ(c.size, 4.0);
  EXPECT_EQ(k.size, 4.0);
  EXPECT_EQ(c.origin, (std::array<double, 3>{1, -3, 1.5}));
  EXPECT_EQ(k.origin, lo);
  EXPECT_EQ(grid_for_bounds(lo, hi, 5, RootPlacement::kCentred).origin, c.origin);
  EXPECT_THROW(grid_for_bounds(lo, lo, 5, RootPlacement::kLowCorner), InputError);
}

TEST(GridForBounds, PlacementNamesRoundTrip) {
  for (RootPlacement p : {RootPlacement::kCentred, RootPlacement::kLowCorner})
    EXPECT_EQ(parse_placement(placement_name(p)), p);
  EXPECT_FALSE(parse_placement("center").has_value());
}

}  // namespace
}  // namespace ssv
