#include "raytrace/accuracy/embree_scene.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include "common/errors.h"

namespace ssv {
namespace {

const char* error_name(RTCError e) {
  switch (e) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_UNKNOWN: return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
  }
  return "unrecognised error";
}

void check(RTCDevice device, const char* what) {
  const RTCError e = rtcGetDeviceError(device);
  if (e != RTC_ERROR_NONE) throw Error(std::string("Embree: ") + what + ": " + error_name(e));
}

// Runs work(begin, end) over [0, n) in runs of `chunk` on `threads` threads.
template <class F>
void parallel_chunks(size_t n, size_t chunk, int threads, const F& work) {
  chunk = std::max<size_t>(chunk, 1);
  std::atomic<size_t> next{0};
  auto run = [&] {
    for (size_t i; (i = next.fetch_add(chunk)) < n;) work(i, std::min(n, i + chunk));
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(run);
  run();
  for (auto& t : pool) t.join();
}

}  // namespace

const char* embree_mode_name(EmbreeMode m) { return m == EmbreeMode::kPacket16 ? "packet16" : "single"; }

struct EmbreeScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

EmbreeScene::EmbreeScene(const TriangleSoup& soup, const GridSpec& grid, int build_threads)
    : impl_(std::make_unique<Impl>()) {
  const auto start = std::chrono::steady_clock::now();
  if (soup.vertices.size() > std::numeric_limits<uint32_t>::max() ||
      soup.triangles.size() > std::numeric_limits<uint32_t>::max())
    throw LimitError("Embree: more than 2^32 vertices or triangles");
  const std::string config = build_threads > 0 ? "threads=" + std::to_string(build_threads) : std::string();
  impl_->device = rtcNewDevice(config.empty() ? nullptr : config.c_str());
  if (!impl_->device) throw Error(std::string("Embree: cannot create a device: ") + error_name(rtcGetDeviceError(nullptr)));
  RTCDevice dev = impl_->device;
  impl_->scene = rtcNewScene(dev);
  check(dev, "creating the scene");
  // Robust: watertight edges, so rays through shared edges of a closed mesh never slip through.
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geom = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
  check(dev, "creating the triangle geometry");
  rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                        3 * sizeof(float), soup.vertices.size()));
  auto* idx = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                             3 * sizeof(uint32_t), soup.triangles.size()));
  if (!v || !idx) {
    rtcReleaseGeometry(geom);
    check(dev, "allocating the mesh buffers");
    throw Error("Embree: cannot allocate the mesh buffers");
  }
  // Grid space as the voxelizer sees it: (p - origin) * N / size.
  const double k = double(grid.resolution()) / grid.size;
  for (size_t i = 0; i < soup.vertices.size(); ++i)
    for (int a = 0; a < 3; ++a) v[3 * i + a] = float((double(soup.vertices[i][a]) - grid.origin[a]) * k);
  for (size_t i = 0; i < soup.triangles.size(); ++i)
    for (int a = 0; a < 3; ++a) idx[3 * i + a] = soup.triangles[i][a];
  rtcCommitGeometry(geom);
  rtcAttachGeometry(impl_->scene, geom);
  rtcReleaseGeometry(geom);
  check(dev, "committing the triangle geometry");
  rtcCommitScene(impl_->scene);
  check(dev, "building the BVH");
  triangles_ = soup.triangles.size();
  build_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

EmbreeScene::~EmbreeScene() = default;

std::string EmbreeScene::version() { return "Embree " RTC_VERSION_STRING; }

