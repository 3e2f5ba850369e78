// pano-bench group "bake": our bake's shadow-ray throughput on the large scene against raw
// Embree packet occlusion (rtcOccluded16 on the same rays, no shading) in the same run, and
// the wall time of the default bake of the attic and of the large scene, and of the attic with
// two diffuse bounces (bake.gi) against 4x its direct-only bake.
#include <embree3/rtcore.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdlib>
#include <filesystem>

#include "bench.hpp"
#include "panorelight/bake/bake.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/parallel.hpp"
#include "panorelight/math/lightgrid.hpp"
#include "panorelight/scene/scene.hpp"

namespace fs = std::filesystem;

namespace pano::bench {
namespace {

// The large scene: the build's scenes/large.glb, else generated into the work folder.
std::string large_scene(const Context& c) {
  fs::path built = fs::path(c.bin_dir).parent_path() / "scenes" / "large.glb";
  if (fs::exists(built)) return built.string();
  std::string out = (fs::path(c.work_dir) / "large.glb").string();
  if (!fs::exists(out)) {
    std::string cmd = fmt::format("'{}/pano-scenegen' -q large -o '{}'", c.bin_dir, out);
    if (std::system(cmd.c_str()) != 0) throw_io(out, "cannot generate the large scene");
  }
  return out;
}

std::vector<Figure> run(const Context& c) {
  std::vector<Figure> figs;
  const std::string large = large_scene(c);
  {
    Scene scene = load_scene(large);
    PanoramaSpec spec;
    if (c.quick) spec.width = 256, spec.height = 64;
    glm::dvec3 eye = scene.cameras.empty() ? 0.5 * (scene.bounds_min + scene.bounds_max)
                                           : scene.cameras.front().position;
    Baker baker(scene, spec, eye);
    LightGrid grid = make_grid("latlong:16x32");
    std::vector<Light> lights;
    for (size_t j = 0; j < grid.size(); j += c.quick ? 64 : 16) {
      Light l;
      l.direction = grid.dirs[j];
      lights.push_back(l);
    }
    // Ours: the bake's per-light rendering (packets built from the SoA primary data,
    // rtcOccluded16, BRDF, stores).
    std::vector<float> rgb(baker.primary().count * 3);
    uint64_t rays = 0;
    double t_ours = time_best(3, [&] {
      rays = 0;
      for (const Light& l : lights) rays += baker.render(l, rgb.data());
    });
    // Limit: rtcOccluded16 alone on the same packets, same fixed blocks of 64 packets.
    std::vector<std::vector<RayPacket16>> packets;
    uint64_t raw_rays = 0;
    for (const Light& l : lights) {
      packets.push_back(baker.shadow_packets(l));
      for (const RayPacket16& p : packets.back())
        for (int k = 0; k < 16; ++k) raw_rays += p.valid[k] != 0;
    }
    // Occlusion overwrites tfar; each packet's tfar is restored (64 bytes) before its call.
    std::vector<std::vector<std::array<float, 16>>> tfar(packets.size());
    for (size_t k = 0; k < packets.size(); ++k)
      for (const RayPacket16& p : packets[k]) {
        std::array<float, 16> a;
        std::copy(p.tfar, p.tfar + 16, a.begin());
        tfar[k].push_back(a);
      }
    RTCScene es = baker.tracer().embree_scene();
    double t_raw = time_best(3, [&] {
      for (size_t k = 0; k < packets.size(); ++k) {
        std::vector<RayPacket16>& work = packets[k];
        parallel_blocks(work.size(), 64, [&](size_t b, size_t e) {
          RTCIntersectContext ctx;
          rtcInitIntersectContext(&ctx);
          ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
          for (size_t i = b; i < e; ++i) {
            std::copy(tfar[k][i].begin(), tfar[k][i].end(), work[i].tfar);
            rtcOccluded16(work[i].valid, es, &ctx, reinterpret_cast<RTCRay16*>(&work[i]));
          }
        });
      }
    });
    Figure f;
    f.name = "bake.occlusion";
    f.unit = "rays/s";
    f.ours = double(rays) / t_ours;
    f.limit = double(raw_rays) / t_raw;
    f.note = fmt::format("large scene ({} triangles), {}x{}, {} lights, {} shadow rays/pass",
                         scene.triangles.size(), spec.width, spec.height, lights.size(), rays);
    figs.push_back(f);
  }
  // Wall time of whole bakes (pano-bake as a subprocess, -q): the goal is 10 s on 2 cores.
  // The default scene as pano-scenegen writes it (byte-identical to scenes/attic/).
  const std::string attic = (fs::path(c.work_dir) / "attic" / "attic.gltf").string();
  if (!fs::exists(attic)) {
    std::string cmd = fmt::format("'{}/pano-scenegen' -q attic -o '{}'", c.bin_dir, attic);
    if (std::system(cmd.c_str()) != 0) throw_io(attic, "cannot generate the attic scene");
  }
  std::string size = c.quick ? " --size 256x64 --grid latlong:4x8" : "";
  std::string thr = c.threads > 0 ? fmt::format(" --threads {}", c.threads) : "";
  double attic_direct = 0;
  for (const auto& [name, scene] : {std::pair<std::string, std::string>{"bake.wall_attic", attic},
                                    {"bake.wall_large", large}}) {
    std::string out = (fs::path(c.work_dir) / (name + "-out")).string();
    std::string cmd =
        fmt::format("'{}/pano-bake' '{}' -o '{}' -q{}{}", c.bin_dir, scene, out, size, thr);
    Figure f;
    f.name = name;
    f.unit = "s";
    f.ours = wall_of(cmd);
    f.limit = 10.0;
    f.note = fmt::format(
        "wall seconds of `pano-bake{}{}` (default 1024x256, 512 lights); "
        "limit = the 10 s goal, ratio < 1 meets it",
        size, thr);
    fs::remove_all(out);
    if (name == "bake.wall_attic") attic_direct = f.ours;
    figs.push_back(f);
  }
  {
    // Global illumination: the same attic bake with 2 diffuse bounces (every grid and
    // held-out light), against 4x the direct-only bake just measured (the budget).
    std::string out = (fs::path(c.work_dir) / "bake.gi-out").string();
    std::string cmd = fmt::format("'{}/pano-bake' '{}' -o '{}' -q --bounces 2{}{}", c.bin_dir,
                                  attic, out, size, thr);
    Figure f;
    f.name = "bake.gi";
    f.unit = "s";
    f.ours = wall_of(cmd);
    f.limit = 4.0 * attic_direct;
    f.note = fmt::format(
        "wall seconds of `pano-bake --bounces 2{}{}` on the attic; limit = 4x the direct-only "
        "bake of the same run ({:.2f} s); ratio < 1 meets the budget",
        size, thr, attic_direct);
    fs::remove_all(out);
    figs.push_back(f);
  }
  return figs;
}

const bool reg = add("bake", run);

}  // namespace
}  // namespace pano::bench
