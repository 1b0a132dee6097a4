// .gz and .zip inputs, unpacked in memory (zlib, libzip).
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <zip.h>
#include <zlib.h>

#include "builders/mesh/mesh_formats.h"

namespace fs = std::filesystem;

namespace ssv::mesh_detail {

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
  // The declared size is reserved only where deflate could reach it from the archive's
  // bytes (at most about 1032:1), as gunzip trusts its trailer: a corrupt header must not
  // reserve gigabytes (fuzz_zip found a 2 GB one in a few hundred bytes).
  if ((st.valid & ZIP_STAT_SIZE) && st.size / 1100 <= in.size())
    out.reserve(size_t(std::min<zip_uint64_t>(st.size, zip_uint64_t(1) << 34)));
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

}  // namespace ssv::mesh_detail
