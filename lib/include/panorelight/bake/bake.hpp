// panorelight — the bake (pano-bake): a primary ray per pixel from the eye, then, for each
// light of the grid (and each held-out light), shadow rays and the glTF BRDF (shading.hpp).
//
// Primary rays: one per pixel through the pixel centre (PanoramaSpec::pixel_direction), from
// the eye E; the hit P = E + t·V (the seed's intersection map), depth t = |P − E|.
// Shadow rays: from P offset along the geometric normal (on the viewer's side) by
// ε = 1e-4 · max(t, 0.01 · scene diagonal), toward the light: directional lights to infinity,
// a point light at S to |S − P|·(1 − 1e-4) (to S, not beyond). A pixel is lit by L only when
// both N·L > 0 and Ng·L > 0 (a light behind the geometric surface is blocked by the surface
// itself) and the shadow ray is unblocked. Shadow rays are traced 16 pixels at a time
// (rtcOccluded16, coherent), pixels in row-major order.
// Value under a light: brdf_cos (π·f_r·N·L) · colour · intensity · falloff; emissive is kept
// out of every per-light value and written to emissive.exr. Miss pixels are 0 everywhere
// (A = 0, depth = +inf).
//
// Determinism: the work is cut into fixed pixel blocks and lights; every output value depends
// only on its pixel and light, so the bytes are the same at any thread count.
#pragma once
#include <glm/vec3.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "panorelight/bake/gi.hpp"
#include "panorelight/bake/manifest.hpp"
#include "panorelight/bake/raytrace.hpp"
#include "panorelight/bake/shading.hpp"
#include "panorelight/core/progress.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/lights.hpp"
#include "panorelight/math/panorama.hpp"
#include "panorelight/scene/scene.hpp"

namespace pano {

// Per-pixel results of the primary pass, structure-of-arrays (pixel i = y·W + x).
struct PrimaryData {
  PanoramaSpec pano;
  glm::dvec3 eye{0};
  size_t count = 0;
  std::vector<uint8_t> hit;       // 1 hit, 0 miss
  std::vector<float> depth;       // t (inf on miss)
  std::vector<float> ox, oy, oz;  // shadow-ray origins (P offset along Ng)
  std::vector<float> px, py, pz;  // P = E + t·V
  std::vector<float> nx, ny, nz;  // shading normal
  std::vector<float> gx, gy, gz;  // geometric normal (viewer's side)
  std::vector<float> vx, vy, vz;  // V = −ray direction (toward the eye)
  std::vector<BrdfParams> brdf;   // light-independent BRDF parameters
  std::vector<glm::vec3> albedo, emissive;
};

// What Baker::render computes: the whole value (the default), the direct light only, or the
// indirect light only (the bounces; direct + indirect = all, value for value). The vis basis
// (direct_vis.hpp) fits the indirect part and holds the direct part as visibility.
enum class RenderPart { All, Direct, Indirect };

// The scene's BVH and the primary pass from one eye; renders any light.
class Baker {
 public:
  Baker(const Scene& scene, const PanoramaSpec& pano, const glm::dvec3& eye);
  const PrimaryData& primary() const { return prim_; }
  const RayTracer& tracer() const { return tracer_; }
  // Builds the global-illumination operators (gi.hpp) when opt.bounces > 0: from then on
  // every render adds the light's N diffuse bounces.
  void enable_indirect(const Scene& scene, const GiOptions& opt);
  const IndirectLight* indirect() const { return gi_.get(); }
  // Renders `light` into rgb (W·H·3 floats) in parallel over fixed pixel blocks; returns the
  // number of shadow rays traced.
  uint64_t render(const Light& light, float* rgb) const;
  // Renders pixels [begin, end) only (no parallelism) into rgb[0 .. 3·(end − begin));
  // returns shadow rays traced. With indirect light enabled, `gathered` must be
  // indirect()->gather(light) (computed once per light for all ranges).
  uint64_t render_range(const Light& light, size_t begin, size_t end, float* rgb,
                        const RgbVector* gathered = nullptr) const;
  // The part of the value render() and render_range() compute (RenderPart::All unless set).
  void set_part(RenderPart part) { part_ = part; }
  RenderPart part() const { return part_; }
  // lit[i] = 1 when pixel begin + i is lit by directional or point `light` (hit, N·L > 0,
  // N_g·L > 0, a positive scale and the shadow ray unblocked: the bake's test, bit for bit),
  // else 0, for pixels [begin, end) (no parallelism).
  void lit_range(const Light& light, size_t begin, size_t end, uint8_t* lit) const;
  // The shadow-ray packets render() traces for `light` (for benchmarks).
  std::vector<RayPacket16> shadow_packets(const Light& light) const;

