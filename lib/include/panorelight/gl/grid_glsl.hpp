// panorelight — grid_interp.hpp's lat-long ring rule in GLSL, shared by the passes that find a
// light direction on a lat-long grid per pixel (gl/cpca_gl.hpp's texture lookups, gl/vis_gl.hpp's
// point-light taps). Version-neutral (GLSL 4.50 core and ES 3.00, gl/glsl_version.hpp).
//
// grid_glsl() defines
//   vec2 ring_st(vec3 d, bool hemi)
//       for a unit d: s = φ/2π with φ = atan(y, x) ∈ (−π, π] (0 when x = y = 0, as atan2 gives
//       on the CPU; s < 0 is the same light as s + 1), t = θ/π (latlong) or θ'/π,
//       θ' = acos(2cosθ − 1) (hemi-latlong), evaluated as 2·atan(√(1−z), √z) with
//       1 − z = (x² + y²)/(1 + z), stable near the zenith; z < 0: t = 1.
//   void ring_taps(vec3 d, bool hemi, int nphi, int ntheta, out uvec4 idx, out vec4 w)
//       GridInterpolator's bilinear taps (grid_interp.hpp) of a unit d on an n_θ × n_φ ring
//       grid, in float: grid light indices j·n_φ + i and their weights (a weight of 0 leaves
//       its index unused).
#pragma once

namespace pano::gl {

const char* grid_glsl();

}  // namespace pano::gl
