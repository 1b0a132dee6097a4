// OBJ and STL (ascii and binary) parsers that keep every face as written; see
// mesh_formats.h for why these two formats do not go through OpenMesh.
//
// OBJ: "v x y z [w]" records (3 finite floats at least; more are ignored, e.g. vertex
// colours), "f" records of 3 or more references "i", "i/t", "i//n" or "i/t/n" (1-based,
// negative = relative to the vertices defined so far, resolved against the whole file so
// that a face may name a later vertex, as OpenMesh allowed). Every other record (vt, vn,
// g, o, s, usemtl, mtllib, l, p, ...) and comments are ignored. A malformed "v" or "f"
// record is an error naming its line: silently skipping a vertex would shift every later
// index. Truncation that OBJ lets us see: a last line cut inside a "v" or "f" record short
// of 3 numbers. A cut exactly at a line end is a valid smaller mesh.
//
// STL: binary when the size is exactly 84 + 50 * count (many binary files start with
// "solid" too), ascii when the text starts with "solid", otherwise a truncated binary
// file. Binary: 12 floats per triangle (the normal ignored), non-finite vertex values are
// errors. Ascii: the grammar solid / facet normal n n n / outer loop / vertex x y z ... /
// endloop / endfacet / endsolid (keywords case-insensitive, several solids allowed), each
// vertex value a finite float; anything else is an error naming the line, and the file
// must end with an "endsolid" line (which catches truncation except in the last word).
// Vertices are not merged: three per triangle, exactly as stored.
#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "builders/mesh/mesh_formats.h"

namespace ssv::mesh_detail {
namespace {

bool blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// One line's whitespace-separated tokens, into `out` (reused to spare allocations).
void split(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && blank(line[i])) ++i;
    size_t j = i;
    while (j < line.size() && !blank(line[j])) ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
}

// A whole token as a finite float. "nan", "inf", values beyond float range and trailing
// junk are rejected; values below the smallest float round to 0 (as strtof does).
bool parse_float(std::string_view t, float& out) {
  if (!t.empty() && t[0] == '+') t.remove_prefix(1);
  if (t.empty() || t[0] == '+') return false;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), out);
  if (r.ptr != t.data() + t.size()) return false;
  if (r.ec == std::errc::result_out_of_range) {
    // Overflow or underflow: tell them apart with the double parse.
    double d = 0;
    const auto rd = std::from_chars(t.data(), t.data() + t.size(), d);
    if (rd.ptr != t.data() + t.size()) return false;
    if (rd.ec == std::errc() && std::isfinite(d) && std::fabs(d) < 1.0) {
      out = std::signbit(d) ? -0.0f : 0.0f;
      return true;
    }
    // Either out of double range too (huge or tiny): look at the exponent's sign.
    const size_t e = t.find_first_of("eE");
    if (rd.ec == std::errc::result_out_of_range && e != std::string_view::npos && e + 1 < t.size() &&
        t[e + 1] == '-') {
      out = t[0] == '-' ? -0.0f : 0.0f;
      return true;
    }
    return false;
  }
  return r.ec == std::errc() && std::isfinite(out);
}

