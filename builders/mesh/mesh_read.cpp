// Mesh input: OBJ, PLY (ascii / binary), OFF, STL (ascii / binary), optionally gzip- or
// zip-compressed, read through OpenMesh's IO layer into a TriangleSoup.
//
// Design
// ------
// * The file is read into memory once: its bytes give the sha256 recorded in SceneInfo,
//   and .gz / .zip inputs are unpacked in memory. OpenMesh then reads from an
//   std::istringstream over the (unpacked) bytes via IOManager().read(stream, ext, ...).
// * SoupImporter (an OpenMesh::IO::BaseImporter) receives vertices and polygons straight
//   from the readers and fan-triangulates polygons into the soup. There is no half-edge
//   mesh, so non-manifold faces ("complex edges"), bow-ties and duplicated faces are all
//   kept. No attributes are requested; every attribute callback is a no-op.
// * OpenMesh readers report almost nothing on damaged input (most return true on
//   truncation), so the reader adds its own checks around them; see "What OpenMesh does
//   with damaged files" below.
// * OpenMesh's reader modules are process-wide singletons with per-read state (the OBJ
//   reader's path, the PLY / OFF header options), so reads are serialized by a mutex.
//   While OpenMesh runs, its omerr()/omlog() output is captured instead of going to
//   stderr: on failure it is appended to the error message, on success it is dropped
//   (e.g. the OBJ reader's "Material file 'x.mtl' not found!" warning). A few messages
//   that OpenMesh writes straight to std::cerr (PLY "Unsupported entry type", OFF "Error in
//   file format") cannot be captured.
//
// What OpenMesh 9.0 does with damaged files (checked by reading its sources and by the
// tests in tests/builders/mesh/mesh_read_test.cpp) and what this file adds:
// * OBJ: two passes of std::getline + std::stringstream. A "v" line that does not parse
//   as three floats (cut short, "nan", "inf", out of float range, garbage) is skipped
//   silently, which shifts every later index. We count the "v" records ourselves and fail
//   on a mismatch. Faces: indices are passed through unchecked (0, too large or too
//   negative -> out of range; we fail). Non-numeric index tokens are skipped silently.
//   OpenMesh removes repeated indices inside a face ("f 1 2 2 3" becomes "f 1 2 3") and
//   drops faces left with fewer than 3 distinct vertices, so triangles with a repeated
//   index never reach us (they are not counted as degenerate either). A missing mtllib
//   file only prints a warning (captured and dropped here); the read goes on.
//   Truncation: a file cut inside its last line is detected when that line is a "v"
//   record with fewer than 3 coordinates (via the v count) or an "f" record with fewer
//   than 3 vertex references. NOT detectable: a cut exactly at a line end (indistinguishable
//   from a smaller mesh), a cut inside the last number of a line ("v 1 2 3.25" -> "v 1 2 3.2",
//   "f 10 11 12" -> "f 10 11 1"), and a cut after the 3rd reference of a polygon.
// * PLY and OFF, common: both readers loop over counts taken from the data and keep
//   extracting from a failed stream: the ascii readers return true on a truncated file
//   with fewer elements or with the last ones built from failed extractions, the OFF face
//   loop repeats the last face for the rest of the header's face count, and a face's
//   vertex count is read as unsigned ("-3" -> 4294967293 indices collected, i.e. a hang
//   and gigabytes). We set failbit/badbit in the stream's exception mask, so the first
//   failed extraction throws out of OpenMesh (caught here: "truncated or corrupt"); all
//   loops are then bounded by the data. The header's vertex/face counts reach the importer
//   through reserve() and are compared with what was read. Not detectable: a cut inside
//   the very last ascii number ("... 3 10 11 12" -> "... 3 10 11 1").
// * PLY: OpenMesh's header parser stops only at an "end_header" token and checks nothing
//   but badbit, so data ending inside the header, a non-numeric element count or version,
//   or a property line short of tokens makes it loop forever; it also indexes an empty
//   element list for a "property" before any "element". We check the header's shape first.
//   The binary reader itself returns false on a short read ("Unexpected end of file").
// * OFF: OpenMesh's stream reader uses header options (N/C/ST prefixes, BINARY) parsed by
//   a private can_u_read(istream) that IOManager's stream path never calls, and it does not
//   check the "OFF" magic; we call the public OFFReader().can_u_read(filename) on the real
//   file (or on a temporary copy of the header line for compressed input), which sets the
//   options and tells whether the header is OFF. OpenMesh reads the counts into
//   uninitialized variables, so we check that the counts line parses and fits the file
//   size first. Face colour values on a plain "OFF" file (no C prefix) are not supported
//   by OpenMesh: they misparse, and fail as corrupt or as an index out of range.
// * STL: OpenMesh merges vertices with identical coordinates and drops triangles with two
//   identical vertices (so those degenerate triangles are lost). For a stream the caller must
//   choose ascii or binary; we do: binary when the size is exactly 84 + 50 * count, ascii
//   when the text starts with "solid", otherwise a truncated/corrupt binary STL (error).
//   The binary reader does not notice short reads, hence the size rule; non-finite floats
//   in binary STL are checked by us before OpenMesh's vertex merging (NaN breaks its map).
//   ascii STL must end with an "endsolid" line (catches truncation except in the very last
//   word); "nan"/garbage coordinates in ascii STL are read as 0 by OpenMesh (not detectable
//   here).
// * After any format: no triangles, non-finite coordinates, and an all-coincident vertex
//   set (zero-extent bounding box) are errors. Degenerate triangles are not errors.
#include <algorithm>
#include <array>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <ostream>
#include <sstream>
#include <string>
#include <streambuf>
#include <string_view>
#include <system_error>
#include <vector>