 private:
  // Fills a packet for pixels [p0, p0 + n); returns the number of active lanes.
  int make_packet(const Light& light, size_t p0, int n, RayPacket16& pk, float* lx, float* ly,
                  float* lz, float* scale) const;
  RayTracer tracer_;
  PrimaryData prim_;
  std::unique_ptr<IndirectLight> gi_;
  RenderPart part_ = RenderPart::All;
};

// Which axes the panorama takes (panorama.hpp orientation): Default = the camera's when the
// eye is a camera's, else world axes; Camera = the rotation of --camera NAME (or the first
// camera) even with --eye; World = world axes always.
enum class Orient { Default, Camera, World };

struct BakeOptions {
  PanoramaSpec pano;  // cylindrical 1024x256
  std::string grid = "latlong:16x32";
  std::string camera;               // camera node name; "" = the first (or --eye)
  std::optional<glm::dvec3> eye;    // overrides the camera
  Orient orient = Orient::Default;  // --orient (the bake sets pano.orientation from it)
  // Held-out light sources, rendered in this order to heldout/: light-list JSON files, or
  // "scene" for the scene file's own KHR_lights_punctual lights (Scene::lights). Empty = none.
  std::vector<std::string> lights;
  LightUnits light_units = LightUnits::Photometric;  // of the scene's KHR lights (scene.hpp)
  GiOptions gi;           // gi.bounces = N diffuse bounces (0: direct light only), gi.hpp
  bool write_ref = true;  // ref/NNNN.exr
  std::string compression =
      "zip:1";            // EXR compression (lossless: zip[:level], zips, piz, rle, none)
  std::string tiles_dir;  // fused tile store ("" = none)
  int tile_w = 16, tile_h = 16;
  uint64_t max_memory = 0;  // --max-memory: refuse up front above it (0 = no cap; memlimit.hpp)
  double proxy_error_m = 0.001;  // --proxy-error: the occluder proxy's bound (occluders.hpp)
};

struct BakeResult {
  BakeManifest manifest;
  uint64_t shadow_rays = 0;
  double seconds_primary = 0, seconds_lights = 0, seconds_gi_setup = 0;
  GiStats gi_stats;  // IndirectLight::stats() when bounces > 0
};

using WarnFn = std::function<void(const std::string&)>;

// Resolves the eye: --eye, else the named camera (unknown: Error BadInput listing the names),
// else the first camera, else the centre of the scene's bounds (with a warning).
glm::dvec3 resolve_eye(const Scene& scene, const std::string& scene_file, const BakeOptions& o,
                       std::string& camera, std::string& source, const WarnFn& warn);

// Resolves the panorama's orientation (BakeOptions::orient) given resolve_eye's camera ("" for
// --eye or the bounds' centre); sets orientation_camera to the camera used ("" = world axes).
// Orient::Camera without a camera in the scene, or naming an unknown one: Error BadInput.
glm::dmat3 resolve_orientation(const Scene& scene, const std::string& scene_file,
                               const BakeOptions& o, const std::string& camera,
                               std::string& orientation_camera);

// Bakes a loaded scene into out_dir (DESIGN.md "Files between stages"); the manifest is
// written last. Throws Error.
BakeResult bake_scene(const Scene& scene, const std::string& scene_file, const std::string& out_dir,
                      const BakeOptions& o, const std::string& tool, Progress& progress,
                      const WarnFn& warn);

// --max-memory's estimate of a bake (memlimit.hpp): the primary pass's per-pixel arrays + the
// primary maps' image, + per thread one float RGB panorama and its EXR encode copy, + per
// thread a fused tile (--tiles).
uint64_t bake_memory_estimate(int width, int height, size_t grid_lights, bool tiles, int tile_w,
                              int tile_h, int threads);

// load_scene + bake_scene.
BakeResult bake(const std::string& scene_file, const std::string& out_dir, const BakeOptions& o,
                const std::string& tool, Progress& progress, const WarnFn& warn);

}  // namespace pano
