// panorelight — point lights inside rooms: the near-field point-light model (pano-relight's
// default for point lights; the seed's tile lookup stays as --point-model seed).
//
// Why. A tile holds a pixel's response to light from infinity. Inside a closed room the roof
// blocks every such light, so the seed's point relight (the tile at L = S − P, times the
// falloff) comes out black. This model relights a point light at S from what the bake stores
// about each pixel — its surface point P, shadow-ray origin o (P offset along N_g), shading and
// geometric normals N, N_g, view direction V and glTF BRDF parameters (shading.hpp) — and, when
// the bake has bounces, its global-illumination operators (indirect_operator.hpp):
//
//   direct(p)   = π f_r(L, V) (N·L) · colour · scale_toward(S − o, |S − o|) · vis(p)
//                 L = (S − o)/|S − o|; 0 unless N·L > 0 and N_g·L > 0         (as pano-bake)
//   indirect(p) = the operator applied to B₀(x) = ρ(x) · colour · mean over the cell's light
//                 samples of scale_toward · (N·L) · vis                       (as pano-bake)
//
// Visibility (vis) comes from a shadow cube map around S rasterised at every relight from the
// panorama's own surface, no scene geometry: each 2x2 block of neighbouring hit pixels is a
// quad, a neighbour on another surface (ShadowOptions::continuity) replaced by its eye ray at
// the pixel's own distance so that surfaces reach their silhouettes; the four quads of a 2x2
// pixel block (x, y even) joined on all sides are one patch of 3x3 points whose id is its
// middle pixel (2.9x fewer occluders on the attic: a record's cost bounds the cube, not its
// texels'); on every cube face one of an occluder's corners projects to, its conservative
// bounding box stores the smallest corner distance to S and its id pixel (x, y). A pixel is lit
// when the nearest quad in its texel is in its own ±2-pixel neighbourhood (an ID shadow map: no
// self-shadowing bias), or lies in the pixel's tangent plane (within 2% of their distance plus 2
// footprints f = |P − E|·2π/W: a plane does not shadow itself), or is no nearer than the pixel's
// own distance d less 1e-3·d + 2f (the other side of a concave corner); a cache sample is lit when
// it is within 0.5·cell + 1e-3·d of the nearest quad. Cube faces: +X, −X, +Y, −Y, +Z, −Z by the
// major axis of S → X (ties x, y, z), face coordinates the two other axes in x, y, z order over the
// major one; texel (i, j) of a face of size R covers [2i/R − 1, 2(i + 1)/R − 1). Occluders the eye
// does not see: with bounces, the bake's cache light samples hidden from the eye (about 2 per cell
// side) are drawn too, as boxes of half-size 0.2 cells (so those shadows are blurred to the cache's
// resolution, and their boxes are tested with that much slack); without bounces only surfaces the
// eye sees cast shadows. Same bytes at any thread count: occluders are drawn in the order of their
// ids, each face by one thread.
//
// On disk: pointlight.bin (bake/pointlight_file.hpp).
#pragma once
#include <nlohmann/json.hpp>

#include <glm/vec3.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "panorelight/bake/pointlight_file.hpp"
#include "panorelight/math/lights.hpp"
#include "panorelight/relight/point_model.hpp"
#include "panorelight/relight/relight.hpp"

