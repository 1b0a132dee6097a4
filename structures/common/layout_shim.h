/* Shims that let one layout header compile both as C++ (the encoders, the decoder and the
   reference tracer) and as GLSL 4.50 (the shader tracer). A layout reads its structure
   through an abstract word buffer, as PNanoVDB does:
     ssv_read32(buf, i)  the i-th 32-bit word of the structure's buffer
     ssv_read16(buf, i)  the i-th 16-bit half-word (little-endian halves of the words)
   In GLSL the program declares the buffer before including this file:
     layout(std430, binding = 0) readonly buffer SsvWords { uint ssv_words[]; };
   (or, for a structure larger than one buffer, several, and SSV_WORDS(i) to read them)
   and `buf` is a dummy argument. Headers use only the common subset: scalar uint math,
   no pointers, no recursion, out parameters through SSV_OUT. */
#ifndef SSV_LAYOUT_SHIM_H
#define SSV_LAYOUT_SHIM_H

#ifdef GL_core_profile
#define SSV_GLSL 1
#endif

#ifdef SSV_GLSL
#define SSV_FUNC
#define SSV_OUT(T) out T
#define ssv_uint uint
#define SSV_BUF uint
#define ssv_popcount(x) uint(bitCount(x))
#define ssv_findlsb(x) uint(findLSB(x))
#ifdef SSV_WORDS
/* A structure split over several storage buffers: the program defines SSV_WORDS(i). */
SSV_FUNC ssv_uint ssv_read32(SSV_BUF buf, ssv_uint i) { return SSV_WORDS(i); }
#else
SSV_FUNC ssv_uint ssv_read32(SSV_BUF buf, ssv_uint i) { return ssv_words[i]; }
#endif
#else
#include <cstdint>
typedef uint32_t ssv_uint;
struct ssv_buf_t {
  const uint32_t* words;
};
#define SSV_BUF ssv_buf_t
/* Always inlined: the tracer calls a format's child fetch at every descent, and a call
   (its tag returned through memory, the node's header read again) cost cube48pt's walk
   a quarter of its time when the compiler judged the function too large to inline. */
#define SSV_FUNC inline __attribute__((always_inline))
#define SSV_OUT(T) T&
#define ssv_popcount(x) ssv_uint(__builtin_popcount(x))
#define ssv_findlsb(x) ssv_uint(__builtin_ctz(x))  /* x != 0 */
SSV_FUNC ssv_uint ssv_read32(SSV_BUF buf, ssv_uint i) { return buf.words[i]; }
#endif

/* A word of the structure's head, its first SSV_HEAD_WORDS words (the level count, the flags
   and the per-level tables: what a format reads at every child fetch besides the node).
   A layout passes only indices below SSV_HEAD_WORDS here, as its level count bounds them
   (at most kMaxLevels = 20 levels, common/grid.h: cube48pt's four-word descriptors end
   before word 2 + 4 * 20).
   The shader program, compiled for one structure, holds the head as constants (it defines
   SSV_HEAD(i)), so the compiler folds what does not vary (raytrace/render/gl_frame.cpp). */
#define SSV_HEAD_WORDS 128u
#if defined(SSV_GLSL) && defined(SSV_HEAD)
SSV_FUNC ssv_uint ssv_read_head32(SSV_BUF buf, ssv_uint i) { return SSV_HEAD(i); }
#else
SSV_FUNC ssv_uint ssv_read_head32(SSV_BUF buf, ssv_uint i) { return ssv_read32(buf, i); }
#endif

/* On a little-endian host the C++ build reads half-words (and pairs of them) directly, one
   load instead of a load, shift and mask per read: the same values as the word arithmetic
   that GLSL and big-endian hosts use. */
#if !defined(SSV_GLSL) && defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
SSV_FUNC ssv_uint ssv_read16(SSV_BUF buf, ssv_uint i) {
  uint16_t v;
  __builtin_memcpy(&v, reinterpret_cast<const char*>(buf.words) + 2u * uint64_t(i), 2);
  return v;
}
/* Half-words i and i + 1 as one value, i's in the high half. */
SSV_FUNC ssv_uint ssv_read16_pair(SSV_BUF buf, ssv_uint i) {
  uint32_t v;
  __builtin_memcpy(&v, reinterpret_cast<const char*>(buf.words) + 2u * uint64_t(i), 4);
  return (v << 16u) | (v >> 16u);
}
#else
SSV_FUNC ssv_uint ssv_read16(SSV_BUF buf, ssv_uint i) {
  return (ssv_read32(buf, i >> 1u) >> ((i & 1u) * 16u)) & 0xFFFFu;
}
/* Two word reads, the second the first again where the pair lies in one word (i even),
   and no branch: on Mesa llvmpipe a read inside a branch that only some lanes take cost
   more than the second read (raytrace/README.md). */
SSV_FUNC ssv_uint ssv_read16_pair(SSV_BUF buf, ssv_uint i) {
  ssv_uint w = ssv_read32(buf, i >> 1u);
  ssv_uint x = ssv_read32(buf, (i >> 1u) + (i & 1u));
  return (i & 1u) == 0u ? ((w << 16u) | (w >> 16u)) : ((w & 0xFFFF0000u) | (x & 0xFFFFu));
}
#endif

/* Half-words taken by the pointers of slots below `slot` of a compact-layout header (2-bit
   code per slot: 00 none, 01 one half-word, 1b two; SSVDAG, cube48). Copying each code's
   high bit into its low bit turns 01 into one set bit and 1b into two: one popcount. */
SSV_FUNC ssv_uint ssv_code_halves_before(ssv_uint header, ssv_uint slot) {
  ssv_uint below = (1u << (2u * slot)) - 1u;
  return ssv_popcount((header | ((header >> 1u) & 0x5555u)) & below);
}

/* Voxel v (6-bit Morton index in its 4^3 brick) of a brick stored as two words, seen
   through reflection state t: mirroring axis a flips index bits a and a+3. */
SSV_FUNC ssv_uint ssv_brick_voxel(ssv_uint lo, ssv_uint hi, ssv_uint v, ssv_uint t) {
  ssv_uint s = v ^ (t | (t << 3u));
  return ((s < 32u ? lo : hi) >> (s & 31u)) & 1u;
}

/* A 2^3 grid (bit i = voxel i, i = x | y << 1 | z << 2) mirrored by reflection t: bit i
   moves to bit i ^ t, done as one swap of bit groups per mirrored axis. */
SSV_FUNC ssv_uint ssv_reflect8(ssv_uint g, ssv_uint t) {
  /* Branch-free: a tag varies from child to child, so branches on its bits mispredict. */
  ssv_uint m = 0u - (t & 1u);
  g = (g & ~m) | ((((g & 0x55u) << 1u) | ((g >> 1u) & 0x55u)) & m);
  m = 0u - ((t >> 1u) & 1u);
  g = (g & ~m) | ((((g & 0x33u) << 2u) | ((g >> 2u) & 0x33u)) & m);
  m = 0u - ((t >> 2u) & 1u);
  g = (g & ~m) | ((((g & 0x0Fu) << 4u) | ((g >> 4u) & 0x0Fu)) & m);
  return g;
}

#endif