void EmbreeScene::intersect(std::span<const SsvRay> rays, std::span<float> t_out, int threads, size_t chunk,
                            EmbreeMode mode) const {
  if (t_out.size() != rays.size()) throw UsageError("EmbreeScene::intersect: output size differs from the ray count");
  const RTCScene scene = impl_->scene;
  const float inf = std::numeric_limits<float>::infinity();
  if (mode == EmbreeMode::kSingle) {
    parallel_chunks(rays.size(), chunk, std::max(threads, 1), [&](size_t b, size_t e) {
      RTCIntersectContext ctx;
      rtcInitIntersectContext(&ctx);
      ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
      for (size_t i = b; i < e; ++i) {
        const SsvRay& r = rays[i];
        RTCRayHit rh;
        rh.ray.org_x = r.ox, rh.ray.org_y = r.oy, rh.ray.org_z = r.oz;
        rh.ray.dir_x = r.dx, rh.ray.dir_y = r.dy, rh.ray.dir_z = r.dz;
        rh.ray.tnear = 0.0f;
        rh.ray.tfar = r.tmax;
        rh.ray.time = 0.0f;
        rh.ray.mask = 0xFFFFFFFFu;
        rh.ray.id = 0;
        rh.ray.flags = 0;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(scene, &ctx, &rh);
        t_out[i] = rh.hit.geomID != RTC_INVALID_GEOMETRY_ID ? rh.ray.tfar : inf;
      }
    });
  } else {
    // Runs are rounded up to whole packets so that packets never straddle two threads.
    parallel_chunks(rays.size(), (std::max<size_t>(chunk, 1) + 15) / 16 * 16, std::max(threads, 1),
                    [&](size_t b, size_t e) {
                      RTCIntersectContext ctx;
                      rtcInitIntersectContext(&ctx);
                      ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
                      RTCRayHit16 rh;
                      alignas(64) int valid[16];
                      for (size_t p = b; p < e; p += 16) {
                        const size_t n = std::min<size_t>(16, e - p);
                        for (size_t j = 0; j < 16; ++j) {
                          const SsvRay& r = rays[p + std::min(j, n - 1)];
                          valid[j] = j < n ? -1 : 0;
                          rh.ray.org_x[j] = r.ox, rh.ray.org_y[j] = r.oy, rh.ray.org_z[j] = r.oz;
                          rh.ray.dir_x[j] = r.dx, rh.ray.dir_y[j] = r.dy, rh.ray.dir_z[j] = r.dz;
                          rh.ray.tnear[j] = 0.0f;
                          rh.ray.tfar[j] = r.tmax;
                          rh.ray.time[j] = 0.0f;
                          rh.ray.mask[j] = 0xFFFFFFFFu;
                          rh.ray.id[j] = unsigned(j);
                          rh.ray.flags[j] = 0;
                          rh.hit.geomID[j] = RTC_INVALID_GEOMETRY_ID;
                          rh.hit.instID[0][j] = RTC_INVALID_GEOMETRY_ID;
                        }
                        rtcIntersect16(valid, scene, &ctx, &rh);
                        for (size_t j = 0; j < n; ++j)
                          t_out[p + j] = rh.hit.geomID[j] != RTC_INVALID_GEOMETRY_ID ? rh.ray.tfar[j] : inf;
                      }
                    });
  }
}

void EmbreeScene::intersect_with_normals(std::span<const SsvRay> rays, std::span<float> t_out,
                                         std::span<std::array<float, 3>> normal_out, int threads, size_t chunk) const {
  if (t_out.size() != rays.size() || normal_out.size() != rays.size())
    throw UsageError("EmbreeScene::intersect_with_normals: output size differs from the ray count");
  const RTCScene scene = impl_->scene;
  const float inf = std::numeric_limits<float>::infinity();
  parallel_chunks(rays.size(), chunk, std::max(threads, 1), [&](size_t b, size_t e) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (size_t i = b; i < e; ++i) {
      const SsvRay& r = rays[i];
      RTCRayHit rh{};
      rh.ray.org_x = r.ox, rh.ray.org_y = r.oy, rh.ray.org_z = r.oz;
      rh.ray.dir_x = r.dx, rh.ray.dir_y = r.dy, rh.ray.dir_z = r.dz;
      rh.ray.tnear = 0.0f;
      rh.ray.tfar = r.tmax;
      rh.ray.mask = 0xFFFFFFFFu;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scene, &ctx, &rh);
      const bool hit = rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
      t_out[i] = hit ? rh.ray.tfar : inf;
      const double len = std::sqrt(double(rh.hit.Ng_x) * rh.hit.Ng_x + double(rh.hit.Ng_y) * rh.hit.Ng_y +
                                   double(rh.hit.Ng_z) * rh.hit.Ng_z);
      normal_out[i] = hit && len > 0 ? std::array<float, 3>{float(rh.hit.Ng_x / len), float(rh.hit.Ng_y / len),
                                                            float(rh.hit.Ng_z / len)}
                                     : std::array<float, 3>{0, 0, 0};
    }
  });
}

std::vector<float> EmbreeScene::intersect(std::span<const SsvRay> rays, int threads, size_t chunk,
                                          EmbreeMode mode) const {
  std::vector<float> t(rays.size());
  intersect(rays, t, threads, chunk, mode);
  return t;
}

}  // namespace ssv
