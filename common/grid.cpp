#include "common/grid.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/errors.h"

namespace ssv {

const char* placement_name(RootPlacement p) { return p == RootPlacement::kLowCorner ? "low-corner" : "centred"; }

std::optional<RootPlacement> parse_placement(const std::string& name) {
  if (name == "centred") return RootPlacement::kCentred;
  if (name == "low-corner") return RootPlacement::kLowCorner;
  return std::nullopt;
}

GridSpec grid_for_bounds(const std::array<double, 3>& lo, const std::array<double, 3>& hi, int levels,
                         RootPlacement placement) {
  if (levels < kMinLevels || levels > kMaxLevels)
    throw UsageError("levels must be in [" + std::to_string(kMinLevels) + ", " +
                     std::to_string(kMaxLevels) + "], got " + std::to_string(levels));
  double extent = 0;
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(lo[a]) || !std::isfinite(hi[a])) throw InputError("bounding box is not finite");
    extent = std::max(extent, hi[a] - lo[a]);
  }
  if (!(extent > 0)) throw InputError("bounding box has zero extent");
  GridSpec g;
  g.levels = levels;
  g.size = extent;
  for (int a = 0; a < 3; ++a)
    g.origin[a] = placement == RootPlacement::kLowCorner ? lo[a] : 0.5 * (lo[a] + hi[a]) - 0.5 * extent;
  return g;
}

}  // namespace ssv