#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/IO/reader/OFFReader.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <openssl/evp.h>
#include <unistd.h>
#include <zip.h>
#include <zlib.h>

#include "builders/mesh/scene_load.h"
#include "common/errors.h"

namespace fs = std::filesystem;

namespace ssv {
namespace {

// ---------------------------------------------------------------------------------------
// Importer: OpenMesh reader callbacks -> TriangleSoup.
class SoupImporter final : public OpenMesh::IO::BaseImporter {
 public:
  using VertexHandle = OpenMesh::VertexHandle;
  using FaceHandle = OpenMesh::FaceHandle;
  using HalfedgeHandle = OpenMesh::HalfedgeHandle;
  using EdgeHandle = OpenMesh::EdgeHandle;

  explicit SoupImporter(TriangleSoup& soup, size_t input_bytes) : soup_(soup), input_bytes_(input_bytes) {}

  // What the reader announced through reserve() (PLY and OFF headers); -1 if never called.
  int64_t expected_vertices = -1;
  int64_t expected_faces = -1;
  uint64_t polygons = 0;
  std::string error;  // first problem seen in a callback; the read is failed afterwards
  uint64_t bad_face = 0;   // 1-based number of the first face with an index out of range
  int64_t bad_index = 0;   // its offending 0-based index

  VertexHandle add_vertex(const OpenMesh::Vec3f& p) override {
    soup_.vertices.push_back({p[0], p[1], p[2]});
    return VertexHandle(int(soup_.vertices.size() - 1));
  }
  VertexHandle add_vertex(const OpenMesh::Vec3d& p) override {
    soup_.vertices.push_back({float(p[0]), float(p[1]), float(p[2])});
    return VertexHandle(int(soup_.vertices.size() - 1));
  }
  VertexHandle add_vertex() override {
    soup_.vertices.push_back({0.f, 0.f, 0.f});
    return VertexHandle(int(soup_.vertices.size() - 1));
  }
  void set_point(VertexHandle vh, const OpenMesh::Vec3f& p) override {
    if (vh.idx() >= 0 && size_t(vh.idx()) < soup_.vertices.size())
      soup_.vertices[size_t(vh.idx())] = {p[0], p[1], p[2]};
  }

  FaceHandle add_face(const VHandles& idx) override {
    if (!error.empty()) return FaceHandle();
    const size_t n = idx.size();
    const uint64_t nv = soup_.vertices.size();
    if (n < 3) {
      error = "face " + std::to_string(polygons + 1) + " has " + std::to_string(n) +
              " vertex references (fewer than 3)";
      return FaceHandle();
    }
    for (const VertexHandle& vh : idx)
      if (vh.idx() < 0 || uint64_t(vh.idx()) >= nv) {
        bad_face = polygons + 1;
        bad_index = vh.idx();
        error = "index out of range";
        return FaceHandle();
      }
    const uint32_t v0 = uint32_t(idx[0].idx());
    for (size_t i = 1; i + 1 < n; ++i)
      soup_.triangles.push_back({v0, uint32_t(idx[i].idx()), uint32_t(idx[i + 1].idx())});
    ++polygons;
    return FaceHandle(int(polygons - 1));
  }

  void reserve(unsigned int nV, unsigned int /*nE*/, unsigned int nF) override {
    expected_vertices = nV;
    expected_faces = nF;
    // A corrupt header may announce billions of elements; never reserve more than the input
    // could possibly hold (an element needs at least a few bytes).
    const size_t cap = input_bytes_ / 4 + 16;
    soup_.vertices.reserve(std::min<size_t>(nV, cap));
    soup_.triangles.reserve(std::min<size_t>(nF, cap));
  }

  size_t n_vertices() const override { return soup_.vertices.size(); }
  size_t n_faces() const override { return size_t(polygons); }
  size_t n_edges() const override { return 0; }

