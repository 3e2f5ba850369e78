// panorelight — the GL relighter's traced path: the direct light of a traced model
// (direct_vis.hpp: the surface, depth, eye and diagonal; bake/occluders.hpp: the occluder proxy)
// with its visibility from shadow maps rasterised from the proxy, added (blending ONE, ONE)
// onto what the frame holds (the indirect model's frame or the near-field model's bounces, with
// the emissive). Per pixel p, as vis_relight.cpp add_traced does on the CPU with Embree:
//   P, o     the bake's surface point and shadow-ray origin (bake/ray_origin.hpp ray_start:
//            computed once on the CPU, uploaded as float)
//   light    directional: L, scale = intensity; point (and spot, rect): point_light_at(P)
//            (gl/light_glsl.hpp: direction, distance, the light's scale)
//   facing   n·L > 0, n_g·L > 0, scale > 0 (faces_light)
//   V        0 or 1 from the proxy's shadow map (gl/visibility_glsl.hpp proxy_shadow_glsl):
//              directional  an orthographic depth map (kSunMapSize², D32F) looking along −L,
//                           fitted per light: across L to the hit pixels' P (plus the normal
//                           offset's margin), along L from the farthest receiver to the
//                           proxy's nearest corner toward the light;
//              point        a cube of distances |x − S| (kCubeMapSize² per face, R32F + D32F
//                           depth test), OpenGL's face orientation (rect lights too);
//              spot         one perspective map of distances along its axis (kSpotMapSize²,
//                           the outer cone + kSpotMargin), when its outer angle is at most
//                           kMaxSpotMapAngle; a wider spot takes the cube;
//            alpha-masked proxy triangles are drawn per material, discarding where
//            alpha · mask(uv) < cutoff (the mask as an R32F texture with its wrap and filter)
//   direct   brdf_cos_of(p, L) · scale · colour · V  (gl/brdf_glsl.hpp)
// Where the map and the rays disagree is at shadow edges (a texel is kSunMapSize⁻¹ of the
// fitted extent) and on occluders thinner than a texel: pano-glview --verify counts those
// pixels (gl/verify.hpp traced_frame_check). Environments are not drawn (Error BadInput from
// the relighter): 512 splat lights + peaks would be 512 shadow maps a frame.
// Needs a current GL 4.5 core context.
#pragma once
#include <epoxy/gl.h>

#include <cstdint>
#include <memory>
#include <string>

#include "panorelight/bake/occluders.hpp"
#include "panorelight/fit/direct_vis.hpp"
#include "panorelight/gl/visibility_glsl.hpp"
#include "panorelight/math/lights.hpp"

namespace pano::gl {

inline constexpr int kSpotMapSize = 2048;        // a spot light's map, texels a side
inline constexpr double kSpotMargin = 0.035;     // radians past the outer cone (2°)
inline constexpr double kMaxSpotMapAngle = 1.2;  // radians: wider spots take the cube
// kSunMapSize, kCubeMapSize, kShadowNormalOffset, kShadowDepthBias: gl/visibility_glsl.hpp (the
// viewer's too).

// Whether `l`'s visibility comes from the spot map (else the cube, or the sun map).
bool uses_spot_map(const Light& l);

class TracedPass {
 public:
  // Uploads the surface, P and the origins, and the proxy's triangles and masks. Throws Error
  // BadInput on an inconsistent model (naming `source`), IO on GL failures.
  TracedPass(const DirectVisibility& d, const OccluderProxy& proxy, const std::string& source);
  ~TracedPass();
  TracedPass(const TracedPass&) = delete;
  TracedPass& operator=(const TracedPass&) = delete;

  // Renders `light`'s shadow map, then adds its direct light to framebuffer `target` (the
  // panorama's size). Leaves `target` bound with the panorama's viewport.
  void draw(const Light& light, GLuint target);
  // Renders the map of point or spot `light` (the cube, or the spot map) and sets program
  // `prog`'s proxy_shadow_glsl uniforms for it (uSpotMap, uSpotMat, uSpotTexel, uCubeTexel,
  // uNormalOffset, uDepthBias), the cube bound at texture unit `cube_unit`, the spot map at
  // `spot_unit`: the near-field bounces' cache samples read the map the direct light reads
  // (nearfield_gl.hpp draw). The next draw of the same light reuses it.
  void prepare_point_map(const Light& light, GLuint prog, GLuint cube_unit, GLuint spot_unit);
  uint64_t texture_bytes() const;  // every texture and buffer the pass holds
  size_t triangles() const;        // the proxy's opaque triangles
  size_t masked_triangles() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pano::gl
