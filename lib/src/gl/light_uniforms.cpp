// The light's uniforms of a GL program (gl/light_glsl.hpp set_light_uniforms).
#include <epoxy/gl.h>

#include "panorelight/gl/light_glsl.hpp"

namespace pano::gl {

void set_light_uniforms(unsigned int prog, const Light& light) {
  auto loc = [&](const char* name) { return glGetUniformLocation(prog, name); };
  glProgramUniform1i(prog, loc("uPoint"), light.type == LightType::Point ? 1 : 0);
  glProgramUniform3f(prog, loc("uColor"), float(light.color.x), float(light.color.y),
                     float(light.color.z));
  glProgramUniform1f(prog, loc("uIntensity"), float(light.intensity));
  glProgramUniform3f(prog, loc("uLightPos"), float(light.position.x), float(light.position.y),
                     float(light.position.z));
  glProgramUniform1i(prog, loc("uFalloff"), falloff_code(light.falloff));
  glProgramUniform1f(prog, loc("uRange"), float(light.range));
  glProgramUniform1i(prog, loc("uSpot"), light.spot ? 1 : 0);
  glProgramUniform3f(prog, loc("uSpotAxis"), float(light.cone.axis.x), float(light.cone.axis.y),
                     float(light.cone.axis.z));
  glProgramUniform1f(prog, loc("uSpotScale"), float(light.cone.angle_scale()));
  glProgramUniform1f(prog, loc("uSpotOffset"), float(light.cone.angle_offset()));
  glProgramUniform1i(prog, loc("uRect"), light.rect ? 1 : 0);
  glProgramUniform3f(prog, loc("uRectU"), float(light.rect_u.x), float(light.rect_u.y),
                     float(light.rect_u.z));
  glProgramUniform3f(prog, loc("uRectV"), float(light.rect_v.x), float(light.rect_v.y),
                     float(light.rect_v.z));
}

}  // namespace pano::gl
