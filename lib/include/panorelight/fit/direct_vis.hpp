// panorelight — the vis basis: direct light from per-pixel visibility and the surface's BRDF,
// indirect light from a clustered-PCA model (issue 14: hard light on dense grids).
//
// Why. A pixel lit through an opening responds to a small window of light directions, and
// neighbouring pixels' windows are shifted copies: a low-rank model of the whole response
// (cpca.hpp) cannot hold that, while it holds the bounces, which are smooth in the light
// direction, well. So the direct light is not fitted at all; it is computed:
//
//   direct(p, L)   = brdf_cos(p, L) · colour · intensity · V(p, L)     (N·L > 0 and N_g·L > 0)
//   V(p, L)        = Σ_k w_k bit(p, l_k) / Σ_k w_k  over the visibility grid's interpolation
//                    taps l_k (grid_interp.hpp: the floor's rule) that the surface faces
//                    (N·L_k > 0 and N_g·L_k > 0; none: V = 0), bit(p, l) = 1 when pixel p is
//                    lit by grid light l in the bake (Baker::lit_range: the bake's own test).
//                    A tap the surface faces away from was dark whatever the occluders: near
//                    the horizon it would darken an unshadowed pixel (on the attic's 7 suns no
//                    lit pixel has such a tap: the same bytes either way)
//   indirect(p, L) = the cpca model of the bake's bounces only (Baker RenderPart::Indirect),
//                    fitted on its own, coarser grid (--indirect-grid, default latlong:16x32)
//
// with brdf_cos the bake's BRDF (shading.hpp) of the pixel's stored parameters, normals and view
// direction. At a grid light direct(p, L) is the bake's direct value; between them V blends the
// four nearest grid lights' visibility as the floor blends their values, but the BRDF and the
// cosine are exact. Measured before building it (attic, 256x64, latlong:64x128, 2 bounces, 7
// held-out suns; README "The vis basis"): the direct floor plus the bounces on 16x32 is 0.18 dB
// below the total's floor.
//
// Relights: directional (above); point lights at S: L = (S − P)/|S − P| per pixel, V at L (the
// visibility of light from infinity: right outside, wrong inside rooms, where pano-relight's
// default near-field model takes point lights, pointlight.hpp); environment E: (1/π) Σ_l e_l ·
// brdf_cos(p, L_l) · bit(p, l) with e_l the environment splatted onto the grid lights by the
// same taps (cpca.hpp's rule), plus the indirect model's environment.
//
// Files: direct.bin (blob.hpp, magic "PANOVS01"): per pixel hit, n, ng (float 3-vectors, or in a
// u8 pack n.oct16, ng.oct16: octahedral, 16 bits a coordinate, x in the low half), the BRDF
// parameters (brdf.*; in a u8 pack brdf.base_color.srgb8, 3 sRGB-encoded bytes a pixel, for the
// float base colour), and bits (u8, ⌈N/8⌉ bytes per pixel, pixel-major: light l of pixel p is
// bit l mod 8 of byte p·⌈N/8⌉ + l/8); meta: bake_hash, width, height, mapping, orientation,
// grid (spec). The view direction is not stored: v = −(float) pixel_direction(x, y), as the
// bake computes it. A u16 or half pack holds the fit's float arrays.
// The traced basis (pano-fit BAKE --basis traced) keeps the same surface and no visibility: its
// relighters trace each pixel's shadow ray against the occluder proxy (bake/occluders.hpp,
// relight/proxy_shadows.hpp) from the bake's own origin (bake/ray_origin.hpp). Its direct.bin has
// no grid ("grid": null) and no bits; instead "depth" (f32 per pixel: the eye ray's distance t,
// +inf on a miss; kept float in every pack: positions are not quantised) and meta eye (double
// x, y, z) and diagonal (the scene bounds', the bake's offset scale), from which P and the
// origin are the bake's to the bit. Its folders carry occluders.bin, counted in its bytes.
// A fit folder (pano-fit BAKE --basis vis): fit.json (basis "vis", the indirect model's
// clusters and terms, grid = the visibility grid, indirect = "indirect"), direct.bin, and
// indirect/ — a complete cpca fit folder. A pack (pano-pack FIT --format F): pack.json (basis
// "vis"), direct.bin (lossless), and indirect/ — the cpca pack of that format; its bytes on
// disk are direct.bin's and every file of indirect/'s model.
#pragma once
#include <glm/vec3.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "panorelight/bake/shading.hpp"
#include "panorelight/fit/cpca.hpp"
#include "panorelight/fit/fit_info.hpp"
#include "panorelight/math/lightgrid.hpp"
#include "panorelight/math/panorama.hpp"

