// panorelight — the GL relighter's vis path: the direct light of a vis model (direct_vis.hpp)
// in one pass over a full-screen triangle, added (blending ONE, ONE) onto what the frame holds:
// the indirect model's frame (gl/cpca_gl.hpp, with the emissive) or the emissive alone. Per
// pixel p, exactly as vis_relight.cpp does on the CPU:
//   directional from L:  brdf_cos(p, L) · V(p, L) · colour · intensity
//   point at S:          L = (S − P)/|S − P| per pixel (from the intersection map), the same
//                        times colour · scale_toward(L) (the light from infinity: the seed's
//                        point model; the near-field pass takes point lights when the folder has
//                        one)
//   environment:         Σ_l e_l · brdf_cos(p, L_l) · bit(p, l) over the pixel's lit grid lights,
//                        in ascending l, e_l = the environment splatted onto the grid lights
//                        times intensity/π (environment_lights: the CPU's values)
// with V the facing taps' weighted mean of the lit bits (direct_vis.hpp; gl/visibility_glsl.hpp
// grid_visibility), brdf_cos the bake's BRDF (gl/brdf_glsl.hpp) and the light's falloff
// gl/light_glsl.hpp's point_light_at. Directional taps: GridInterpolator on the CPU (any grid),
// as uniforms. Point taps: per pixel, gl/grid_glsl.hpp's ring_taps (lat-long and hemi-lat-long
// grids only: a point grid's per-pixel triangle search has no GL version, so point lights on a
// fibonacci or gauss visibility grid throw Error BadInput naming the model; pano-relight
// relights them).
//
// Textures (uploaded once; every value is the CPU model's float, so the pass agrees with the CPU
// to float rounding):
//   surface   GL_TEXTURE_2D_ARRAY RGBA32F, 5 layers: (n, hit), (n_g, specular), (v, metallic),
//             (base colour, α²), (f0, 0).
//   bits      GL_TEXTURE_2D_ARRAY RGBA32UI, layer i = the pixel's 32-bit words 4i .. 4i+3 (word w
//             = bytes 4w .. 4w+3 of its ⌈N/8⌉-byte row, little-endian, zero-padded): light l is
//             bit l mod 32 of channel (l/32) mod 4 of layer l/128. A texture, not a storage
//             buffer: latlong:64x128 at 1024x256 is 268 MB, over llvmpipe's 128 MB block limit.
//   lights    storage buffers: the grid directions (vec4, w unused) and, per environment, e_l.
#pragma once
#include <epoxy/gl.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "panorelight/fit/direct_vis.hpp"
#include "panorelight/gl/glutil.hpp"
#include "panorelight/math/envmap.hpp"
#include "panorelight/math/lights.hpp"

namespace pano::gl {

// The surface texture above (5 RGBA32F layers, nearest), as the vis and traced passes read it
// (gl/traced_gl.hpp); adds its bytes to `bytes`.
Name upload_surface(const DirectVisibility& d, uint64_t& bytes);

class VisPass {
 public:
  // Uploads the direct part (throws Error BadInput when the bits need more texture layers than
  // this GL allows, IO on GL failures). `source` names the model in messages. Needs a current
  // GL 4.5 core context.
  VisPass(const DirectVisibility& d, const std::string& source);
  ~VisPass();
  VisPass(const VisPass&) = delete;
  VisPass& operator=(const VisPass&) = delete;

  // Adds the direct light of `light` to the bound framebuffer. `points`: the intersection map
  // texture (RGBA32F P.X P.Y P.Z A), needed for point lights.
  void draw(const Light& light, GLuint points);
  // Adds an environment's direct light from environment_lights' values.
  void draw_environment(const std::vector<float>& lights);
  // e_l (N·3 floats) for an environment, as vis_relight.cpp computes them.
  std::vector<float> environment_lights(const EnvImage& env, double intensity) const;
  size_t lights() const;           // N, the visibility grid's lights
  uint64_t texture_bytes() const;  // bytes of every texture and buffer the pass uploaded
  std::string grid() const;        // the visibility grid's spec

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pano::gl
