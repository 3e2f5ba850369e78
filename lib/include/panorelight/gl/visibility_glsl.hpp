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
#pragma once
#include <string>

namespace pano::gl {

const char* grid_visibility_glsl();
std::string vis_grid_glsl();
const char* shadow_cube_glsl();
const char* shadow_test_glsl();

}  // namespace pano::gl