namespace pano {

class Baker;
class Progress;

inline constexpr const char* kDirectVisFile = "direct.bin";
inline constexpr const char* kVisIndirectDir = "indirect";

struct DirectVisibility {
  int width = 0, height = 0;
  std::string bake_hash;
  PanoramaSpec pano;           // the bake's (v is derived from it)
  LightGrid grid;              // the visibility grid (the bake's)
  size_t bytes_per_pixel = 0;  // ⌈N/8⌉
  std::vector<uint8_t> hit;    // 1 hit, 0 miss
  std::vector<glm::vec3> n, ng, v;
  std::vector<BrdfParams> brdf;
  std::vector<uint8_t> bits;
  // The traced basis: no grid, no bits; the pixels' eye-ray distance, the eye and the scene's
  // diagonal (ray_origin.hpp) instead.
  bool traced = false;
  std::vector<float> depth;  // t per pixel (+inf on a miss)
  glm::dvec3 eye{0};
  float diagonal = 0;
  size_t count() const { return size_t(width) * size_t(height); }
  bool lit(size_t p, size_t l) const { return (bits[p * bytes_per_pixel + l / 8] >> (l % 8)) & 1u; }
};

// Traces every pixel's visibility of every light of `grid` (the bake's lit test) and takes the
// surface from the baker's primary pass. Same bytes at any thread count.
DirectVisibility trace_direct_visibility(const Baker& baker, const LightGrid& grid,
                                         const std::string& bake_hash, Progress* bar);
// The traced basis's direct part: the surface of the baker's primary pass and its depth, eye and
// diagonal; no grid, no bits.
DirectVisibility direct_surface(const Baker& baker, const std::string& bake_hash);
// Writes direct.bin atomically (quantised: normals oct16, base colour sRGB8); returns the bytes
// written.
uint64_t write_direct_visibility(const std::string& path, const DirectVisibility& d,
                                 const std::string& tool, bool quantised = false);
// Throws Error IO (missing) or BadInput naming the file (magic, sizes, grid, values).
DirectVisibility read_direct_visibility(const std::string& path);

struct VisOptions {
  CpcaOptions indirect;  // the indirect model (its defaults: 256 clusters x 2 terms)
  std::string indirect_grid = "latlong:16x32";
  // The grid whose visibility is traced ("" = the bake's). The fit replays the bake and traces
  // its own rays, so it may be denser than the bake's grid: the direct light is then finer than
  // that grid's floor (attic 1024x256, baked on latlong:16x32 with its floor of 29.9 dB:
  // visibility on latlong:32x64 31.6 dB, on latlong:64x128 34.7 dB).
  std::string vis_grid;
  // The traced basis: no visibility traced by the fit; the bake's occluders.bin carried instead.
  bool traced = false;
  VisOptions() {
    indirect.clusters = 256;
    indirect.terms = 2;
  }
};

// pano-fit BAKE --basis vis|traced: the bake replayed (bake_replay.hpp), its bounces fitted by the
// streamed cpca fit on opt.indirect_grid into out_dir/indirect, the visibility of opt.vis_grid
// (default the bake's grid) traced into out_dir/direct.bin (traced: the surface only, and the
// bake's occluders.bin checked and copied), fit.json last. Throws Error.
FitInfo fit_vis(const std::string& bake_dir, const std::string& out_dir, const VisOptions& opt,
                const std::string& tool, Progress* bar);

}  // namespace pano
