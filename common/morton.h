#pragma once
// 3D Morton codes. Bit 3k is x bit k, 3k+1 is y bit k, 3k+2 is z bit k, so the low three
// bits of a code are the child slot (x | y<<1 | z<<2) inside its parent node, and a
// reflection T (3-bit mask x,y,z) moves slot i to slot i ^ T.
#include <cstdint>

namespace ssv {

constexpr uint64_t morton_spread(uint32_t v) {
  uint64_t x = v & 0x1FFFFFu;
  x = (x | x << 32) & 0x1F00000000FFFFull;
  x = (x | x << 16) & 0x1F0000FF0000FFull;
  x = (x | x << 8) & 0x100F00F00F00F00Full;
  x = (x | x << 4) & 0x10C30C30C30C30C3ull;
  x = (x | x << 2) & 0x1249249249249249ull;
  return x;
}

constexpr uint32_t morton_compact(uint64_t x) {
  x &= 0x1249249249249249ull;
  x = (x ^ (x >> 2)) & 0x10C30C30C30C30C3ull;
  x = (x ^ (x >> 4)) & 0x100F00F00F00F00Full;
  x = (x ^ (x >> 8)) & 0x1F0000FF0000FFull;
  x = (x ^ (x >> 16)) & 0x1F00000000FFFFull;
  x = (x ^ (x >> 32)) & 0x1FFFFFull;
  return static_cast<uint32_t>(x);
}

constexpr uint64_t morton_encode(uint32_t x, uint32_t y, uint32_t z) {
  return morton_spread(x) | morton_spread(y) << 1 | morton_spread(z) << 2;
}

struct Coord3 {
  uint32_t x, y, z;
  friend constexpr bool operator==(const Coord3&, const Coord3&) = default;
};

constexpr Coord3 morton_decode(uint64_t m) {
  return {morton_compact(m), morton_compact(m >> 1), morton_compact(m >> 2)};
}

}  // namespace ssv
