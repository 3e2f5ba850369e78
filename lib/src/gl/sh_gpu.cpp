// The real SH basis evaluated on the GPU (gl/sh_glsl.hpp gpu_sh_eval).
#include "panorelight/gl/context.hpp"
#include "panorelight/gl/glsl_version.hpp"
#include "panorelight/gl/glutil.hpp"
#include "panorelight/gl/sh_glsl.hpp"

namespace pano::gl {

std::vector<float> gpu_sh_eval(const std::vector<glm::vec3>& dirs, int k) {
  const int n = int(dirs.size());
  if (n < 1) return {};
  std::string fs = glsl_header(GlslVersion::Gl450Core) + sh_glsl(k) + R"(
layout(binding = 0) uniform sampler2D uDirs;
out vec4 oColor;
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  float Y[SH_K];
  sh_eval(texelFetch(uDirs, ivec2(p.x, 0), 0).xyz, Y);
  oColor = vec4(Y[p.y], 0.0, 0.0, 1.0);
}
)";
  Name prog = make_program(fullscreen_vs(), fs, "SH evaluation");
  std::vector<float> rgb(size_t(n) * 3);
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) rgb[size_t(i) * 3 + c] = dirs[size_t(i)][c];
  Name tex = upload_rgb_float(n, 1, rgb.data());
  FloatTarget target;
  target.create(n, k);
  Name vao = make_vertex_array();
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, target.fbo.id());
  glViewport(0, 0, n, k);
  glDisable(GL_BLEND);
  glUseProgram(prog.id());
  glBindTextureUnit(0, tex.id());
  glBindVertexArray(vao.id());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
  check_gl("SH evaluation");
  Image img = target.read_rgb();
  std::vector<float> out(size_t(n) * k);
  for (int i = 0; i < k; ++i)
    for (int d = 0; d < n; ++d) out[size_t(d) * k + i] = img.px(d, i)[0];
  return out;
}

}  // namespace pano::gl
