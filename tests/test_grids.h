#pragma once
// Small voxel grids for tests: explicit voxel sets turned into the brick stream the
// voxelizer would emit, plus brute-force subtree enumeration.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <vector>

#include "common/grid.h"
#include "common/morton.h"

namespace ssv::test {

struct SplitMix {
  uint64_t s;
  uint64_t next() {
    uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  uint32_t below(uint32_t n) { return uint32_t(next() % n); }
  double unit() { return double(next() >> 11) * 0x1.0p-53; }
};

// Voxel Morton codes -> sorted bricks.
inline std::vector<Brick> to_bricks(std::vector<uint64_t> codes) {
  std::sort(codes.begin(), codes.end());
  codes.erase(std::unique(codes.begin(), codes.end()), codes.end());
  std::vector<Brick> out;
  for (uint64_t c : codes) {
    if (out.empty() || out.back().code != c >> 6) out.push_back({c >> 6, 0});
    out.back().bits |= uint64_t(1) << (c & 63);
  }
  return out;
}

inline std::vector<uint64_t> to_codes(const std::vector<Brick>& bricks) {
  std::vector<uint64_t> out;
  for (const Brick& b : bricks)
    for (unsigned i = 0; i < 64; ++i)
      if (b.bits >> i & 1) out.push_back(b.code << 6 | i);
  return out;
}

// Structured and random grids of side 2^levels.
enum class GridKind { kRandomSparse, kRandomDense, kSphereShell, kRepeatedMirrored };

inline std::vector<uint64_t> make_grid(GridKind kind, int levels, uint64_t seed) {
  const uint32_t n = 1u << levels;
  SplitMix rng{seed};
  std::vector<uint64_t> v;
  switch (kind) {
    case GridKind::kRandomSparse:
      for (uint32_t i = 0; i < n * n; ++i) v.push_back(morton_encode(rng.below(n), rng.below(n), rng.below(n)));
      break;
    case GridKind::kRandomDense:
      // Random 4^3 motifs from a small alphabet, so subtrees repeat.
      for (uint32_t z = 0; z < n; ++z)
        for (uint32_t y = 0; y < n; ++y)
          for (uint32_t x = 0; x < n; ++x) {
            const uint64_t h = ((x / 4) * 73856093u) ^ ((y / 4) * 19349663u) ^ ((z / 4) * 83492791u) ^ seed;
            if ((h % 5) == 0 && ((x ^ y ^ z ^ uint32_t(h)) & 1)) v.push_back(morton_encode(x, y, z));
          }
      break;
    case GridKind::kSphereShell: {
      const double c = n / 2.0 - 0.3, r = n * 0.4;
      for (uint32_t z = 0; z < n; ++z)
        for (uint32_t y = 0; y < n; ++y)
          for (uint32_t x = 0; x < n; ++x) {
            const double d = std::sqrt((x - c) * (x - c) + (y - c) * (y - c) + (z - c) * (z - c));
            if (std::abs(d - r) < 0.9) v.push_back(morton_encode(x, y, z));
          }
      break;
    }
    case GridKind::kRepeatedMirrored: {
      // One random 8^3 motif, placed in every octant of each 16^3 block mirrored or not.
      std::vector<std::array<uint32_t, 3>> motif;
      const uint32_t b = std::min(8u, n);
      for (int i = 0; i < 40; ++i) motif.push_back({rng.below(b), rng.below(b), rng.below(b)});
      for (uint32_t bz = 0; bz < n; bz += b)
        for (uint32_t by = 0; by < n; by += b)
          for (uint32_t bx = 0; bx < n; bx += b) {
            const unsigned t = rng.below(8);
            for (auto m : motif) {
              const uint32_t x = t & 1 ? b - 1 - m[0] : m[0], y = t & 2 ? b - 1 - m[1] : m[1],
                             z = t & 4 ? b - 1 - m[2] : m[2];
              v.push_back(morton_encode(bx + x, by + y, bz + z));
            }
          }
      break;
    }
  }
  if (v.empty()) v.push_back(morton_encode(n - 1, 0, n / 2));
  return v;
}

// Mirror a grid of side 2^levels along the axes in t.
inline std::vector<uint64_t> mirror_grid(const std::vector<uint64_t>& codes, int levels, unsigned t) {
  const uint32_t m = (1u << levels) - 1;
  std::vector<uint64_t> out;
  for (uint64_t c : codes) {
    Coord3 p = morton_decode(c);
    if (t & 1) p.x = m - p.x;
    if (t & 2) p.y = m - p.y;
    if (t & 4) p.z = m - p.z;
    out.push_back(morton_encode(p.x, p.y, p.z));
  }
  return out;
}

// Brute force: for each level l (0 = root ... L-1 = 2^3 grids), the number of distinct
// non-empty subtrees, each written out explicitly as its sorted local voxel coordinates;
// with `reflections`, subtrees equal under one of the 8 mirrors count once.
inline std::vector<uint64_t> brute_force_distinct(const std::vector<uint64_t>& codes_in, int L, bool reflections) {
  std::vector<uint64_t> codes = codes_in;
  std::sort(codes.begin(), codes.end());
  codes.erase(std::unique(codes.begin(), codes.end()), codes.end());
  std::vector<uint64_t> result;
  for (int l = 0; l < L; ++l) {
    const int sub = L - l;  // subtree side 2^sub
    const uint32_t side = 1u << sub;
    std::map<uint64_t, std::vector<std::array<uint32_t, 3>>> nodes;
    for (uint64_t c : codes) {
      const Coord3 p = morton_decode(c & ((uint64_t(1) << (3 * sub)) - 1));
      nodes[c >> (3 * sub)].push_back({p.x, p.y, p.z});
    }
    std::set<std::vector<uint64_t>> distinct;
    for (auto& [prefix, vox] : nodes) {
      std::vector<uint64_t> best;
      for (unsigned t = 0; t < (reflections ? 8u : 1u); ++t) {
        std::vector<uint64_t> k;
        for (auto v : vox) {
          const uint32_t x = t & 1 ? side - 1 - v[0] : v[0], y = t & 2 ? side - 1 - v[1] : v[1],
                         z = t & 4 ? side - 1 - v[2] : v[2];
          k.push_back(morton_encode(x, y, z));
        }
        std::sort(k.begin(), k.end());
        if (t == 0 || k < best) best = k;
      }
      distinct.insert(best);
    }
    result.push_back(distinct.size());
  }
  return result;
}

}  // namespace ssv::test
