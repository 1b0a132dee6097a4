// Degenerate faces survive reading (OpenMesh's OBJ and STL readers dropped them), reach
// the voxelizer, and are counted; non-finite ascii STL values and headers announcing more
// elements than the file can hold are errors. Read through read_mesh_bytes, the entry
// point the fuzz targets use, which reads as read_mesh does.
#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "builders/mesh/scene_load.h"
#include "builders/voxelize/voxelize.h"
#include "common/errors.h"

namespace {

using ssv::InputError;
using ssv::SceneInfo;
using ssv::TriangleSoup;
using Vec = std::array<float, 3>;

std::string binary_stl(const std::vector<std::array<Vec, 3>>& tris) {
  std::string s(80, ' ');
  const auto put = [&](const void* p, size_t n) { s.append(static_cast<const char*>(p), n); };
  const uint32_t n = uint32_t(tris.size());
  put(&n, 4);
  for (const auto& t : tris) {
    const float normal[3] = {0, 0, 1};
    put(normal, 12);
    for (const Vec& v : t) put(v.data(), 12);
    s.append(2, '\0');
  }
  return s;
}

std::string ascii_stl(const std::vector<std::array<std::string, 3>>& tris) {
  std::string s = "solid t\n";
  for (const auto& t : tris) {
    s += "facet normal 0 0 1\nouter loop\n";
    for (const std::string& v : t) s += "vertex " + v + "\n";
    s += "endloop\nendfacet\n";
  }
  return s + "endsolid t\n";
}

std::string error_of(const std::string& bytes, const std::string& name) {
  try {
    ssv::read_mesh_bytes(bytes, name);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

uint64_t voxels_of(const TriangleSoup& soup, const ssv::GridSpec& g) {
  uint64_t n = 0;
  ssv::voxelize(soup, g, 1, [&](std::span<const ssv::Brick> bs) {
    for (const ssv::Brick& b : bs) n += uint64_t(std::popcount(b.bits));
  });
  return n;
}

TEST(MeshReadDegenerate, ObjFacesWithRepeatedIndicesAreKeptAndCounted) {
  // A segment (1 1 2), a point (3 3 3) and a quad with a repeated corner (1 2 2 3 -> the
  // degenerate 1 2 2 and the proper 1 2 3), beside one proper triangle.
  SceneInfo info;
  const TriangleSoup s = ssv::read_mesh_bytes(
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 1 2\nf 3 3 3\nf 1 2 2 3\n", "d.obj", &info);
  const std::vector<std::array<uint32_t, 3>> want = {{0, 1, 2}, {0, 0, 1}, {2, 2, 2}, {0, 1, 1}, {0, 1, 2}};
  EXPECT_EQ(s.triangles, want);
  EXPECT_EQ(info.polygons, 4u);
  EXPECT_EQ(info.triangles, 5u);
  EXPECT_EQ(info.degenerate, 3u);
}

TEST(MeshReadDegenerate, StlTrianglesWithEqualVerticesAreKeptAndCounted) {
  const std::vector<std::array<Vec, 3>> tris = {
      {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}}, {{{0, 0, 0}, {0, 0, 0}, {0, 0, 1}}}, {{{1, 1, 1}, {1, 1, 1}, {1, 1, 1}}}};
  for (const std::string& bytes :
       {binary_stl(tris), ascii_stl({{{"0 0 0", "1 0 0", "0 1 0"}}, {{"0 0 0", "0 0 0", "0 0 1"}}, {{"1 1 1", "1 1 1", "1 1 1"}}})}) {
    SceneInfo info;
    const TriangleSoup s = ssv::read_mesh_bytes(bytes, "d.stl", &info);
    ASSERT_EQ(s.triangle_count(), 3u);
    EXPECT_EQ(info.degenerate, 2u);
    EXPECT_EQ(s.vertices[s.triangles[2][0]], (Vec{1, 1, 1}));
  }
}

TEST(MeshReadDegenerate, ADegenerateFaceReachesTheVoxelizer) {
  // A flat triangle at z = 0 and a segment face up the z axis: the voxels along the
  // segment are set (the voxelizer marks what a degenerate triangle touches).
  const std::string verts = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n";
  const TriangleSoup with = ssv::read_mesh_bytes(verts + "f 1 2 3\nf 1 4 4\n", "s.obj");
  const TriangleSoup without = ssv::read_mesh_bytes(verts + "f 1 2 3\n", "s.obj");
  std::array<double, 3> lo, hi;
  with.bounds(lo, hi);
  EXPECT_EQ(hi[2], 1.0);  // the segment is part of the scene's extent
  const ssv::GridSpec g = ssv::grid_for_bounds(lo, hi, 4);
  EXPECT_GE(voxels_of(with, g), voxels_of(without, g) + 8);  // a column of at least 8 more voxels
}

TEST(MeshReadDegenerate, AsciiStlNonFiniteOrMalformedValuesAreErrors) {
  for (const char* bad : {"nan", "-nan", "inf", "1e39", "abc", "1.0x", "0x1p3"}) {
    const std::string msg = error_of(ascii_stl({{{"0 0 0", std::string("1 ") + bad + " 0", "0 1 0"}}}), "n.stl");
    EXPECT_NE(msg.find("line 5"), std::string::npos) << bad << ": " << msg;
    EXPECT_NE(msg.find("not a finite float"), std::string::npos) << bad << ": " << msg;
  }
  // Values below the smallest float are not errors: they round to zero, as strtof does.
  EXPECT_EQ(ssv::read_mesh_bytes(ascii_stl({{{"0 0 1e-50", "1 0 0", "0 1 0"}}}), "t.stl").vertices[0][2], 0.0f);
  EXPECT_NE(error_of("solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nendloop\nendfacet\nendsolid t\n", "f.stl")
                .find("fewer than 3"),
            std::string::npos);
  EXPECT_NE(error_of("solid t\nfacet 0 0 1\nendsolid t\n", "g.stl").find("expected 'facet normal"), std::string::npos);
}

TEST(MeshReadDegenerate, ObjMalformedFaceReferencesAreErrorsNamingTheLine) {
  const std::string v = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  EXPECT_NE(error_of(v + "f 1 x 3\n", "m.obj").find("line 4: face record with a malformed vertex reference 'x'"),
            std::string::npos);
  EXPECT_NE(error_of(v + "f 1 2\nf 1 2 3\n", "m.obj").find("line 4: face 1 has 2 vertex references"), std::string::npos);
  // Forward references (a face before its vertices) still read, as with OpenMesh.
  EXPECT_EQ(ssv::read_mesh_bytes("f 1 2 3\n" + v, "fwd.obj").triangle_count(), 1u);
  // Relative references and texture / normal indices.
  EXPECT_EQ(ssv::read_mesh_bytes(v + "vt 0 0\nvn 0 0 1\nf -3/1/1 -2//1 -1/1\n", "rel.obj").triangles,
            (std::vector<std::array<uint32_t, 3>>{{0, 1, 2}}));
}

TEST(MeshReadDegenerate, HeadersAnnouncingMoreThanTheFileHoldsFailBeforeAllocating) {
  // 4 G vertices in a few bytes: a clear error, not an allocation of 48 GiB (under the
  // sanitizers and the fuzzers a huge allocation is itself a failure).
  const std::string tail = "property float x\nproperty float y\nproperty float z\nend_header\n";
  for (const char* fmt : {"ascii", "binary_little_endian"}) {
    const std::string msg =
        error_of(std::string("ply\nformat ") + fmt + " 1.0\nelement vertex 4294967295\n" + tail + "0 0 0\n", "h.ply");
    EXPECT_NE(msg.find("announces 4294967295 vertex"), std::string::npos) << msg;
  }
  // Exactly enough bytes is not an error of the header (3 binary floats: 12 bytes).
  std::string one = "ply\nformat binary_little_endian 1.0\nelement vertex 1\n" + tail;
  one.append(12, '\0');
  EXPECT_NE(error_of(one, "one.ply").find("no triangles"), std::string::npos);
  EXPECT_NE(error_of("OFF\n4294967295 1 0\n0 0 0\n", "h.off").find("more than"), std::string::npos);
  std::string stl(80, ' ');
  stl += std::string("\xff\xff\xff\xff", 4);
  EXPECT_NE(error_of(stl, "h.stl").find("truncated or corrupt binary STL"), std::string::npos);
}

}  // namespace
