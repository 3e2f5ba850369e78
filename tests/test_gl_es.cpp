// The GLSL snippets a WebGL2 page needs (light, BRDF, grid interpolation, SH, the occluder
// proxy's shadow maps: gl/glsl_version.hpp, gl/visibility_glsl.hpp)
// compile as GLSL ES 3.00 on the driver's ES profile (an EGL context of EGL_OPENGL_ES_API 3.0;
// Mesa llvmpipe here), and as GLSL 4.50 core. Each snippet goes into a fragment shader whose
// main() calls what it defines, linked with the full-screen triangle (glutil.hpp). GL-4.5-only
// syntax is refused by the same compile, so a snippet that uses it fails these tests.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "panorelight/core/error.hpp"
#include "panorelight/gl/brdf_glsl.hpp"
#include "panorelight/gl/context.hpp"
#include "panorelight/gl/glsl_version.hpp"
#include "panorelight/gl/glutil.hpp"
#include "panorelight/gl/grid_glsl.hpp"
#include "panorelight/gl/light_glsl.hpp"
#include "panorelight/gl/sh_glsl.hpp"
#include "panorelight/gl/visibility_glsl.hpp"
#include "panorelight/math/sh.hpp"

using namespace pano;
using gl::GlslVersion;

namespace {

// A fragment shader of version `v`: `snippets`, then main() writing `colour` (a vec4
// expression that may use the uniforms uA, uB and uC).
std::string fragment_shader(GlslVersion v, const std::string& snippets, const std::string& body,
                            const std::string& colour) {
  return gl::glsl_header(v) + snippets + R"(
uniform vec3 uA;
uniform vec3 uB;
uniform vec3 uC;
out vec4 oColor;
void main() {
)" + body +
         "  oColor = " + colour + ";\n}\n";
}

// Empty when the program compiles and links in the current context, else the driver's log.
std::string compile_error(GlslVersion v, const std::string& fs) {
  try {
    gl::make_program(gl::fullscreen_vs(v), fs, "snippet test");
    return {};
  } catch (const Error& e) {
    std::string what = e.what();
    return what.empty() ? "(no log)" : what;
  }
}

struct Use {
  std::string name, snippets, body, colour;
};

// Each snippet with a main() that calls every function it defines.
std::vector<Use> snippet_uses() {
  std::vector<Use> u;
  u.push_back({"light", gl::light_glsl(),
               "  vec3 l;\n  float d, s;\n"
               "  bool lit = point_light_at(uA, 1e-6, l, d, s) && faces_light(uB, uC, l);\n",
               "vec4(lit ? l * s : vec3(falloff(d, uFalloff, l)), 1.0)"});
  u.push_back({"brdf", gl::brdf_glsl(), "",
               "vec4(brdf_cos_of(uA, uB, 0.5, 0.25, 0.04, normalize(uC), uB, uA), kPi)"});
  u.push_back({"grid", gl::grid_glsl(),
               "  uvec4 idx;\n  vec4 w;\n  ring_taps(normalize(uA), uA.x > 0.0, 32, 16, idx, w);\n",
               "vec4(ring_st(normalize(uB), true), w.x * float(idx.y), w.w)"});
  // grid_visibility over the pass's own lit_bit and grid_dir (here: stubs).
  u.push_back(
      {"grid visibility",
       "bool lit_bit(ivec2 p, uint l) { return ((uint(p.x) >> (l & 31u)) & 1u) != 0u; }\n"
       "vec3 grid_dir(uint l) { return l == 0u ? vec3(0.0, 0.0, 1.0) : vec3(0.0, 1.0, 0.0); }\n" +
           std::string(gl::grid_visibility_glsl()),
       "  float v = grid_visibility(ivec2(gl_FragCoord.xy), uA, uB, uC, uvec4(0u, 1u, 2u, "
       "3u), vec4(0.25));\n",
       "vec4(v, 0.0, 0.0, 1.0)"});
  // The traced basis's shadow maps (read, and the caster's alpha test) over the pass's samplers.
  u.push_back({"proxy shadow",
               "uniform highp sampler2D uSunT;\nuniform highp samplerCube uCubeT;\n" +
                   std::string(gl::proxy_shadow_glsl()),
               "  bool a = sun_lit(uSunT, uA, uB);\n  bool b = cube_lit(uCubeT, uA, uB, uC);\n"
               "  bool c = spot_lit(uSunT, uA, uB, uC);\n",
               "vec4(a ? 1.0 : 0.0, b ? 1.0 : 0.0, c ? 1.0 : 0.0, 1.0)"});
  u.push_back({"proxy caster",
               "uniform highp sampler2D uMaskT;\n" + std::string(gl::proxy_caster_glsl()),
               "  bool d = caster_discards(uMaskT, uA);\n", "vec4(d ? 1.0 : 0.0, uCasterFrom)"});
  for (int k = 1; k <= kMaxCoeffs; ++k) {
    const int L = int(std::lround(std::sqrt(double(k))));
    if (L * L != k) continue;
    u.push_back({"sh k = " + std::to_string(k), gl::sh_glsl(k),
                 "  float Y[SH_K];\n  sh_eval(uA, Y);\n", "vec4(Y[0], Y[SH_K - 1], 0.0, 1.0)"});
  }
  return u;
}

}  // namespace