  // Everything below is connectivity or attributes: not needed, not stored.
  HalfedgeHandle add_edge(VertexHandle, VertexHandle) override { return HalfedgeHandle(); }
  FaceHandle add_face(HalfedgeHandle) override { return FaceHandle(); }
  void add_face_texcoords(FaceHandle, VertexHandle, const std::vector<OpenMesh::Vec2f>&) override {}
  void add_face_texcoords(FaceHandle, VertexHandle, const std::vector<OpenMesh::Vec3f>&) override {}
  void set_face_texindex(FaceHandle, int) override {}
  void set_halfedge(VertexHandle, HalfedgeHandle) override {}
  void set_normal(VertexHandle, const OpenMesh::Vec3f&) override {}
  void set_normal(VertexHandle, const OpenMesh::Vec3d&) override {}
  void set_color(VertexHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(VertexHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(VertexHandle, const OpenMesh::Vec3f&) override {}
  void set_color(VertexHandle, const OpenMesh::Vec4f&) override {}
  void set_texcoord(VertexHandle, const OpenMesh::Vec2f&) override {}
  void set_status(VertexHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_next(HalfedgeHandle, HalfedgeHandle) override {}
  void set_face(HalfedgeHandle, FaceHandle) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(HalfedgeHandle, const OpenMesh::Vec2f&) override {}
  void set_texcoord(VertexHandle, const OpenMesh::Vec3f&) override {}
  void set_texcoord(HalfedgeHandle, const OpenMesh::Vec3f&) override {}
  void set_status(HalfedgeHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_color(EdgeHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(EdgeHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(EdgeHandle, const OpenMesh::Vec3f&) override {}
  void set_color(EdgeHandle, const OpenMesh::Vec4f&) override {}
  void set_status(EdgeHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_normal(FaceHandle, const OpenMesh::Vec3f&) override {}
  void set_normal(FaceHandle, const OpenMesh::Vec3d&) override {}
  void set_color(FaceHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(FaceHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(FaceHandle, const OpenMesh::Vec3f&) override {}
  void set_color(FaceHandle, const OpenMesh::Vec4f&) override {}
  void set_status(FaceHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void add_texture_information(int, std::string) override {}

 private:
  TriangleSoup& soup_;
  size_t input_bytes_;
};

// ---------------------------------------------------------------------------------------
// Small helpers.

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw InputError(where + ": " + what);
}

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Extension without the dot, lower case ("" if none).
std::string ext_of(const fs::path& p) {
  std::string e = p.extension().string();
  if (!e.empty() && e[0] == '.') e.erase(0, 1);
  return lower(e);
}

std::string describe_ext(const fs::path& p) {
  const std::string e = p.extension().string();
  return e.empty() ? std::string("(no file extension)") : "'" + e + "'";
}

bool known_mesh_ext(const std::string& e) { return e == "obj" || e == "ply" || e == "off" || e == "stl"; }

std::string sha256_hex(const std::string& bytes) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), md, &len, EVP_sha256(), nullptr) != 1)
    throw Error("sha256: EVP_Digest failed");
  static const char* hex = "0123456789abcdef";
  std::string out;
  out.reserve(2 * len);
  for (unsigned int i = 0; i < len; ++i) {
    out.push_back(hex[md[i] >> 4]);
    out.push_back(hex[md[i] & 15]);
  }
  return out;
}

std::string read_file_bytes(const fs::path& path, const std::string& where) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) {
    if (ec && ec != std::errc::no_such_file_or_directory)
      fail(where, "cannot access file: " + ec.message());
    fail(where, "file not found");
  }
  if (fs::is_directory(st)) fail(where, "is a directory, not a mesh file");
  if (!fs::is_regular_file(st)) fail(where, "not a regular file");
  std::ifstream in(path, std::ios::in | std::ios::binary);
  if (!in) fail(where, std::string("cannot open file for reading: ") + std::strerror(errno));
  std::string bytes;
  const uintmax_t size = fs::file_size(path, ec);
  if (!ec) bytes.reserve(size_t(size));
  char buf[1 << 16];
  while (in) {
    in.read(buf, sizeof buf);
    bytes.append(buf, size_t(in.gcount()));
  }
  if (in.bad()) fail(where, "read error");
  return bytes;
}

// gzip (or zlib) data -> bytes. Handles concatenated gzip members.
std::string gunzip(const std::string& in, const std::string& where) {
  std::string out;
  // The gzip trailer holds the uncompressed size mod 2^32: a good first guess.
  size_t guess = in.size() * 4;
  if (in.size() >= 18) {
    const auto* t = reinterpret_cast<const unsigned char*>(in.data() + in.size() - 4);
    const size_t isize = size_t(t[0]) | size_t(t[1]) << 8 | size_t(t[2]) << 16 | size_t(t[3]) << 24;
    if (isize >= in.size() / 2 && isize / 1100 <= in.size()) guess = isize;
  }
  out.resize(std::max<size_t>(guess, 1024));

  z_stream zs{};
  if (inflateInit2(&zs, 15 + 32) != Z_OK) fail(where, "zlib initialization failed");
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  size_t in_left = in.size();
  size_t produced = 0;
  bool ended = false;
  for (;;) {
    if (produced == out.size()) out.resize(out.size() * 2);
    const uInt in_chunk = uInt(std::min<size_t>(in_left, 1u << 30));
    const uInt out_chunk = uInt(std::min<size_t>(out.size() - produced, 1u << 30));
    zs.avail_in = in_chunk;
    zs.next_out = reinterpret_cast<Bytef*>(out.data() + produced);
    zs.avail_out = out_chunk;
    const int rc = inflate(&zs, Z_NO_FLUSH);
    in_left -= in_chunk - zs.avail_in;
    produced += out_chunk - zs.avail_out;
    if (rc == Z_STREAM_END) {
      ended = true;
      if (in_left == 0) break;
      // Another gzip member follows (gzip a b > c), or trailing junk.
      if (in_left >= 2 && static_cast<unsigned char>(zs.next_in[0]) == 0x1f &&
          static_cast<unsigned char>(zs.next_in[1]) == 0x8b) {
        inflateReset(&zs);
        ended = false;
        continue;
      }
      inflateEnd(&zs);
      fail(where, "trailing garbage after the gzip data (corrupt .gz file)");
    }
    if (rc == Z_OK) continue;
    if (rc == Z_BUF_ERROR && zs.avail_out == 0) continue;  // output full: grow and retry
    const std::string msg = zs.msg ? zs.msg : "error " + std::to_string(rc);
    inflateEnd(&zs);
    if (rc == Z_BUF_ERROR) fail(where, "truncated gzip data (unexpected end of the compressed stream)");
    fail(where, "corrupt gzip data: " + msg);
  }
  inflateEnd(&zs);
  if (!ended) fail(where, "truncated gzip data");
  out.resize(produced);
  return out;
}

// The single mesh entry of a zip archive -> (entry name, bytes).
std::pair<std::string, std::string> unzip_single_mesh(const std::string& in, const std::string& where) {
  zip_error_t zerr;
  zip_error_init(&zerr);
  zip_source_t* src = zip_source_buffer_create(in.data(), in.size(), 0, &zerr);
  if (!src) {
    const std::string m = zip_error_strerror(&zerr);
    zip_error_fini(&zerr);
    fail(where, "cannot read zip archive: " + m);
  }
  zip_t* za = zip_open_from_source(src, ZIP_RDONLY | ZIP_CHECKCONS, &zerr);
  if (!za) {
    const std::string m = zip_error_strerror(&zerr);
    zip_error_fini(&zerr);
    zip_source_free(src);
    fail(where, "not a valid zip archive: " + m);
  }
  zip_error_fini(&zerr);
  struct Closer {
    zip_t* za;
    ~Closer() { zip_discard(za); }
  } closer{za};

  const zip_int64_t n = zip_get_num_entries(za, 0);
  std::vector<std::pair<zip_uint64_t, std::string>> meshes;
  for (zip_int64_t i = 0; i < n; ++i) {
    const char* name = zip_get_name(za, zip_uint64_t(i), 0);
    if (!name) continue;
    const std::string s = name;
    if (s.empty() || s.back() == '/') continue;                // directory
    if (s.rfind("__MACOSX/", 0) == 0) continue;                // macOS resource forks
    if (fs::path(s).filename().string().rfind("._", 0) == 0) continue;
    if (known_mesh_ext(ext_of(fs::path(s)))) meshes.emplace_back(zip_uint64_t(i), s);
  }
  if (meshes.empty()) fail(where, "zip archive holds no mesh entry (.obj, .ply, .off or .stl)");
  if (meshes.size() > 1) {
    std::string list;
    for (const auto& m : meshes) list += (list.empty() ? "" : ", ") + m.second;
    fail(where, "zip archive holds " + std::to_string(meshes.size()) + " mesh entries (" + list +
                    "); expected exactly one");
  }
  const auto& [index, name] = meshes[0];
  zip_stat_t st;
  zip_stat_init(&st);
  if (zip_stat_index(za, index, 0, &st) != 0) fail(where, "zip entry '" + name + "': " + zip_strerror(za));
  zip_file_t* zf = zip_fopen_index(za, index, 0);
  if (!zf) fail(where, "zip entry '" + name + "': " + zip_strerror(za));
  std::string out;
  if (st.valid & ZIP_STAT_SIZE) out.reserve(size_t(std::min<zip_uint64_t>(st.size, zip_uint64_t(1) << 34)));
  char buf[1 << 16];
  for (;;) {
    const zip_int64_t got = zip_fread(zf, buf, sizeof buf);
    if (got < 0) {
      const std::string m = zip_file_strerror(zf);
      zip_fclose(zf);
      fail(where, "zip entry '" + name + "' is corrupt: " + m);
    }
    if (got == 0) break;
    out.append(buf, size_t(got));
  }
  zip_fclose(zf);
  if ((st.valid & ZIP_STAT_SIZE) && out.size() != st.size)
    fail(where, "zip entry '" + name + "' is truncated");
  return {name, std::move(out)};
}

// ---------------------------------------------------------------------------------------
// Format-specific checks OpenMesh does not do (see the header comment).

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// Whitespace-separated tokens of one line.
std::vector<std::string_view> tokens(std::string_view line) {
  std::vector<std::string_view> t;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_blank(line[i])) ++i;
    size_t j = i;
    while (j < line.size() && !is_blank(line[j])) ++j;
    if (j > i) t.push_back(line.substr(i, j - i));
    i = j;
  }
  return t;
}

struct ObjScan {
  uint64_t v_records = 0;
};

// Counts "v" records the way OpenMesh's OBJ reader sees them, and checks the last line
// for a cut-off record.
ObjScan scan_obj(const std::string& data, const std::string& where) {
  ObjScan s;
  const char* p = data.data();
  const char* end = p + data.size();
  while (p < end) {
    const char* nl = static_cast<const char*>(std::memchr(p, '\n', size_t(end - p)));
    const char* le = nl ? nl : end;
    const char* q = p;
    while (q < le && (is_blank(*q))) ++q;
    if (q < le && *q == 'v' && (q + 1 == le || is_blank(q[1]))) ++s.v_records;
    if (!nl && q < le) {
      // Last line without a newline: is it a record cut short?
      const auto t = tokens(std::string_view(q, size_t(le - q)));
      if (!t.empty() && t[0] == "f" && t.size() < 4)
        fail(where, "truncated OBJ file: the last line is a face record with fewer than 3 vertices");
      if (!t.empty() && t[0] == "v" && t.size() < 4)
        fail(where, "truncated OBJ file: the last line is a vertex record with fewer than 3 coordinates");
    }
    p = le + 1;
  }
  return s;
}

enum class StlKind { Ascii, Binary };

StlKind check_stl(const std::string& data, const std::string& where) {
  if (data.size() >= 84) {
    uint32_t n;
    std::memcpy(&n, data.data() + 80, 4);  // little endian on every platform we build for
    if (84 + 50 * uint64_t(n) == data.size()) {
      for (uint64_t t = 0; t < n; ++t) {
        float f[12];
        std::memcpy(f, data.data() + 84 + 50 * t, sizeof f);
        for (int k = 3; k < 12; ++k)  // 0..2: the normal, ignored
          if (!std::isfinite(f[k]))
            fail(where, "non-finite vertex coordinate in triangle " + std::to_string(t + 1));
      }
      return StlKind::Binary;
    }
  }
  size_t i = 0;
  while (i < data.size() && std::isspace(static_cast<unsigned char>(data[i]))) ++i;
  if (data.compare(i, 5, "solid") == 0) {
    size_t e = data.size();
    while (e > 0 && std::isspace(static_cast<unsigned char>(data[e - 1]))) --e;
    size_t b = e;
    while (b > 0 && data[b - 1] != '\n' && data[b - 1] != '\r') --b;
    while (b < e && is_blank(data[b])) ++b;
    if (lower(data.substr(b, 8)) != "endsolid")
      fail(where, "truncated or corrupt ASCII STL file: it does not end with an 'endsolid' line");
    return StlKind::Ascii;
  }
  if (data.size() < 84)
    fail(where, "not an STL file: too short for binary STL (" + std::to_string(data.size()) +
                    " bytes) and no ASCII 'solid' header");
  uint32_t n;
  std::memcpy(&n, data.data() + 80, 4);
  fail(where, "truncated or corrupt binary STL file: header announces " + std::to_string(n) +
                  " triangles (" + std::to_string(84 + 50 * uint64_t(n)) + " bytes), file has " +
                  std::to_string(data.size()) + " bytes");
}

// PLY: OpenMesh's header parser only stops at an "end_header" token and checks nothing
// but badbit, so any failed extraction (data ending before "end_header", a non-numeric
// element count or format version, a property line short of tokens that makes it read on
// into the body) makes it loop forever; it also indexes an empty element list for a
// "property" line before any "element" line. Check the header's shape before OpenMesh
// sees it.
bool all_digits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// Returns true for an ascii PLY.
bool check_ply_header(const std::string& data, const std::string& where) {
  size_t pos = 0;
  int line_no = 0;
  bool have_element = false;
  bool ascii = false;
  while (pos < data.size()) {
    const size_t nl = data.find('\n', pos);
    if (nl == std::string::npos) break;
    const std::string_view line = std::string_view(data).substr(pos, nl - pos);
    const auto t = tokens(line);
    pos = nl + 1;
    ++line_no;
    const std::string bad = "corrupt PLY header (line " + std::to_string(line_no) + "): ";
    for (char c : line)
      if (static_cast<unsigned char>(c) < 0x20 ? !is_blank(c) : static_cast<unsigned char>(c) > 0x7e)
        fail(where, bad + "non-text byte in the header");
    if (line_no == 1) {
      if (t.size() != 1 || (t[0] != "ply" && t[0] != "PLY")) fail(where, "not a PLY file: the first line is not 'ply'");
      continue;
    }
    if (line_no == 2) {
      char* e = nullptr;
      const std::string version = t.size() == 3 ? std::string(t[2]) : std::string();
      if (t.size() != 3 || t[0] != "format" || version.empty() ||
          (std::strtod(version.c_str(), &e), e != version.c_str() + version.size()))
        fail(where, bad + "expected 'format <ascii|binary_little_endian|binary_big_endian> <version>'");
      ascii = t[1] == "ascii";
      continue;
    }
    if (t.empty()) continue;
    if (t[0] == "end_header") {
      if (t.size() != 1) fail(where, bad + "text after 'end_header'");
      return ascii;
    }
    if (t[0] == "comment") continue;
    if (t[0] == "element") {
      if (t.size() != 3 || !all_digits(t[2]) || t[2].size() > 10 || std::stoull(std::string(t[2])) > 0xffffffffull)
        fail(where, bad + "expected 'element <name> <count>'");
      have_element = true;
    } else if (t[0] == "property") {
      if (!have_element) fail(where, bad + "a 'property' line comes before any 'element' line");
      if (t.size() != (t.size() > 1 && t[1] == "list" ? 5u : 3u))
        fail(where, bad + "expected 'property <type> <name>' or 'property list <count type> <type> <name>'");
    } else {
      // OpenMesh would read this line token by token as keywords; only plain words are safe.
      for (const auto& w : t)
        if (w == "element" || w == "property" || w == "end_header" || w == "comment")
          fail(where, bad + "unsupported header line");
    }
  }
  if (line_no == 0) fail(where, "not a PLY file: the first line is not 'ply'");
  fail(where, "truncated or corrupt PLY file: the header has no 'end_header' line");
}

// OFF: OpenMesh reads the vertex / face counts into uninitialized variables and then loops
// over the face count without looking at the stream state, so a file cut inside its counts
// line could make it loop ~2^32 times. Check the counts before OpenMesh sees the file.
// Returns true for an ascii OFF.
bool check_off_counts(const std::string& data, const std::string& where) {
  const size_t nl = data.find('\n');
  if (nl == std::string::npos) fail(where, "truncated OFF file: nothing after the header line");
  const bool binary = data.compare(0, nl, "OFF BINARY") == 0 || data.find("OFF BINARY") < nl;
  uint64_t counts[3] = {0, 0, 0};
  if (binary) {
    if (data.size() < nl + 1 + 12) fail(where, "truncated binary OFF file: incomplete counts");
    for (int k = 0; k < 3; ++k) {
      uint32_t c;
      std::memcpy(&c, data.data() + nl + 1 + 4 * k, 4);
      counts[k] = c;
    }
  } else {
    const char* p = data.c_str() + nl + 1;
    for (int k = 0; k < 3; ++k) {
      while (std::isspace(static_cast<unsigned char>(*p))) ++p;
      if (!std::isdigit(static_cast<unsigned char>(*p)))
        fail(where, "truncated or corrupt OFF file: expected the vertex, face and edge counts after the header line");
      char* e = nullptr;
      counts[k] = std::strtoull(p, &e, 10);
      p = e;
    }
  }
  // Every vertex takes at least 6 bytes ("0 0 0\n"), every face at least 8 ("3 0 1 2\n").
  if (counts[0] > data.size() / 6 || counts[1] > data.size() / 8 || 6 * counts[0] + 8 * counts[1] > data.size() + 8)
    fail(where, "truncated or corrupt OFF file: the header announces " + std::to_string(counts[0]) + " vertices and " +
                    std::to_string(counts[1]) + " faces, more than " + std::to_string(data.size()) + " bytes can hold");
  return !binary;
}

// OFF: prime OpenMesh's header options (see the header comment).
// Returns false when the header line is not an OFF header OpenMesh supports.
bool prime_off_reader(const fs::path& real_file, const std::string& header_line, const std::string& where) {
  if (!real_file.empty() && real_file.extension() == ".off")
    return OpenMesh::IO::OFFReader().can_u_read(real_file.string());
  static std::atomic<unsigned> counter{0};
  const fs::path tmp = fs::temp_directory_path() /
                       ("ssvdag-offhdr-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ".off");
  {
    std::ofstream o(tmp, std::ios::out | std::ios::binary | std::ios::trunc);
    o << header_line << '\n';
    if (!o) fail(where, "cannot write temporary file " + tmp.string());
  }
  const bool ok = OpenMesh::IO::OFFReader().can_u_read(tmp.string());
  std::error_code ec;
  fs::remove(tmp, ec);
  return ok;
}

// ---------------------------------------------------------------------------------------
// The OpenMesh call, serialized and with its log output captured.

std::mutex& openmesh_mutex() {
  static std::mutex m;
  return m;
}

// OpenMesh's omerr()/omlog() multiplex to registered targets (std::cerr / std::clog by
// default). Connecting and disconnecting targets per read would leak (mostream's
// disconnect() does not free its target wrapper), so one forwarding target per stream is
// installed once in place of the default one: it writes to the original target, except
// while a read is running, when it appends to that read's capture buffer.
class ForwardBuf : public std::streambuf {
 public:
  explicit ForwardBuf(std::ostream* fallback) : fallback_(fallback) {}
  std::string* capture = nullptr;  // set only under openmesh_mutex()

 protected:
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    if (capture) capture->append(s, size_t(n));
    else if (fallback_) fallback_->write(s, n);
    return n;
  }
  int_type overflow(int_type c) override {
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      const char ch = traits_type::to_char_type(c);
      xsputn(&ch, 1);
    }
    return traits_type::not_eof(c);
  }
  int sync() override {
    if (!capture && fallback_) fallback_->flush();
    return 0;
  }