namespace pano {

class ProxyShadows;

// The point-light model for a model folder: `point_model` Auto (dir/pointlight.bin when it
// exists and `point_lights`), Nearfield (required: Error IO when missing) or Seed (none).
// A file from another bake or of another size is Error BadInput naming it.
std::optional<PointLightMaps> load_point_model(const std::string& dir, PointModel point_model,
                                               bool point_lights, const std::string& bake_hash,
                                               int width, int height);

struct ShadowOptions {
  int face = 512;  // cube face size R
  // Two neighbouring pixels join into a quad when each lies within continuity·|P_q − P_p| plus
  // 1.5 pixel footprints (|P − E|·2π/W) of the other's tangent plane (N_g): one surface, not
  // an object in front of a wall (whose "skin" would cast a false wedge of shadow).
  float continuity = 0.25f;
  // A directional light's orthographic shadow map: size x size texels over the occluders'
  // extent across the light, hidden samples drawn as boxes of half-size ortho_hidden cells
  // (a sun must be stopped by a whole roof: larger than a point light's 0.2, which leaves gaps
  // between samples). Attic, 7 held-out suns, mean sRGB PSNR: 0.2 22.7 dB, 0.3 23.9, 0.45
  // 24.2, 0.7 23.7.
  int ortho = 1024;
  double ortho_hidden = 0.45;
  // 8 at a time in AVX2 (cube_face.hpp), the scalar code's operations in the same order: a
  // point light's pixels projected into its cube, and a plain point light's (inverse square,
  // no range, no cone) pixels' and cache samples' distance, direction, falloff, facing and
  // texel. false: one at a time, the reference the tests hold the 8-wide passes to, bit for bit.
  bool simd = true;
};

// Where a relight's time went (seconds), for pano-bench.
struct PointLightTimes {
  double cube = 0;      // the shadow cube map: occluder footprints, then texels
  double indirect = 0;  // cache visibility, B₀ and the operator up to the samples
  double pixels = 0;    // direct shading and the interpolation of the indirect light
};

class PointLightRelighter {
 public:
  PointLightRelighter(PointLightMaps maps, ShadowOptions opt = {});
  // Adds the light's direct and indirect value at every pixel (emissive excluded). Point and
  // spot lights as above; a directional light (pano-relight --directional-model nearfield,
  // experimental) the same way with an orthographic shadow map instead of the cube: texels over
  // the occluders' extent across L, distance from the plane through the occluder nearest the
  // light, an occluder facing away from the light (N_g·L < 0) tested without the tangent-plane
  // and neighbourhood slack; direct = π f_r (N·L) · colour · intensity.
  // direct = false: the indirect light only (a traced model's point lights: relight/model.hpp
  // add_direct_traced gives their direct light).
  void add(const Light& light, RelightAccum& acc, PointLightTimes* times = nullptr,
           bool direct = true) const;
  // The indirect light only, with the cache samples' visibility traced against an occluder
  // proxy (a traced model's: relight/proxy_shadows.hpp) instead of the shadow map: the rays the
  // bake's gather traces (gi.hpp IndirectLight::gather: from each listed sample's origin toward
  // the light, tnear 0, tfar |S − x|·(1 − 1e-4) or ∞, samples facing the light by N and N_g), so
  // occluders the eye does not see shadow the bounces' sources too. Any light type; nothing
  // without bounces.
  void add_indirect(const Light& light, const ProxyShadows& proxy, RelightAccum& acc) const;
  const PointLightMaps& maps() const { return m_; }
  const ShadowOptions& options() const { return opt_; }
  uint64_t memory_bytes() const;
  nlohmann::ordered_json describe() const;

  // Shadow-cube texel ids: a quad's pixel index, or kSampleBit | a hidden cache sample's index;
  // kNoOccluder where nothing covers the texel.
  static constexpr uint32_t kNoOccluder = UINT32_MAX;
  static constexpr uint32_t kSampleBit = 0x80000000u;
  // The light-independent occluder geometry (world space), built once per relighter.
  struct Occluders {
    // Panorama quads and 3x3-point patches (build_quads), in the order of their 2x2 pixel
    // blocks: occluder q's corners are [first[q], first[q + 1]) (1 to 4 for a quad, 9 for a
    // patch), its id pixel[q] (a quad's pixel, a patch's middle pixel).
    std::vector<glm::vec3> corner;
    std::vector<uint32_t> first;
    std::vector<uint32_t> pixel;
    // Per corner: its point, the pixel whose point it is (< the pixel count P) or P + i for
    // extra[i], an eye ray's (a neighbour on another surface).
    std::vector<uint32_t> corner_px;
    std::vector<glm::vec3> extra;
    size_t corners(size_t q) const { return first[q + 1] - first[q]; }
    // Hidden cache samples (PointLightMaps::ls_hidden) in sample order: centre and index.
    std::vector<glm::vec3> hidden;
    std::vector<uint32_t> hidden_id;
  };
  const Occluders& occluders() const { return *occ_; }
  // Hidden samples' box half-size (metres; 0: none).
  float hidden_radius() const { return hidden_r_; }

  struct Cube;     // the shadow cube map of one light (nearfield_cube.hpp)
  struct Samples;  // the listed cache light samples as lanes (pointlight.cpp)
  struct Pixels;   // the pixels' BRDF inputs in 8-pixel blocks (pointlight.cpp)

 private:
  PointLightMaps m_;
  ShadowOptions opt_;
  std::shared_ptr<const Occluders> occ_;
  std::shared_ptr<const Samples> samples_;
  std::shared_ptr<const Pixels> pixels_;
  float hidden_r_ = 0;  // hidden samples' box half-size (0: none)
};

}  // namespace pano
