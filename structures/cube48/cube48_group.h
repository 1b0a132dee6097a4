#pragma once
// The 48 symmetries of the cube (the full octahedral group): 6 axis permutations times
// 8 reflections, acting on octree nodes about their centre.
//
// Transform t = 8 * p + r (t in 0..47, 0 the identity). Applied to a point x of a cube
// of side n: first y[i] = x[kPerm[p][i]], then y[i] = n - 1 - y[i] for each bit i of r.
// A node's child at slot s (x | y << 1 | z << 2) moves to slot apply_slot(t, s), and
// its content is transformed by the same t, so one table per level is never needed.
// Groups of transforms are held as 64-bit sets (bit t).
#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>

namespace ssv::cube48 {

inline constexpr unsigned kCount = 48;
inline constexpr uint8_t kPerm[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};

// The point (x[0], x[1], x[2]) of a cube of side n transformed by t.
constexpr void apply_point(unsigned t, const uint32_t x[3], uint32_t n, uint32_t y[3]) {
  const unsigned p = t / 8, r = t % 8;
  for (int i = 0; i < 3; ++i) {
    y[i] = x[kPerm[p][i]];
    if (r >> i & 1u) y[i] = n - 1 - y[i];
  }
}

constexpr unsigned apply_slot_direct(unsigned t, unsigned s) {
  const uint32_t x[3] = {s & 1u, s >> 1 & 1u, s >> 2 & 1u};
  uint32_t y[3] = {};
  apply_point(t, x, 2, y);
  return y[0] | y[1] << 1 | y[2] << 2;
}

struct Tables {
  uint8_t slot[kCount][8]{};      // slot[t][s]: where child slot s goes
  uint8_t compose[kCount][kCount]{};  // compose[a][b] = a after b: (a o b)(x) = a(b(x))
  uint8_t inverse[kCount]{};
  constexpr Tables() {
    for (unsigned t = 0; t < kCount; ++t)
      for (unsigned s = 0; s < 8; ++s) slot[t][s] = uint8_t(apply_slot_direct(t, s));
    // The action on the 8 corners is faithful: a transform is known by its slot map.
    for (unsigned a = 0; a < kCount; ++a)
      for (unsigned b = 0; b < kCount; ++b)
        for (unsigned c = 0; c < kCount; ++c) {
          bool same = true;
          for (unsigned s = 0; s < 8 && same; ++s) same = slot[c][s] == slot[a][slot[b][s]];
          if (same) {
            compose[a][b] = uint8_t(c);
            if (c == 0) inverse[a] = uint8_t(b);
            break;
          }
        }
  }
};
inline constexpr Tables kTables{};

constexpr unsigned apply_slot(unsigned t, unsigned s) { return kTables.slot[t][s]; }
constexpr unsigned compose(unsigned a, unsigned b) { return kTables.compose[a][b]; }
constexpr unsigned inverse(unsigned t) { return kTables.inverse[t]; }

// A 2^3 grid (bit s = voxel at slot s) transformed by t.
constexpr uint8_t apply8(unsigned t, uint8_t mask) {
  uint8_t r = 0;
  for (unsigned s = 0; s < 8; ++s)
    if (mask >> s & 1u) r |= uint8_t(1u << apply_slot(t, s));
  return r;
}

// The smallest t o h over h in the subgroup: the representative of the coset t S. Two
// pointers (t1, c) and (t2, c) give the same geometry iff their reductions modulo c's
// stabiliser are equal.
constexpr unsigned reduce(unsigned t, uint64_t subgroup) {
  if (subgroup == 1) return t;  // the trivial stabiliser, most nodes': nothing to reduce
  unsigned best = t;
  for (uint64_t rest = subgroup; rest; rest &= rest - 1) best = std::min(best, compose(t, unsigned(std::countr_zero(rest))));
  return best;
}

}  // namespace ssv::cube48
