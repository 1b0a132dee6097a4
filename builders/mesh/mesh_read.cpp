// Mesh input: OBJ, PLY (ascii / binary), OFF, STL (ascii / binary), optionally gzip- or
// zip-compressed, into a TriangleSoup. PLY and OFF go through OpenMesh's IO layer; OBJ and
// STL are parsed by builders/mesh/mesh_parse.cpp, because OpenMesh's readers of those two
// drop degenerate faces (repeated OBJ indices, STL triangles with two equal vertices) and
// read an ascii STL "nan" as 0.
//
// Design
// ------
// * The file is read into memory once: its bytes give the sha256 recorded in SceneInfo,
//   and .gz / .zip inputs are unpacked in memory (mesh_unpack.cpp). OpenMesh then reads
//   from an std::istringstream over the (unpacked) bytes via IOManager().read(stream, ...).
// * SoupImporter (an OpenMesh::IO::BaseImporter) receives vertices and polygons straight
//   from the readers and fan-triangulates polygons into the soup. There is no half-edge
//   mesh, so non-manifold faces ("complex edges"), bow-ties and duplicated faces are all
//   kept. No attributes are requested; every attribute callback is a no-op.
// * OpenMesh readers report almost nothing on damaged input (most return true on
//   truncation), so the reader adds its own checks around them; see "What OpenMesh does
//   with damaged files" below.
// * OpenMesh's reader modules are process-wide singletons with per-read state (the PLY /
//   OFF header options), so reads are serialized by a mutex. While OpenMesh runs, its
//   omerr()/omlog() output is captured instead of going to stderr: on failure it is
//   appended to the error message, on success it is dropped. A few messages that OpenMesh
//   writes straight to std::cerr (PLY "Unsupported entry type", OFF "Error in file
//   format") cannot be captured.
//
// What OpenMesh 9.0 does with damaged files (checked by reading its sources and by the
// tests in tests/builders/mesh/mesh_read_test.cpp) and what this file adds:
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
//   element list for a "property" before any "element". We check the header's shape first,
//   and that the element counts it announces fit the bytes after it.
//   The binary reader itself returns false on a short read ("Unexpected end of file").
// * OFF: OpenMesh's stream reader uses header options (N/C/ST prefixes, BINARY) parsed by
//   a private can_u_read(istream) that IOManager's stream path never calls, and it does not
//   check the "OFF" magic; we call the public OFFReader().can_u_read(filename) on the real
//   file (or on a temporary copy of the header line for compressed input), which sets the
//   options and tells whether the header is OFF. OpenMesh reads the counts into
//   uninitialized variables, so we check that the counts line parses and fits the file
//   size first. Face colour values on a plain "OFF" file (no C prefix) are not supported
//   by OpenMesh: they misparse, and fail as corrupt or as an index out of range.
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

#include "builders/mesh/mesh_formats.h"
#include "builders/mesh/scene_load.h"
#include "common/errors.h"

namespace fs = std::filesystem;

