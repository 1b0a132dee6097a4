#pragma once
// Entry points for scene input: mesh files (OBJ, PLY, OFF, STL, optionally .gz / .zip)
// and the built-in procedural scenes ("proc:<name>").
#include <filesystem>
#include <string>
#include <vector>

#include "builders/mesh/triangle_soup.h"

namespace ssv {

// Reads a mesh file into a triangle soup. Polygons are fan-triangulated; every face is
// kept, manifold or not. Throws InputError naming the file on any problem: missing or
// unreadable, unknown format, truncated or corrupt, no triangles, non-finite coordinates,
// face indices out of range.
TriangleSoup read_mesh(const std::filesystem::path& path, SceneInfo* info = nullptr);
// The same for bytes already in memory, read as the content of a file called `name` (its
// extension picks the format, .gz and .zip included). The fuzz targets' entry point.
TriangleSoup read_mesh_bytes(std::string bytes, const std::string& name, SceneInfo* info = nullptr);

// Names of the built-in procedural scenes, without the "proc:" prefix.
std::vector<std::string> procedural_scene_names();
// Builds a procedural scene by name (without prefix); deterministic. Throws InputError on
// an unknown name.
TriangleSoup make_procedural_scene(const std::string& name);

// "proc:<name>" or a mesh path. A relative path that does not exist as given is looked
// up under data_root (the --data-root flag, $SSVDAG_DATA, or ../shared/data/meshes).
TriangleSoup load_scene(const std::string& spec, const std::filesystem::path& data_root, SceneInfo* info);

// Hex sha256 of a byte string (what SceneInfo::sha256 records for a file's bytes).
std::string sha256_of_bytes(const std::string& bytes);

// The data root: explicit if non-empty, else $SSVDAG_DATA, else ../shared/data/meshes
// relative to the current directory or to the source tree when that exists, else empty.
std::filesystem::path default_data_root(const std::string& explicit_root = {});

}  // namespace ssv