 private:
  std::ostream* fallback_;
};

struct OmForwarders {
  ForwardBuf err_buf, log_buf;
  std::ostream err, log;
  OmForwarders(std::ostream* err_fallback, std::ostream* log_fallback)
      : err_buf(err_fallback), log_buf(log_fallback), err(&err_buf), log(&log_buf) {}
};

OmForwarders& om_forwarders() {
  // Leaked on purpose: OpenMesh's streams keep pointing at it until the process ends.
  static OmForwarders* f = [] {
    std::ostream* err_fallback = omerr().disconnect(std::cerr) ? &std::cerr : nullptr;
    std::ostream* log_fallback = nullptr;
    for (std::ostream* o : {&std::clog, &std::cerr, &std::cout})
      if (!log_fallback && omlog().disconnect(*o)) log_fallback = o;
    auto* fw = new OmForwarders(err_fallback, log_fallback);
    omerr().connect(fw->err);
    omlog().connect(fw->log);
    return fw;
  }();
  return *f;
}

// Routes OpenMesh's messages into a string for the lifetime of the object. Hold
// openmesh_mutex() while it exists.
class CaptureOmStreams {
 public:
  CaptureOmStreams() : fw_(om_forwarders()) {
    omerr().flush();
    omlog().flush();
    fw_.err_buf.capture = &text_;
    fw_.log_buf.capture = &text_;
  }
  ~CaptureOmStreams() {
    omerr().flush();
    omlog().flush();
    fw_.err_buf.capture = nullptr;
    fw_.log_buf.capture = nullptr;
  }
  CaptureOmStreams(const CaptureOmStreams&) = delete;
  CaptureOmStreams& operator=(const CaptureOmStreams&) = delete;

