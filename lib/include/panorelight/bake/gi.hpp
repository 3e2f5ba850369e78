// panorelight — global illumination in the bake (pano-bake --bounces N): N diffuse
// interreflections after the first hit, computed once for all lights of a bake.
//
// Why this method. Indirect light is smooth in the light direction and, away from contacts,
// in space, while the bake needs it for hundreds of lights: path tracing every light at
// hundreds of samples per pixel would cost hundreds of times the direct bake. So the
// light-independent work — where light can travel — is done once, as sparse linear
// operators, and each light only pays for a few sparse matrix-vector products:
//
//   1. A surface cache (radiosity-like): the scene's surfaces are sampled by area
//      (deterministic, ~4 samples per cell) and binned into cells of a voxel grid × the
//      6 signed axes of the side's normal (so the two faces of a wall stay apart); each
//      occupied cell is one cache point x with a representative surface sample (position,
//      normals) and the mean diffuse albedo ρ(x) of its samples. Cell size h is chosen so
//      the scene has about GiOptions::cache_points cells.
//   2. Cache transport T: each cache point gathers `cache_rays` cosine-weighted rays; a ray's
//      hit is looked up in the cache (its cell and side; a missing cell falls back to the
//      nearest occupied neighbour cell of the same side), and T(x, y) = ρ(x) · (rays from x
//      that hit y) / cache_rays: for a Lambertian surface L_out = ρ/π ∫ L_in cos dω, whose
//      cosine-weighted estimate is ρ · mean L_in.
//   3. A final gather at sample pixels (every `stride` pixels in x and y): `gather_rays`
//      cosine-weighted rays from the pixel's surface point, looked up in the cache the same
//      way, G(s, y) = (rays from s that hit y) / gather_rays.
//   4. Denoising of the gathered values on the sample grid: `denoise_levels` levels of an
//      à-trous filter (5x5 B3-spline taps at steps 1, 2, 4 samples) whose weights stop at
//      edges by the same geometric similarity as the interpolation below (normals and
//      tangent-plane distance only, never the light, so it stays one fixed linear operator).
//      Both this and the interpolation below also apply Ward's validity radius
//      (irradiance caching): a sample's value holds about 0.5·H around it, H the harmonic
//      mean distance of its gather hits, so near corners and contacts — where indirect
//      light changes fast — samples do not carry light far (measured against Cycles: the
//      corner brightening it removes was the largest error).
//   5. Interpolation weights from the samples to every pixel: a tent of radius `filter`
//      sample spacings, times an edge-stopping weight on the normals ((n_p·n_s)⁸) and the
//      distance of the sample's point from the pixel's tangent plane (relative to the sample
//      spacing at that depth), so light does not bleed across corners; a pixel none of whose
//      samples is similar takes the most similar sample within ±2 spacings. The panorama's
//      columns wrap around.
//
// Per light ℓ: B₀(x) = ρ(x) · direct value at x, the mean over up to `cell_samples` of the
// cell's surface samples (shadow rays from each; the light's falloff and cone, lights.hpp); B_{n+1}
// = T·B_n; indirect at pixel p = ρ_d(p) · Σ_s W(p, s) (A Σ_y G(s, y) Σ_{n<N} B_n(y)) with A the
// denoising levels. N = 1 is one bounce (the final gather of the direct light at the cache), N = 2
// adds one cache-to-cache bounce, and so on. ρ_d(p) is the diffuse part of the pixel's glTF BRDF at
// normal incidence, (1 − metallic)·(1 − specular·max(F0))·baseColor: glossy and metallic surfaces
// keep their full direct response (shading.hpp) and receive indirect light only through that
// diffuse part; every surface passes light on as a Lambertian reflector of its diffuse albedo (1 −
// metallic)·baseColor (specular interreflection is not modelled). Emissive surfaces do not light
// the scene (emissive stays light-independent and out of the tiles).
//
// Random numbers come from a counter-based hash of (seed, point, ray), with stratified
// (rotated R2) ray directions, and every sum runs in a fixed order: the same inputs give the
// same bytes at any thread count. The noise is measured by baking with two seeds (README).
#pragma once
#include <nlohmann/json.hpp>

#include <glm/vec3.hpp>

#include <cstdint>
#include <memory>
#include <vector>

#include "panorelight/bake/indirect_operator.hpp"
#include "panorelight/bake/raytrace.hpp"
#include "panorelight/math/lights.hpp"
#include "panorelight/scene/scene.hpp"

namespace pano {

struct PrimaryData;

struct GiOptions {
  int bounces = 0;              // N; 0 = direct light only (no cache is built)
  size_t cache_points = 65536;  // target number of cache cells
  int cache_rays = 64;          // gather rays per cache point (used when N ≥ 2)
  int gather_rays = 256;        // final-gather rays per sample pixel
  int stride = 0;               // sample pixels every `stride` pixels; 0 = max(1, W / 256)
  double filter = 1.5;          // interpolation tent radius, in sample spacings
  int denoise_levels = 2;       // edge-aware à-trous levels on the samples (steps 1, 2)
  int cell_samples = 4;         // surface samples per cell that carry its direct light
  uint64_t seed = 1;
  nlohmann::ordered_json to_json() const;
};

// What IndirectLight built: cell size, counts, rays traced, the share of gather rays whose
// cell was missing (they contribute nothing), seconds.
struct GiStats {
  double cell_size = 0;
  int stride = 0;
  size_t cache_points = 0, cell_light_samples = 0, samples = 0, transport_entries = 0,
         gather_entries = 0;
  uint64_t build_rays = 0;
  double missing_cell_share = 0, seconds = 0;
  nlohmann::ordered_json to_json() const;
};

class IndirectLight {
 public:
  // Builds the cache, the transport and the final gather (light-independent; parallel).
  IndirectLight(const Scene& scene, const RayTracer& tracer, const PrimaryData& primary,
                const GiOptions& opt);
  ~IndirectLight();
  IndirectLight(const IndirectLight&) = delete;
  IndirectLight& operator=(const IndirectLight&) = delete;

  // The gathered radiance Σ_y G(s, y) Σ_{n<N} B_n(y) at every sample (an RgbVector:
  // indirect_operator.hpp) for `light`. Adds the shadow rays it traced to *rays when given.
  RgbVector gather(const Light& light, uint64_t* rays = nullptr) const;
  // The same from a given B₀ at every cache point (3 floats each, cache order): the value
  // (radiance) leaving the point after the first hit, ρ(x)·(the light's value on white there),
  // for light sources other than Light (environments), which compute B₀ themselves.
  RgbVector gather_cache(const std::vector<float>& b0) const;
  // Cache point i: shadow-ray origin (on the surface, offset along ng), shading normal n,
  // geometric normal ng of its side, diffuse albedo ρ — what a light needs to compute B₀.
  struct CachePoint {
    glm::vec3 origin, n, ng, rho;
  };
  CachePoint cache_point(size_t i) const;
  // Adds ρ_d(p)·Σ_s W(p, s)·gathered(s) to rgb for pixels [begin, end) (rgb[0] = pixel begin).
  void add_range(const RgbVector& gathered, size_t begin, size_t end, float* rgb) const;

  // The light-independent operators (indirect_operator.hpp), for the point-light model.
  const IndirectOperator& op() const;

  size_t cache_size() const;
  size_t sample_count() const;
  // What was built (GiStats).
  GiStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pano
