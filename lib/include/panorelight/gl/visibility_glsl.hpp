// panorelight — the visibility sources in GLSL: what a GL pass multiplies BRDF × light by.
// GLSL 4.50 core (they read storage buffers and integer textures; gl/glsl_version.hpp), but for
// grid_visibility_glsl().
//
// grid_visibility_glsl(): version-neutral (also GLSL ES 3.00: the report's WebGL2 viewer), over
//   two functions the including pass defines first, `bool lit_bit(ivec2 p, uint l)` (pixel p is
//   lit by grid light l) and `vec3 grid_dir(uint l)` (the grid's unit direction l). Defines
//     float grid_visibility(ivec2 p, vec3 n, vec3 ng, vec3 L, uvec4 idx, vec4 w)
//         V(p, L): the facing taps' (w ≠ 0, n·t > 0, n_g·t > 0) weighted mean of the lit bits;
//         0 when n_g·L ≤ 0. The dots are written out, so the driver contracts them into fused
//         multiply-adds as the CPU's dot_x8 (math/lanes_x8.hpp) does.
// vis_grid_glsl(): the vis basis's sampled visibility (direct_vis.hpp), for gl/vis_gl.hpp:
//   GLSL 4.50 lit_bit and grid_dir, then grid_visibility_glsl(). Reads
//   `layout(binding = 1) usampler2DArray uBits` (light l of pixel p is bit l mod 32 of
//   channel (l/32) mod 4 of layer l/128) and `layout(std430, binding = 0) buffer Dirs
//   { vec4 uDir[]; }` (the grid's unit directions).
//
// shadow_cube_glsl(): the near-field shadow cube's addressing (cube_face.hpp's face_of,
//   face_uv, Cube::texel), for the pass that rasterises it and the tests that read it
//   (gl/nearfield_gl.hpp). Declares uR (face size), uBoxR (a hidden cache sample's box
//   half-size) and the record ids kNone, kSample (bit of a cache sample's id); defines
//     int face_of(vec3 d); bool face_uv(vec3 d, int f, out float u, out float v);
//     int tx(float w);  uint texel(vec3 d)
//
// shadow_test_glsl(): the shadow tests against that cube (shadow_test.hpp's entry_leaves_lit,
//   pixel_lit, point_lit); after shadow_cube_glsl(). Declares uW (panorama width), uEye and the
//   storage buffers at bindings 0-3: the cube's depth bits and record ids, the pixel records
//   (PS floats each: P at 0, N_g at 9) and the cache's light samples (LS floats each: origin at
//   0); the pass defines PS and LS. Defines
//     vec3 px3(uint p, int o); vec3 ls3(uint s, int o)
//     bool pixel_lit(uint p, vec3 S)                          panorama pixel p seen from S
//     bool point_lit(vec3 x, vec3 ng, float slack, vec3 S)    any point x with normal ng
//
// proxy_shadow_glsl(): the traced basis's visibility (gl/traced_gl.hpp): the occluder proxy
//   (bake/occluders.hpp) rasterised into shadow maps, read by depth comparison. Version-neutral
//   (the samplers are arguments, no bindings). Declares uSunMat (world → the sun map's
//   orthographic clip space), uSunTexel (its texel in metres), uSunDepth (metres per unit of
//   its [0, 1] depth), uCubeTexel (a cube face's texel at distance 1: 2 / face size),
//   uNormalOffset and uDepthBias (in texels of the map at the receiver); defines
//     bool sun_lit(sampler2D depth, vec3 o, vec3 ng)       directional: the sun map's depth
//     bool cube_lit(samplerCube dist, vec3 o, vec3 ng, vec3 S)  point at S: a cube of |x − S|
//     bool spot_lit(sampler2D dist, vec3 o, vec3 ng, vec3 S)    spot at S: one perspective map
//                  of |x − S| along its axis (uSpotMat, uSpotTexel: its centre texel at
//                  distance 1); outside the map (outside the cone): lit
//   with o the bake's shadow-ray origin (bake/ray_origin.hpp: P + 1e-4·t·N_g). The look-up
//   point is o moved uNormalOffset texels further along N_g (the origin's offset, scaled to
//   the map's texel: no acne on the receiver's own proxy surface, whose depth varies across a
//   texel) and the comparison allows uDepthBias texels; the nearest texel is read (no
//   filtering: the CPU's visibility is 0 or 1).
// proxy_caster_glsl(): the shadow pass's alpha test, version-neutral: uMasked, uHasMask,
//   uCutoff, uCasterFrom; bool caster_discards(sampler2D mask, vec3 uv_alpha) — true where the
//   proxy's masked triangle lets light through (alpha · mask(uv) < cutoff, as
//   OccluderProxy::lets_light_through; the mask sampled by GL with its wrap and filter).
#pragma once
#include <string>

namespace pano::gl {

// The traced basis's shadow maps, for every pass that renders them (gl/traced_gl.hpp and the
// report's WebGL2 viewer): the sun map's and the point light's cube's texels a side, and
// proxy_shadow_glsl's uNormalOffset and uDepthBias.
inline constexpr int kSunMapSize = 4096;   // the directional light's map, texels a side
inline constexpr int kCubeMapSize = 1024;  // a point light's cube, texels a face side
// The look-up point's offset along N_g and the depth comparison's allowance, in texels of the
// map at the receiver (see proxy_shadow_glsl). Chosen by the disagreeing pixels of the attic's
// and the courtyard's held-out lights (docs/DESIGN.md): 1.5 texels along N_g left 2.3x the
// edge pixels of 0.4 (the look-up steps out of contact shadows), none left acne.
inline constexpr float kShadowNormalOffset = 0.4f;
inline constexpr float kShadowDepthBias = 1.0f;

const char* grid_visibility_glsl();
std::string vis_grid_glsl();
const char* shadow_cube_glsl();
const char* shadow_test_glsl();
const char* proxy_shadow_glsl();
const char* proxy_caster_glsl();

}  // namespace pano::gl