  // What OpenMesh said so far, on one line.
  std::string message() {
    omerr().flush();
    omlog().flush();
    std::string s = text_;
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
    for (char& c : s)
      if (c == '\n') c = ';';
    return s;
  }

 private:
  OmForwarders& fw_;
  std::string text_;
};

std::string upper(std::string s) {
  for (char& c : s) c = char(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

// Reads mesh bytes of a known format. real_file: the plain file the bytes came from, or
// empty for unpacked data.
TriangleSoup read_bytes(std::string data, const std::string& ext, const fs::path& real_file,
                        const std::string& where, uint64_t* polygons) {
  TriangleSoup soup;
  const size_t nbytes = data.size();
  ObjScan obj;
  OpenMesh::IO::Options opt;  // Default: no attributes requested
  if (ext == "obj") obj = scan_obj(data, where);
  // PLY and OFF: see "stream exceptions" below.
  const bool counted = ext == "ply" || ext == "off";
  bool ascii = false;
  if (ext == "off") ascii = check_off_counts(data, where);
  if (ext == "ply") ascii = check_ply_header(data, where);
  // A final newline changes no value in a text format, and spares OpenMesh a failed getline
  // at the very end (COFF / NOFF files without one would look truncated otherwise).
  if (counted && ascii && !data.empty() && data.back() != '\n') data.push_back('\n');
  if (ext == "stl" && check_stl(data, where) == StlKind::Binary) opt += OpenMesh::IO::Options::Binary;
  const std::string off_header = ext == "off" ? data.substr(0, std::min(data.find('\n'), data.size())) : "";

  SoupImporter imp(soup, nbytes);
  std::istringstream in(std::move(data), std::ios::in | std::ios::binary);
  // Stream exceptions: OpenMesh's PLY and OFF readers loop over counts taken from the data
  // (a face's vertex count read as unsigned: "-3" becomes 4294967293) and keep extracting
  // from a failed stream. With failbit in the exception mask, the first failed extraction
  // (truncated or malformed data) throws out of the reader instead, so every loop is
  // bounded by the data. Valid files do not fail an extraction in these readers. (Not for
  // OBJ / STL: their line loops end with a failed getline on every file.)
  if (counted) in.exceptions(std::ios::failbit | std::ios::badbit);
  bool ok = false;
  bool threw = false;
  bool stream_failed;
  std::string om_message;
  {
    std::lock_guard<std::mutex> lock(openmesh_mutex());
    CaptureOmStreams capture;
    if (ext == "off" && !prime_off_reader(real_file, off_header, where))
      fail(where, "not an OFF file OpenMesh can read: the first line must be [ST][C][N]OFF [BINARY] "
                  "(4OFF / nOFF are not supported), found '" + off_header.substr(0, 40) + "'");
    const bool err_enabled = omerr().is_enabled();  // the PLY reader disables it while reading
    try {
      ok = OpenMesh::IO::IOManager().read(in, ext, imp, opt);
    } catch (const std::ios_base::failure&) {
      threw = true;
    }
    if (err_enabled) omerr().enable();
    stream_failed = threw || (in.rdstate() & (std::ios::failbit | std::ios::badbit));
    om_message = capture.message();
  }
  const std::string fmt = upper(ext);
  const std::string om = om_message.empty() ? "" : " (OpenMesh: " + om_message + ")";
  // A skipped OBJ vertex record shifts all later indices, so report it before index errors.
  if (ext == "obj" && obj.v_records != soup.vertices.size())
    fail(where, std::to_string(obj.v_records - soup.vertices.size()) + " of " + std::to_string(obj.v_records) +
                    " vertex records could not be parsed as three floats (malformed, NaN/inf, "
                    "out of float range, or truncated file)");
  if (imp.bad_face) {
    // OBJ counts vertices from 1; the other formats from 0.
    const int64_t shown = ext == "obj" ? imp.bad_index + 1 : imp.bad_index;
    fail(where, "face " + std::to_string(imp.bad_face) + " references vertex " + std::to_string(shown) +
                    (ext == "obj" ? " (1-based)" : " (0-based)") + " but there are " +
                    std::to_string(soup.vertices.size()) + " vertices: index out of range");
  }
  if (!imp.error.empty()) fail(where, imp.error);
  if (counted && stream_failed)
    fail(where, "truncated or corrupt " + fmt + " file: the data ended, or stopped parsing, before all " +
                    std::to_string(imp.expected_vertices) + " vertices and " + std::to_string(imp.expected_faces) +
                    " faces announced in the header were read" + om);
  if (!ok) fail(where, "OpenMesh could not read the " + fmt + " data: corrupt or truncated file" + om);
  if (counted) {
    if (imp.expected_vertices >= 0 && int64_t(soup.vertices.size()) != imp.expected_vertices)
      fail(where, "truncated or corrupt " + fmt + " file: header announces " + std::to_string(imp.expected_vertices) +
                      " vertices, read " + std::to_string(soup.vertices.size()) + om);
    if (imp.expected_faces >= 0 && int64_t(imp.polygons) != imp.expected_faces)
      fail(where, "truncated or corrupt " + fmt + " file: header announces " + std::to_string(imp.expected_faces) +
                      " faces, read " + std::to_string(imp.polygons) + om);
  }

  if (soup.triangles.empty())
    fail(where, "no triangles in the " + fmt + " data (" + std::to_string(soup.vertices.size()) + " vertices)");
  for (size_t i = 0; i < soup.vertices.size(); ++i)
    for (float c : soup.vertices[i])
      if (!std::isfinite(c)) fail(where, "vertex " + std::to_string(i + 1) + " has a non-finite (NaN or infinite) coordinate");
  std::array<double, 3> lo, hi;
  soup.bounds(lo, hi);
  if (lo == hi) fail(where, "all vertices are the same point (zero-extent bounding box)");
  *polygons = imp.polygons;
  return soup;
}

}  // namespace

std::string sha256_of_bytes(const std::string& bytes) { return sha256_hex(bytes); }

// -----------------------------------------------------------------------------------------

TriangleSoup read_mesh(const fs::path& path, SceneInfo* info) {
  const std::string where = path.string();
  std::string bytes = read_file_bytes(path, where);
  const std::string sha = info ? sha256_hex(bytes) : std::string();

  std::string ext = ext_of(path);
  fs::path real_file = path;
  std::string data_where = where;
  if (ext == "gz") {
    ext = ext_of(path.stem());
    if (!known_mesh_ext(ext))
      fail(where, "unknown mesh format " + describe_ext(path.stem()) +
                      " inside .gz (expected X.obj.gz, X.ply.gz, X.off.gz or X.stl.gz)");
    bytes = gunzip(bytes, where);
    real_file.clear();
  } else if (ext == "zip") {
    auto [entry, data] = unzip_single_mesh(bytes, where);
    ext = ext_of(fs::path(entry));
    bytes = std::move(data);
    real_file.clear();
    data_where = where + ": entry '" + entry + "'";
  } else if (!known_mesh_ext(ext)) {
    fail(where, "unknown mesh format " + describe_ext(path) +
                    " (expected .obj, .ply, .off or .stl, optionally .gz, or a .zip holding one)");
  }

  uint64_t polygons = 0;
  TriangleSoup soup = read_bytes(std::move(bytes), ext, real_file, data_where, &polygons);
  if (info) {
    std::error_code ec;
    fs::path abs = fs::weakly_canonical(fs::absolute(path), ec);
    if (ec) abs = fs::absolute(path).lexically_normal();
    info->name = where;
    info->resolved = abs.string();
    info->sha256 = sha;
    info->triangles = soup.triangle_count();
    info->polygons = polygons;
    info->degenerate = soup.degenerate_count();
  }
  return soup;
}

TriangleSoup load_scene(const std::string& spec, const fs::path& data_root, SceneInfo* info) {
  if (spec.rfind("proc:", 0) == 0) {
    TriangleSoup soup = make_procedural_scene(spec.substr(5));
    if (info) {
      *info = SceneInfo{};
      info->name = spec;
      info->resolved = spec;
      info->triangles = soup.triangle_count();
      info->polygons = soup.triangle_count();
      info->degenerate = soup.degenerate_count();
    }
    return soup;
  }
  fs::path p(spec);
  std::error_code ec;
  if (p.is_relative() && !fs::exists(p, ec) && !data_root.empty()) {
    const fs::path alt = data_root / p;
    if (fs::exists(alt, ec)) {
      p = alt;
    } else {
      fail(spec, "file not found (also looked for " + alt.string() + ")");
    }
  }
  TriangleSoup soup = read_mesh(p, info);
  if (info) info->name = spec;
  return soup;
}

fs::path default_data_root(const std::string& explicit_root) {
  if (!explicit_root.empty()) return fs::path(explicit_root);
  if (const char* env = std::getenv("SSVDAG_DATA"); env && *env) return fs::path(env);
  std::error_code ec;
  const fs::path cwd = fs::current_path(ec);
  if (ec) return {};
  for (const char* rel : {"../shared/data/meshes", "../../shared/data/meshes"}) {
    const fs::path cand = (cwd / rel).lexically_normal();
    if (fs::is_directory(cand, ec)) return cand;
  }
  return {};
}

}  // namespace ssv
