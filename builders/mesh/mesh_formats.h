#pragma once
// Internal to builders/mesh: the readers mesh_read.cpp dispatches to besides OpenMesh's,
// and the .gz / .zip unpacking. Every function throws InputError prefixed by `where`.
#include <cctype>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>

#include "builders/mesh/triangle_soup.h"
#include "common/errors.h"

namespace ssv::mesh_detail {

[[noreturn]] inline void fail(const std::string& where, const std::string& what) {
  throw InputError(where + ": " + what);
}

inline std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}
// Extension without the dot, lower case ("" if none).
inline std::string ext_of(const std::filesystem::path& p) {
  std::string e = p.extension().string();
  if (!e.empty() && e[0] == '.') e.erase(0, 1);
  return lower(e);
}
inline bool known_mesh_ext(const std::string& e) { return e == "obj" || e == "ply" || e == "off" || e == "stl"; }

// OBJ and STL are parsed here, not by OpenMesh: its OBJ reader removes repeated indices
// inside a face and drops faces left with fewer than 3 distinct vertices, its STL reader
// drops triangles with two equal vertices and reads "nan" as 0. Both keep every face as
// written (degenerate ones included: the conservative voxelizer marks the segment or
// point they cover), reject any coordinate that is not a finite float, and allocate in
// proportion to the bytes present. *polygons: faces before triangulation.
TriangleSoup read_obj(const std::string& data, const std::string& where, uint64_t* polygons);
TriangleSoup read_stl(const std::string& data, const std::string& where, uint64_t* polygons);

// gzip (or zlib) data -> bytes; concatenated members are read, trailing junk is an error.
std::string gunzip(const std::string& in, const std::string& where);
// The single mesh entry of a zip archive -> (entry name, bytes).
std::pair<std::string, std::string> unzip_single_mesh(const std::string& in, const std::string& where);

}  // namespace ssv::mesh_detail
