// panorelight — the bake's BRDF (shading.hpp brdf_cos) in GLSL, shared by the GL passes that
// shade from stored surface parameters (the near-field point light, gl/nearfield_gl.hpp; the vis
// basis's direct light, gl/vis_gl.hpp). Version-neutral (GLSL 4.50 core and ES 3.00,
// gl/glsl_version.hpp).
//
// brdf_glsl() defines
//   vec3 brdf_cos_of(vec3 base, vec3 f0, float specular, float metallic, float a2,
//                    vec3 n, vec3 v, vec3 l)
// = π · f_r(l, v) · (n·l) of the glTF metallic-roughness BRDF with KHR_materials_specular, as
// brdf_cos computes it on the CPU, operation for operation (GLSL float; 0 when n·l ≤ 0), and the
// constant kPi.
#pragma once

namespace pano::gl {

const char* brdf_glsl();

}  // namespace pano::gl