TEST(GlEs, SnippetsCompileAsGlslEs300) {
  gl::HeadlessContext ctx(gl::ContextApi::Es30);
  ASSERT_FALSE(epoxy_is_desktop_gl()) << gl::gl_description();
  for (const Use& u : snippet_uses()) {
    const std::string err = compile_error(
        GlslVersion::Es300, fragment_shader(GlslVersion::Es300, u.snippets, u.body, u.colour));
    EXPECT_TRUE(err.empty()) << u.name << " (" << gl::gl_description() << "): " << err;
  }
}

TEST(GlEs, SnippetsCompileTogetherAsGlslEs300) {
  // One page's shader: light, BRDF, grid and SH in one program (no name clashes).
  gl::HeadlessContext ctx(gl::ContextApi::Es30);
  const std::string all =
      std::string(gl::light_glsl()) + gl::brdf_glsl() + gl::grid_glsl() + gl::sh_glsl(16);
  const std::string body =
      "  vec3 l;\n  float d, s;\n  float Y[SH_K];\n"
      "  if (!point_light_at(uA, 1e-6, l, d, s)) s = 0.0;\n  sh_eval(l, Y);\n";
  const std::string err = compile_error(
      GlslVersion::Es300,
      fragment_shader(GlslVersion::Es300, all, body,
                      "vec4(brdf_cos_of(uB, uC, 0.0, 0.0, 0.1, uB, uC, l) * s * Y[3], "
                      "ring_st(l, false).x)"));
  EXPECT_TRUE(err.empty()) << err;
}

TEST(GlEs, SnippetsCompileAsGlsl450) {
  gl::HeadlessContext ctx;
  for (const Use& u : snippet_uses()) {
    const std::string err =
        compile_error(GlslVersion::Gl450Core,
                      fragment_shader(GlslVersion::Gl450Core, u.snippets, u.body, u.colour));
    EXPECT_TRUE(err.empty()) << u.name << ": " << err;
  }
}

TEST(GlEs, RefusesGl450OnlySyntax) {
  // The ES compile is a real check: each of these is GLSL 4.50 (or ES 3.10+) only, and appended
  // to the light snippet it makes the ES compile fail, while GLSL 4.50 takes it.
  const char* gl_only[] = {
      "float sq(float a) { precise float b = a * a; return b; }\n",
      "layout(binding = 3) uniform sampler2D uTex;\n",
      "layout(std430, binding = 0) readonly buffer B { float b[]; };\n",
      "int lowest(uint m) { return findLSB(m); }\n",
      "double twice(double x) { return 2.0 * x; }\n",
  };
  // Whether `snippets` compile in a trivial fragment shader of version v (current context).
  auto compiles = [](GlslVersion v, const std::string& snippets) {
    return compile_error(v, fragment_shader(v, snippets, "", "vec4(uA, 1.0)")).empty();
  };
  {
    gl::HeadlessContext es(gl::ContextApi::Es30);
    for (const char* s : gl_only)
      EXPECT_FALSE(compiles(GlslVersion::Es300, std::string(gl::light_glsl()) + s)) << s;
    // The visibility sources read storage buffers: GLSL 4.50 only, as documented.
    EXPECT_FALSE(compiles(GlslVersion::Es300, gl::vis_grid_glsl()));
    EXPECT_FALSE(compiles(GlslVersion::Es300, gl::shadow_cube_glsl()));
  }
  gl::HeadlessContext core;
  for (const char* s : gl_only)
    EXPECT_TRUE(compiles(GlslVersion::Gl450Core, std::string(gl::light_glsl()) + s)) << s;
}
