#pragma once
// Structures for tests, made as the builder makes them: a brick list on a unit grid, or a
// procedural scene voxelized on its own grid, reduced for a request and encoded.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "builders/mesh/scene_load.h"
#include "builders/voxelize/voxelize.h"
#include "structures/decode.h"
#include "structures/encode_all.h"
#include "structures/structure.h"
#include "tests/test_grids.h"

namespace ssv::test {

struct Reduced {
  Reducer::Result r;
  EncodeInput in;
};

// `codes` (voxel Morton codes) on a grid of 2^levels voxels of size 1.
inline Reduced reduce_codes(const std::vector<uint64_t>& codes, int levels, const StructureRequest& req) {
  Reducer red(reduce_options_for(req, levels));
  red.consume(to_bricks(codes));
  Reduced x{red.finish(), {}};
  x.in.grid.levels = levels;
  x.in.grid.size = 1;
  x.in.voxels = x.r.svo.voxels;
  return x;
}

inline Reduced reduce_scene(const std::string& name, int levels, const StructureRequest& req) {
  const TriangleSoup soup = make_procedural_scene(name);
  std::array<double, 3> lo, hi;
  soup.bounds(lo, hi);
  const GridSpec g = grid_for_bounds(lo, hi, levels);
  Reducer red(reduce_options_for(req, levels));
  voxelize(soup, g, 2, [&](std::span<const Brick> b) { red.consume(b); });
  Reduced x{red.finish(), {}};
  x.in = EncodeInput{g, x.r.svo.voxels};
  return x;
}

// Every requested format with both leaf sizes (2^3 grids gathered into bricks by the
// layout, and stored bricks); a format without the leaf-size option is built once.
inline std::vector<Structure> encode_both_leaves(const Reduced& x, StructureRequest req) {
  std::vector<Structure> all;
  const std::vector<Format> requested = req.formats;
  for (LeafSize leaf : {LeafSize::k2, LeafSize::k4}) {
    req.encode.leaf = leaf;
    req.formats.clear();
    for (Format f : requested)
      if (leaf == LeafSize::k2 || format_reads_leaf_size(f)) req.formats.push_back(f);
    for (Structure& s : encode_all(x.r, x.in, req)) {
      if (format_reads_leaf_size(s.info().format)) EXPECT_EQ(s.info().leaf, leaf);
      all.push_back(std::move(s));
    }
  }
  return all;
}

// How many structures encode_both_leaves() makes of `formats`.
inline size_t both_leaves_count(const std::vector<Format>& formats) {
  size_t n = 0;
  for (Format f : formats) n += format_reads_leaf_size(f) ? 2 : 1;
  return n;
}

// The voxels a structure decodes to, as sorted Morton codes (to_codes of its bricks).
inline std::vector<uint64_t> decoded_codes(const Structure& s) {
  std::vector<Brick> all;
  decode_bricks(s, [&](std::span<const Brick> b) { all.insert(all.end(), b.begin(), b.end()); });
  return to_codes(all);
}

// s with word `word` of its buffer set to `value` (the header as it was): corruption tests.
inline Structure with_word(const Structure& s, size_t word, uint32_t value) {
  std::vector<uint32_t> w(s.words().begin(), s.words().end());
  w[word] = value;
  return StructureFactory::make(s.info(), std::move(w));
}

}  // namespace ssv::test
