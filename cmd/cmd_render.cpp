#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "cmd/commands.h"
#include "structures/registry.h"
#include "common/atomic_file.h"
#include "common/errors.h"
#include "raytrace/image/png_write.h"
#include "raytrace/render/render.h"
#include "raytrace/render/render_gl.h"
#include "raytrace/view/viewer.h"
#include "structures/structure_file.h"

namespace ssv::cmd {
namespace {

std::string lit_text(const RenderOutput& r) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f %%", 100 * lit_fraction(r));
  return b;
}

}  // namespace

Action add_render(CLI::App& app) {
  auto* sub = app.add_subcommand("render", "Ray-trace a structure file to a PNG (GL compute or C++ reference)");
  struct Opts {
    std::string file, backend = "gl", camera = "overview", orbit, out, views;
    int width = 640, height = 360, frames = 1, threads = 0;
    bool no_shadows = false, no_beam = false, no_splat = false, json = false;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("file", o->file, "A .ssv structure file (" + traversable_format_names() + ")")->required();
  sub->add_option("--backend", o->backend, "gl (compute shader, headless EGL) or cpu (C++ reference tracer)")
      ->check(CLI::IsMember({"gl", "cpu"}));
  sub->add_option("--width", o->width, "Image width")->check(CLI::Range(1, 16384));
  sub->add_option("--height", o->height, "Image height")->check(CLI::Range(1, 16384));
  sub->add_option("--camera", o->camera, "Named view (overview, front, top, closeup, and per-scene ones such as center)");
  sub->add_option("--orbit", o->orbit, "yaw,pitch,distance: orbit view in degrees and root-cube sides (overrides --camera)");
  sub->add_option("--views", o->views, "JSON file of named views (default: the built-in ones)");
  sub->add_option("--frames", o->frames, "Frames to render; timings are their median")->check(CLI::Range(1, 100000));
  sub->add_option("--threads,-j", o->threads, "CPU backend threads (default: all)");
  sub->add_flag("--no-shadows", o->no_shadows, "Primary rays only");
  sub->add_flag("--no-beam", o->no_beam, "No start pass (beam or splat): every primary ray walks from the grid entry (same hits, more steps)");
  sub->add_flag("--no-splat", o->no_splat,
                "CPU tracer: primary rays started by the beam pass instead of the splat pass (same hits)");
  sub->add_option("--out,-o", o->out, "Output PNG")->required();
  sub->add_flag("--json", o->json, "Print one JSON record of the run");
  return [o]() {
    const Structure s = load_structure(o->file);
    RenderRequest req;
    req.width = o->width;
    req.height = o->height;
    req.frames = o->frames;
    req.shadows = !o->no_shadows;
    req.beam = !o->no_beam;
    req.splat = !o->no_splat;
    req.threads = o->threads > 0 ? o->threads : int(std::max(1u, std::thread::hardware_concurrency()));
    const std::string views = o->views.empty() ? std::string() : read_file(o->views);
    const std::string scene = view::scene_of(o->file);
    if (!o->orbit.empty()) {
      double yaw, pitch, dist;
      char c1, c2;
      std::istringstream ss(o->orbit);
      if (!(ss >> yaw >> c1 >> pitch >> c2 >> dist) || c1 != ',' || c2 != ',')
        throw UsageError("--orbit expects yaw,pitch,distance, got '" + o->orbit + "'");
      req.view = orbit_view(yaw, pitch, dist);
    } else {
      req.view = named_view(scene, o->camera, views);
    }
    const RenderOutput r = o->backend == "gl" ? render_gl(s, req) : render_cpu(s, req);
    if (r.bound_reached) throw Error("a ray reached the traversal's iteration bound (a tracer bug): image not written");
    std::vector<uint8_t> rgb(r.rgba.size() * 3);
    for (size_t i = 0; i < r.rgba.size(); ++i)
      for (int k = 0; k < 3; ++k) rgb[3 * i + k] = uint8_t(r.rgba[i] >> (8 * k));
    write_png(o->out, uint32_t(req.width), uint32_t(req.height), rgb);
    const double med = median(r.frame_seconds);
    const uint64_t rays = r.primary_rays + r.shadow_rays;
    const std::string hash = hex64(hit_voxel_hash(r.hits));
    const StructureInfo& i = s.info();
    nlohmann::json j = {{"backend", r.backend},
                        {"device", r.device},
                        {"driver", r.driver},
                        {"structure", {{"file", o->file}, {"format", format_name(i.format)}, {"levels", i.levels},
                                       {"nodes", i.nodes()}, {"bytes", i.data_bytes}, {"scene", scene}}},
                        {"camera", req.view.name},
                        {"width", req.width},
                        {"height", req.height},
                        {"shadows", req.shadows},
                        {"frames", r.frame_seconds.size()},
                        {"frame_seconds", r.frame_seconds},
                        {"clock", r.clock},
                        {"frame_cpu_seconds", r.cpu_seconds},
                        {"median_frame_seconds", med},
                        {"fps", med > 0 ? 1.0 / med : 0.0},
                        {"primary_rays", r.primary_rays},
                        {"shadow_rays", r.shadow_rays},
                        {"rays_per_second", med > 0 ? double(rays) / med : 0.0},
                        {"hit_pixels", r.hit_pixels},
                        {"lit_pixels", r.lit_pixels},
                        {"hit_fraction", hit_fraction(r)},
                        {"lit_fraction", req.shadows ? nlohmann::json(lit_fraction(r)) : nlohmann::json()},
                        {"hit_voxel_hash", hash},
                        {"max_iterations", r.max_iterations},
                        {"iterations_per_primary_ray", r.primary_rays ? double(r.primary_iterations) / double(r.primary_rays) : 0.0},
                        {"start_pass", start_pass_name(r)},
                        {"beam", beam_json(r)},
                        {"beam_setup_seconds", r.beam_setup_seconds},
                        {"splat_setup_seconds", r.splat_setup_seconds},
                        {"splat_visits", r.splat_visits},
                        {"image", o->out}};
    if (o->json)
      std::printf("%s\n", j.dump().c_str());
    else
      std::printf("%s %s %dx%d: %.2f ms/frame (%.1f fps), %.2f Mrays/s, %.1f %% hit, %s lit -> %s\n", r.backend.c_str(),
                  format_name(i.format), req.width, req.height, med * 1e3, med > 0 ? 1 / med : 0.0,
                  med > 0 ? double(rays) / med / 1e6 : 0.0, 100 * hit_fraction(r),
                  req.shadows ? lit_text(r).c_str() : "-",
                  o->out.c_str());
    return int(kOk);
  };
}

}  // namespace ssv::cmd