std::string shown(std::string_view line) {
  std::string s(line.substr(0, 60));
  while (!s.empty() && (s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return "'" + s + (line.size() > 60 ? "...'" : "'");
}

}  // namespace

TriangleSoup read_obj(const std::string& data, const std::string& where, uint64_t* polygons) {
  TriangleSoup soup;
  // Face references as 1-based indices (negative ones resolved), checked once every vertex
  // is known; one triangle per fan step, 0 = not yet resolved.
  struct Pending {
    int64_t ref[3];
    uint64_t face, line;
  };
  std::vector<Pending> pending;
  std::vector<std::string_view> tok;
  std::vector<int64_t> refs;
  uint64_t faces = 0, line_no = 0;
  const char* p = data.data();
  const char* end = p + data.size();
  while (p < end) {
    const char* nl = static_cast<const char*>(std::memchr(p, '\n', size_t(end - p)));
    const char* le = nl ? nl : end;
    const std::string_view line(p, size_t(le - p));
    p = le + 1;
    ++line_no;
    split(line, tok);
    if (tok.empty()) continue;
    // An inline comment ends the record.
    for (size_t i = 1; i < tok.size(); ++i)
      if (tok[i][0] == '#') {
        tok.resize(i);
        break;
      }
    const bool last_cut = !nl;  // the file ends inside this line
    const std::string at = "line " + std::to_string(line_no) + ": ";
    if (tok[0] == "v") {
      if (tok.size() < 4) {
        if (last_cut) fail(where, "truncated OBJ file: the last line is a vertex record with fewer than 3 coordinates");
        fail(where, at + "vertex record with fewer than 3 coordinates: " + shown(line));
      }
      std::array<float, 3> v;
      for (int k = 0; k < 3; ++k)
        if (!parse_float(tok[size_t(k) + 1], v[size_t(k)]))
          fail(where, at + "vertex record whose coordinate " + shown(tok[size_t(k) + 1]) +
                          " is not a finite float (malformed, NaN/inf or out of float range)");
      soup.vertices.push_back(v);
    } else if (tok[0] == "f") {
      refs.clear();
      for (size_t i = 1; i < tok.size(); ++i) {
        const std::string_view t = tok[i];
        const std::string_view idx = t.substr(0, t.find('/'));
        int64_t v = 0;
        const auto r = std::from_chars(idx.data(), idx.data() + idx.size(), v);
        if (idx.empty() || r.ec != std::errc() || r.ptr != idx.data() + idx.size())
          fail(where, at + "face record with a malformed vertex reference " + shown(t));
        // Negative: relative to the vertices so far (-1 the last one); 0 stays invalid.
        if (v < 0) v = v < -int64_t(soup.vertices.size()) ? 0 : int64_t(soup.vertices.size()) + 1 + v;
        refs.push_back(v == 0 ? -1 : v);
      }
      ++faces;
      if (refs.size() < 3) {
        if (last_cut) fail(where, "truncated OBJ file: the last line is a face record with fewer than 3 vertices");
        fail(where, at + "face " + std::to_string(faces) + " has " + std::to_string(refs.size()) +
                        " vertex references (fewer than 3)");
      }
      for (size_t i = 1; i + 1 < refs.size(); ++i) pending.push_back({{refs[0], refs[i], refs[i + 1]}, faces, line_no});
    }
  }
  const int64_t nv = int64_t(soup.vertices.size());
  if (nv > int64_t(UINT32_MAX)) fail(where, "more than 2^32 vertices: not supported");
  soup.triangles.reserve(pending.size());
  for (const Pending& t : pending) {
    std::array<uint32_t, 3> tri;
    for (int k = 0; k < 3; ++k) {
      if (t.ref[k] < 1 || t.ref[k] > nv)
        fail(where, "line " + std::to_string(t.line) + ": face " + std::to_string(t.face) +
                        " references vertex " + (t.ref[k] < 1 ? std::string("0 or before the first") : std::to_string(t.ref[k])) +
                        " (1-based) but there are " + std::to_string(nv) + " vertices: index out of range");
      tri[size_t(k)] = uint32_t(t.ref[k] - 1);
    }
    soup.triangles.push_back(tri);
  }
  *polygons = faces;
  return soup;
}

namespace {

TriangleSoup read_binary_stl(const std::string& data, uint64_t n, const std::string& where) {
  TriangleSoup soup;
  soup.vertices.reserve(3 * n);
  soup.triangles.reserve(n);
  for (uint64_t t = 0; t < n; ++t) {
    float f[12];
    std::memcpy(f, data.data() + 84 + 50 * t, sizeof f);  // little endian on every platform we build for
    for (int k = 3; k < 12; ++k)  // 0..2: the normal, ignored
      if (!std::isfinite(f[k])) fail(where, "non-finite vertex coordinate in triangle " + std::to_string(t + 1));
    const uint32_t base = uint32_t(soup.vertices.size());
    for (int v = 0; v < 3; ++v) soup.vertices.push_back({f[3 + 3 * v], f[4 + 3 * v], f[5 + 3 * v]});
    soup.triangles.push_back({base, base + 1, base + 2});
  }
  return soup;
}

bool keyword(std::string_view t, std::string_view k) {
  if (t.size() != k.size()) return false;
  for (size_t i = 0; i < t.size(); ++i)
    if (char(std::tolower(static_cast<unsigned char>(t[i]))) != k[i]) return false;
  return true;
}

TriangleSoup read_ascii_stl(const std::string& data, const std::string& where, uint64_t* facets) {
  TriangleSoup soup;
  // Where the grammar is: outside a solid, in a solid between facets, after "facet normal"
  // (expecting "outer loop"), inside the loop (vertices), after "endloop".
  enum class St { kOutside, kSolid, kFacet, kLoop, kEndLoop } st = St::kOutside;
  std::vector<std::string_view> tok;
  std::vector<std::array<float, 3>> loop;
  uint64_t line_no = 0;
  const char* p = data.data();
  const char* end = p + data.size();
  while (p < end) {
    const char* nl = static_cast<const char*>(std::memchr(p, '\n', size_t(end - p)));
    const char* le = nl ? nl : end;
    const std::string_view line(p, size_t(le - p));
    p = le + 1;
    ++line_no;
    split(line, tok);
    if (tok.empty()) continue;
    const auto bad = [&](const std::string& what) {
      fail(where, "corrupt ASCII STL file (line " + std::to_string(line_no) + "): " + what + ", found " + shown(line));
    };
    const std::string_view k = tok[0];
    switch (st) {
      case St::kOutside:
        if (!keyword(k, "solid")) bad("expected 'solid'");
        st = St::kSolid;  // the rest of the line is the solid's name
        break;
      case St::kSolid:
        if (keyword(k, "endsolid")) {
          st = St::kOutside;
        } else if (keyword(k, "facet")) {
          // The normal is ignored (readers recompute it), but must be there.
          if (tok.size() != 5 || !keyword(tok[1], "normal")) bad("expected 'facet normal nx ny nz'");
          st = St::kFacet;
        } else {
          bad("expected 'facet' or 'endsolid'");
        }
        break;
      case St::kFacet:
        if (tok.size() != 2 || !keyword(k, "outer") || !keyword(tok[1], "loop")) bad("expected 'outer loop'");
        loop.clear();
        st = St::kLoop;
        break;
      case St::kLoop:
        if (keyword(k, "vertex")) {
          if (tok.size() != 4) bad("expected 'vertex x y z'");
          std::array<float, 3> v;
          for (int c = 0; c < 3; ++c)
            if (!parse_float(tok[size_t(c) + 1], v[size_t(c)]))
              bad("vertex coordinate " + shown(tok[size_t(c) + 1]) + " is not a finite float (NaN/inf, malformed or out of range)");
          loop.push_back(v);
        } else if (keyword(k, "endloop")) {
          if (loop.size() < 3) bad("a facet with " + std::to_string(loop.size()) + " vertices (fewer than 3)");
          // Fan over the loop (3 vertices in every STL writer we know of).
          const uint32_t base = uint32_t(soup.vertices.size());
          soup.vertices.insert(soup.vertices.end(), loop.begin(), loop.end());
          for (uint32_t i = 1; i + 1 < loop.size(); ++i) soup.triangles.push_back({base, base + i, base + i + 1});
          ++*facets;
          st = St::kEndLoop;
        } else {
          bad("expected 'vertex' or 'endloop'");
        }
        break;
      case St::kEndLoop:
        if (!keyword(k, "endfacet")) bad("expected 'endfacet'");
        st = St::kSolid;
        break;
    }
  }
  if (st != St::kOutside)
    fail(where, "truncated or corrupt ASCII STL file: it does not end with an 'endsolid' line");
  return soup;
}

}  // namespace

TriangleSoup read_stl(const std::string& data, const std::string& where, uint64_t* polygons) {
  *polygons = 0;
  if (data.size() >= 84) {
    uint32_t n;
    std::memcpy(&n, data.data() + 80, 4);
    if (84 + 50 * uint64_t(n) == data.size()) {
      *polygons = n;
      return read_binary_stl(data, n, where);
    }
  }
  size_t i = 0;
  while (i < data.size() && std::isspace(static_cast<unsigned char>(data[i]))) ++i;
  if (data.size() - i >= 5 && keyword(std::string_view(data).substr(i, 5), "solid")) {
    // A cut ascii file usually ends inside a facet: say "endsolid" (the usual cause) first.
    size_t e = data.size();
    while (e > 0 && std::isspace(static_cast<unsigned char>(data[e - 1]))) --e;
    size_t b = e;
    while (b > 0 && data[b - 1] != '\n' && data[b - 1] != '\r') --b;
    while (b < e && blank(data[b])) ++b;
    if (!keyword(std::string_view(data).substr(b, std::min<size_t>(8, e - b)), "endsolid"))
      fail(where, "truncated or corrupt ASCII STL file: it does not end with an 'endsolid' line");
    return read_ascii_stl(data, where, polygons);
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

}  // namespace ssv::mesh_detail
