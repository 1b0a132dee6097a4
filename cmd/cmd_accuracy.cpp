#include <cstdio>
#include <memory>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "builders/mesh/scene_load.h"
#include "cmd/commands.h"
#include "common/atomic_file.h"
#include "common/errors.h"
#include "common/machine.h"
#include "common/version.h"
#include "raytrace/accuracy/accuracy.h"
#include "structures/registry.h"

namespace ssv::cmd {
namespace {

std::vector<int> parse_levels(const std::string& list) {
  std::vector<int> out;
  std::stringstream ss(list);
  for (std::string item; std::getline(ss, item, ',');) {
    if (item.empty()) continue;
    size_t used = 0;
    int l = 0;
    try {
      l = std::stoi(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size()) throw UsageError("--levels expects a comma-separated list of integers, got '" + list + "'");
    if (l < kMinLevels || l > kMaxLevels)
      throw UsageError("level " + item + " out of range [" + std::to_string(kMinLevels) + ", " +
                       std::to_string(kMaxLevels) + "]");
    out.push_back(l);
  }
  if (out.empty()) throw UsageError("--levels lists no level");
  return out;
}

void print_header(const std::string& scene, uint64_t triangles, const AccuracyRequest& req, const char* structure) {
  std::printf("%s (%llu triangles), %s, camera %s, %dx%d, %d frames, %d threads; depth error = |t_voxel - t_mesh| "
              "along the ray\n",
              scene.c_str(), (unsigned long long)triangles, structure, req.view.name.c_str(), req.width, req.height,
              std::max(1, req.frames), std::max(1, req.threads));
  std::printf("%5s %6s %11s | %7s %6s %6s | %7s %7s %7s %8s | %9s %9s %9s | %9s %9s %6s | %7s %7s\n", "level", "res",
              "voxels", "agree%", "vox+", "mesh+", "err", "signed", "p99", "max", "err/diag", "p99/diag",
              "max/diag", "voxel ms", "embree ms", "ratio", "vox MR/s", "emb MR/s");
  std::printf("%5s %6s %11s | %7s %6s %6s | %33s | %29s | %26s | %15s\n", "", "", "", "", "", "", "(voxel units)",
              "(scene-diagonal units)", "(median of frames)", "");
}

void print_row(const AccuracyLevel& l) {
  const AccuracyResult& r = l.result;
  const HitComparison& c = r.cmp;
  std::printf("%5d %6llu %11llu | %7.3f %6llu %6llu | %7.3f %7.3f %7.3f %8.2f | %9.2e %9.2e %9.2e | %9.3f %9.3f %6.2f | "
              "%7.2f %7.2f\n",
              l.levels, (unsigned long long)l.structure.grid.resolution(), (unsigned long long)l.structure.voxels,
              100.0 * c.agreement(), (unsigned long long)c.voxel_only, (unsigned long long)c.mesh_only, c.voxels.mean,
              c.voxels.signed_mean, c.voxels.p99, c.voxels.max, c.diagonal.mean, c.diagonal.p99, c.diagonal.max,
              r.voxel_seconds * 1e3, r.mesh_seconds * 1e3, r.time_ratio(), r.voxel_rays_per_second() / 1e6,
              r.mesh_rays_per_second() / 1e6);
  std::fflush(stdout);
}

}  // namespace

Action add_accuracy(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "accuracy", "Depth and hit accuracy of the voxel tracer against the exact mesh (Embree), and both trace times");
  struct Opts {
    std::string input, levels, structure = "ssvdag", camera = "overview", views, data_root, embree = "single", hits_csv;
    int width = 320, height = 200, frames = 5, threads = 0;
    bool json = false, no_beam = false, no_splat = false;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("input", o->input, "Mesh file (obj, ply, off, stl; .gz/.zip) or proc:plant|statue|atrium")->required();
  sub->add_option("--levels,-L", o->levels, "Comma-separated octree levels, e.g. 8,9,10,11")->required();
  sub->add_option("--structure", o->structure, "Traced structure: " + traversable_format_names());
  sub->add_option("--camera", o->camera, "Named view (overview, front, top, closeup, and per-scene ones)");
  sub->add_option("--views", o->views, "JSON file of named views (default: the built-in ones)");
  sub->add_option("--width", o->width, "Image width")->check(CLI::Range(1, 16384));
  sub->add_option("--height", o->height, "Image height")->check(CLI::Range(1, 16384));
  sub->add_option("--frames", o->frames, "Frames traced by each tracer; times are their median")
      ->check(CLI::Range(1, 100000));
  sub->add_option("--threads,-j", o->threads, "Threads for tracing and building (default: all)");
  sub->add_option("--embree", o->embree, "Embree ray submission: single (rtcIntersect1) or packet16 (rtcIntersect16)")
      ->check(CLI::IsMember({"single", "packet16"}));
  sub->add_option("--data-root", o->data_root, "Where relative mesh paths are looked up (default $SSVDAG_DATA or ../shared/data/meshes)");
  sub->add_option("--hits-csv", o->hits_csv,
                  "Write one CSV row per pixel (voxel and mesh t, mesh normal and hit point) to PREFIX-L<level>.csv");
  sub->add_flag("--no-beam", o->no_beam, "Voxel tracer without a start pass, beam or splat (every ray walks from the grid entry)");
  sub->add_flag("--no-splat", o->no_splat,
                "CPU tracer: primary rays started by the beam pass instead of the splat pass (same hits)");
  sub->add_flag("--json", o->json, "Print one JSON record per level instead of the table");
  return [o]() {
    const auto levels = parse_levels(o->levels);
    const auto format = parse_format(o->structure);
    if (!format) throw UsageError("unknown structure '" + o->structure + "'");
    if (!format_is_traversable(*format))
      throw UsageError("the " + o->structure + " structure cannot be traced; use one of " + traversable_format_names());
    AccuracyRequest req;
    req.width = o->width;
    req.height = o->height;
    req.frames = o->frames;
    req.threads = o->threads > 0 ? o->threads : int(std::max(1u, std::thread::hardware_concurrency()));
    req.embree_mode = o->embree == "packet16" ? EmbreeMode::kPacket16 : EmbreeMode::kSingle;
    req.beam = !o->no_beam;
    req.splat = !o->no_splat;
    req.view = named_view(o->input, o->camera, o->views.empty() ? std::string() : read_file(o->views));
    SceneInfo info;
    const TriangleSoup soup = load_scene(o->input, default_data_root(o->data_root), &info);
    if (!o->json) print_header(o->input, soup.triangle_count(), req, format_name(*format));
    for (int l : levels) {
      if (!o->hits_csv.empty()) req.hits_csv = o->hits_csv + "-L" + std::to_string(l) + ".csv";
      const AccuracyLevel r = run_accuracy_level(soup, l, *format, req, req.threads);
      if (r.result.bound_reached) throw Error("a ray reached the traversal's iteration bound (a tracer bug)");
      if (o->json) {
        nlohmann::json j = accuracy_json(o->input, r, req);
        j["triangles"] = soup.triangle_count();
        j["input_path"] = info.resolved;
        // Like every result record: which binary and machine produced it.
        j["tool"] = {{"name", "ssvdag"}, {"version", project_version()}, {"git_revision", git_revision()}};
        j["machine"] = to_json(machine_info());
        std::printf("%s\n", j.dump().c_str());
        std::fflush(stdout);
      } else {
        print_row(r);
      }
    }
    return int(kOk);
  };
}

}  // namespace ssv::cmd
