// panorelight — the light's parameters in GLSL, shared by every GL relight path (SH modern and
// seed, CPCA): Light::scale_toward (lights.hpp) as a GLSL function and the uniforms it reads.
//
// falloff_glsl() defines `float falloff(float d, int kind, vec3 L)`: kind 0 inverse-square,
// 1 inverse, 2 none (falloff_code), times KHR_lights_punctual's range window (uRange > 0) and
// spot cone (uSpot != 0); L is the unit vector toward the light. Intensity is not included.
#pragma once
#include <epoxy/gl.h>

#include "panorelight/math/lights.hpp"

namespace pano::gl {

const char* falloff_glsl();
int falloff_code(Falloff f);

// Sets uPoint, uColor, uIntensity, uLightPos, uFalloff and falloff_glsl()'s uniforms of
// `prog` (names a program lacks are ignored, as GL ignores location −1).
void set_light_uniforms(GLuint prog, const Light& light);

}  // namespace pano::gl