namespace ssv {
using namespace mesh_detail;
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


std::string describe_ext(const fs::path& p) {
  const std::string e = p.extension().string();
  return e.empty() ? std::string("(no file extension)") : "'" + e + "'";
}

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

// PLY: OpenMesh's header parser only stops at an "end_header" token and checks nothing
// but badbit, so any failed extraction (data ending before "end_header", a non-numeric
// element count or format version, a property line short of tokens that makes it read on
// into the body) makes it loop forever; it also indexes an empty element list for a
// "property" line before any "element" line. Check the header's shape before OpenMesh
// sees it.
bool all_digits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// Smallest size of a PLY scalar in binary (1 for a type OpenMesh will reject anyway).
uint64_t ply_type_bytes(std::string_view t) {
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 1;
}

// Returns true for an ascii PLY. Also checks that the elements the header announces fit
// the bytes after it (a property takes at least its binary size, or 2 bytes in ascii: a
// digit and a separator), so that a header claiming 4 G vertices is an error before
// anything is allocated for them; an element with entries but no property would take no
// bytes, and OpenMesh would add its count of vertices (0, 0, 0) from nothing: an error too.
bool check_ply_header(const std::string& data, const std::string& where) {
  size_t pos = 0;
  int line_no = 0;
  bool have_element = false;
  bool ascii = false;
  struct Element {
    std::string name;
    uint64_t count = 0, min_bytes = 0;
  };
  std::vector<Element> elements;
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
      uint64_t need = 0;
      std::string announced;
      for (const Element& e : elements) {
        if (e.count > 0 && e.min_bytes == 0)
          fail(where, "corrupt PLY header: element '" + e.name + "' announces " + std::to_string(e.count) +
                          " entries but no property");
        need += e.count * e.min_bytes;
        announced += (announced.empty() ? "" : ", ") + std::to_string(e.count) + " " + e.name;
      }
      const uint64_t body = data.size() - pos + (ascii ? 1 : 0);  // ascii: the last value may end the file
      if (need > body)
        fail(where, "truncated or corrupt PLY file: the header announces " + announced + ", at least " +
                        std::to_string(need) + " bytes, but " + std::to_string(data.size() - pos) + " follow it");
      return ascii;
    }
    if (t[0] == "comment") continue;
    if (t[0] == "element") {
      if (t.size() != 3 || !all_digits(t[2]) || t[2].size() > 10 || std::stoull(std::string(t[2])) > 0xffffffffull)
        fail(where, bad + "expected 'element <name> <count>'");
      have_element = true;
      elements.push_back({std::string(t[1]), std::stoull(std::string(t[2])), 0});
    } else if (t[0] == "property") {
      if (!have_element) fail(where, bad + "a 'property' line comes before any 'element' line");
      const bool list = t.size() > 1 && t[1] == "list";
      if (t.size() != (list ? 5u : 3u))
        fail(where, bad + "expected 'property <type> <name>' or 'property list <count type> <type> <name>'");
      elements.back().min_bytes += ascii ? 2 : ply_type_bytes(t[list ? 2 : 1]);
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

// PLY or OFF bytes through OpenMesh. real_file: the plain file the bytes came from, or
// empty for unpacked data.
TriangleSoup read_with_openmesh(std::string data, const std::string& ext, const fs::path& real_file,
                                const std::string& where, uint64_t* polygons) {
  TriangleSoup soup;
  const size_t nbytes = data.size();
  OpenMesh::IO::Options opt;  // Default: no attributes requested
  bool ascii = false;
  if (ext == "off") ascii = check_off_counts(data, where);
  if (ext == "ply") ascii = check_ply_header(data, where);
  // A final newline changes no value in a text format, and spares OpenMesh a failed getline
  // at the very end (COFF / NOFF files without one would look truncated otherwise).
  if (ascii && !data.empty() && data.back() != '\n') data.push_back('\n');
  const std::string off_header = ext == "off" ? data.substr(0, std::min(data.find('\n'), data.size())) : "";

  SoupImporter imp(soup, nbytes);
  std::istringstream in(std::move(data), std::ios::in | std::ios::binary);
  // Stream exceptions: OpenMesh's PLY and OFF readers loop over counts taken from the data
  // (a face's vertex count read as unsigned: "-3" becomes 4294967293) and keep extracting
  // from a failed stream. With failbit in the exception mask, the first failed extraction
  // (truncated or malformed data) throws out of the reader instead, so every loop is
  // bounded by the data. Valid files do not fail an extraction in these readers.
  in.exceptions(std::ios::failbit | std::ios::badbit);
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
  if (imp.bad_face)
    fail(where, "face " + std::to_string(imp.bad_face) + " references vertex " + std::to_string(imp.bad_index) +
                    " (0-based) but there are " + std::to_string(soup.vertices.size()) + " vertices: index out of range");
  if (!imp.error.empty()) fail(where, imp.error);
  if (stream_failed)
    fail(where, "truncated or corrupt " + fmt + " file: the data ended, or stopped parsing, before all " +
                    std::to_string(imp.expected_vertices) + " vertices and " + std::to_string(imp.expected_faces) +
                    " faces announced in the header were read" + om);
  if (!ok) fail(where, "OpenMesh could not read the " + fmt + " data: corrupt or truncated file" + om);
  if (imp.expected_vertices >= 0 && int64_t(soup.vertices.size()) != imp.expected_vertices)
    fail(where, "truncated or corrupt " + fmt + " file: header announces " + std::to_string(imp.expected_vertices) +
                    " vertices, read " + std::to_string(soup.vertices.size()) + om);
  if (imp.expected_faces >= 0 && int64_t(imp.polygons) != imp.expected_faces)
    fail(where, "truncated or corrupt " + fmt + " file: header announces " + std::to_string(imp.expected_faces) +
                    " faces, read " + std::to_string(imp.polygons) + om);
  *polygons = imp.polygons;
  return soup;
}

// Reads mesh bytes of a known format, then checks what every format must give.
TriangleSoup read_bytes(std::string data, const std::string& ext, const fs::path& real_file,
                        const std::string& where, uint64_t* polygons) {
  TriangleSoup soup = ext == "obj"   ? read_obj(data, where, polygons)
                      : ext == "stl" ? read_stl(data, where, polygons)
                                     : read_with_openmesh(std::move(data), ext, real_file, where, polygons);
  const std::string fmt = upper(ext);
  if (soup.triangles.empty())
    fail(where, "no triangles in the " + fmt + " data (" + std::to_string(soup.vertices.size()) + " vertices)");
  for (size_t i = 0; i < soup.vertices.size(); ++i)
    for (float c : soup.vertices[i])
      if (!std::isfinite(c)) fail(where, "vertex " + std::to_string(i + 1) + " has a non-finite (NaN or infinite) coordinate");
  std::array<double, 3> lo, hi;
  soup.bounds(lo, hi);
  if (lo == hi) fail(where, "all vertices are the same point (zero-extent bounding box)");
  return soup;
}

}  // namespace

std::string sha256_of_bytes(const std::string& bytes) { return sha256_hex(bytes); }

// -----------------------------------------------------------------------------------------

namespace {

// What read_mesh and read_mesh_bytes share. real_file: the plain file `bytes` are the
// content of (OpenMesh's OFF header parsing reads it), or empty.
TriangleSoup read_named_bytes(std::string bytes, const fs::path& path, const fs::path& real_file, SceneInfo* info) {
  const std::string where = path.string();
  const std::string sha = info ? sha256_hex(bytes) : std::string();
  std::string ext = ext_of(path);
  fs::path plain = real_file;
  std::string data_where = where;
  if (ext == "gz") {
    ext = ext_of(path.stem());
    if (!known_mesh_ext(ext))
      fail(where, "unknown mesh format " + describe_ext(path.stem()) +
                      " inside .gz (expected X.obj.gz, X.ply.gz, X.off.gz or X.stl.gz)");
    bytes = gunzip(bytes, where);
    plain.clear();
  } else if (ext == "zip") {
    auto [entry, data] = unzip_single_mesh(bytes, where);
    ext = ext_of(fs::path(entry));
    bytes = std::move(data);
    plain.clear();
    data_where = where + ": entry '" + entry + "'";
  } else if (!known_mesh_ext(ext)) {
    fail(where, "unknown mesh format " + describe_ext(path) +
                    " (expected .obj, .ply, .off or .stl, optionally .gz, or a .zip holding one)");
  }

  uint64_t polygons = 0;
  TriangleSoup soup = read_bytes(std::move(bytes), ext, plain, data_where, &polygons);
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

}  // namespace

TriangleSoup read_mesh(const fs::path& path, SceneInfo* info) {
  return read_named_bytes(read_file_bytes(path, path.string()), path, path, info);
}

TriangleSoup read_mesh_bytes(std::string bytes, const std::string& name, SceneInfo* info) {
  return read_named_bytes(std::move(bytes), fs::path(name), {}, info);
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
