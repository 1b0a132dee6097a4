#pragma once
// The exact triangle mesh as an Embree 3 scene, placed in a structure's grid space
// (voxel cell i spans [i, i+1) per axis), so that an SsvRay means the same line to Embree
// as to the voxel tracer and both report hits as the same ray parameter t. The mesh is
// the reference the voxel tracer's accuracy is measured against.
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "builders/mesh/triangle_soup.h"
#include "common/grid.h"
#include "raytrace/cpu/cpu_tracer.h"

namespace ssv {

// How rays are handed to Embree: one at a time (rtcIntersect1) or in packets of 16
// consecutive rays (rtcIntersect16; consecutive primary rays are neighbours in a row).
enum class EmbreeMode { kSingle, kPacket16 };
const char* embree_mode_name(EmbreeMode m);  // "single", "packet16"

class EmbreeScene {
 public:
  // Builds the BVH (robust, high quality) over every triangle of the soup, each vertex
  // mapped to grid space in double precision, then rounded to float. Degenerate
  // triangles are kept (Embree never reports a hit on them). build_threads caps
  // Embree's own worker threads (0: Embree's default, all hardware threads). Throws
  // Error when Embree reports a failure.
  EmbreeScene(const TriangleSoup& soup, const GridSpec& grid, int build_threads = 0);
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  // The closest hit parameter t in [0, ray.tmax] of every ray (+inf for a miss), written
  // to t_out (same size as rays). The rays are split into runs of `chunk` consecutive rays
  // (e.g. one image row) handed out to `threads` threads.
  void intersect(std::span<const SsvRay> rays, std::span<float> t_out, int threads, size_t chunk = 1024,
                 EmbreeMode mode = EmbreeMode::kSingle) const;
  std::vector<float> intersect(std::span<const SsvRay> rays, int threads, size_t chunk = 1024,
                               EmbreeMode mode = EmbreeMode::kSingle) const;
  // As intersect (single rays), and the geometric normal of each hit triangle, unit length,
  // in grid space ({0,0,0} for a miss): what the accuracy classification needs to tell a
  // quantisation error of the hit surface from a hit on other geometry. Not timed.
  void intersect_with_normals(std::span<const SsvRay> rays, std::span<float> t_out,
                              std::span<std::array<float, 3>> normal_out, int threads, size_t chunk = 1024) const;

  uint64_t triangles() const { return triangles_; }
  double build_seconds() const { return build_seconds_; }  // steady clock, commit included
  // "Embree 3.13.5" as the library reports it.
  static std::string version();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  uint64_t triangles_ = 0;
  double build_seconds_ = 0;
};

}  // namespace ssv
