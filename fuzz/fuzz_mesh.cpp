// Mesh readers: the input is the content of a file named FUZZ_MESH_NAME ("fuzz.obj",
// "fuzz.ply", ..., "fuzz.zip"). FUZZ_MESH_NAME "gz": the first byte picks the format
// inside the .gz, the rest is the compressed file. A mesh that reads is voxelized at 16^3,
// so the voxelizer sees whatever geometry a reader lets through.
#include <array>
#include <cstdint>
#include <string>

#include "builders/mesh/scene_load.h"
#include "builders/voxelize/voxelize.h"
#include "common/grid.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string name = FUZZ_MESH_NAME;
  if (name == "gz") {
    if (size == 0) return 0;
    static const char* const inner[] = {"fuzz.obj.gz", "fuzz.ply.gz", "fuzz.off.gz", "fuzz.stl.gz"};
    name = inner[data[0] % 4];
    ++data, --size;
  }
  ssv::fuzz::expect_clear_outcome([&] {
    const ssv::TriangleSoup soup = ssv::read_mesh_bytes(std::string(reinterpret_cast<const char*>(data), size), name);
    std::array<double, 3> lo, hi;
    soup.bounds(lo, hi);
    const ssv::GridSpec g = ssv::grid_for_bounds(lo, hi, 4);
    ssv::voxelize(soup, g, 1, [](std::span<const ssv::Brick>) {});
  });
  return 0;
}
