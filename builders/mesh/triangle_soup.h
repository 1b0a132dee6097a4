#pragma once
// A triangle soup: what every mesh reader and procedural scene produces, and all the
// voxelizer needs. No connectivity, no attributes; non-manifold input is kept as is.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace ssv {

struct TriangleSoup {
  std::vector<std::array<float, 3>> vertices;
  std::vector<std::array<uint32_t, 3>> triangles;  // indices into vertices

  size_t triangle_count() const { return triangles.size(); }
  // Axis-aligned bounds over the vertices the triangles use.
  void bounds(std::array<double, 3>& lo, std::array<double, 3>& hi) const;
  // Triangles whose edge cross product is exactly zero (repeated or collinear vertices).
  uint64_t degenerate_count() const;
};

// What was read and from where; recorded in build.json.
struct SceneInfo {
  std::string name;        // the path as given, or "proc:<name>"
  std::string resolved;    // absolute path, or the procedural name
  std::string sha256;      // of the file's bytes as stored (compressed if .gz/.zip); empty for proc:
  uint64_t triangles = 0;  // after triangulation
  uint64_t polygons = 0;   // faces in the file before triangulation
  uint64_t degenerate = 0;
};

}  // namespace ssv
