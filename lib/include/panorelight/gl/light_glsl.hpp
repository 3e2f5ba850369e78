// panorelight — the light in GLSL, shared by every GL relight pass (SH modern and seed, CPCA,
// vis, near-field): the light's uniforms, Light::scale_toward (lights.hpp) and the facing test.
// Version-neutral (GLSL 4.50 core and ES 3.00, gl/glsl_version.hpp).
//
// light_glsl() declares the uniforms set_light_uniforms sets (uPoint, uColor, uIntensity,
// uLightPos, uFalloff; uRange, uSpot, uSpotAxis, uSpotScale, uSpotOffset) and defines
//   float falloff(float d, int kind, vec3 L)
//       kind 0 inverse-square, 1 inverse, 2 none (falloff_code), times KHR_lights_punctual's
//       range window (uRange > 0) and spot cone (uSpot != 0); L is the unit vector toward the
//       light. Intensity is not included.
//   bool point_light_at(vec3 P, float min_dist, out vec3 l, out float dist, out float scale)
//       the point or spot light at receiver P: dist = |S − P|, l = (S − P)/dist and
//       scale = uIntensity · falloff(dist, uFalloff, l); false (l and scale unset) unless
//       dist > min_dist.
//   bool faces_light(vec3 n, vec3 ng, vec3 l)
//       the light reaches the surface's front: n·l > 0 and n_g·l > 0 (GLSL dot).
#pragma once
#include "panorelight/math/lights.hpp"

namespace pano::gl {

const char* light_glsl();
int falloff_code(Falloff f);

// Sets light_glsl()'s uniforms of `prog` (names a program lacks are ignored, as GL ignores
// location −1). In panorelight_gl (light_uniforms.cpp); `prog` a GLuint. The text functions above
// make no GL call and are in the core library, for the report's WebGL2 viewer too.
void set_light_uniforms(unsigned int prog, const Light& light);

}  // namespace pano::gl
