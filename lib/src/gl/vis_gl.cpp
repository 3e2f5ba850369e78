// The GL relighter's vis path: the direct light (gl/vis_gl.hpp).
#include "panorelight/gl/vis_gl.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <numbers>

#include "panorelight/core/error.hpp"
#include "panorelight/fit/cpca.hpp"
#include "panorelight/gl/brdf_glsl.hpp"
#include "panorelight/gl/context.hpp"
#include "panorelight/gl/glsl_version.hpp"
#include "panorelight/gl/glutil.hpp"
#include "panorelight/gl/grid_glsl.hpp"
#include "panorelight/gl/light_glsl.hpp"
#include "panorelight/gl/visibility_glsl.hpp"
#include "panorelight/math/grid_interp.hpp"

namespace pano::gl {

namespace {

// The pass's own resources; the visibility bits and the grid directions are vis_grid_glsl()'s.
const char* kVisFs = R"(
layout(binding = 0) uniform sampler2DArray uSurf;
layout(binding = 2) uniform sampler2D uPoints;
layout(std430, binding = 1) readonly buffer Env { float uE[]; };
uniform int uMode;  // 0 directional, 1 point, 2 environment
uniform uvec4 uTapI;  // directional: the taps (GridInterpolator on the CPU)
uniform vec4 uTapW;
uniform vec3 uL;
uniform vec3 uLC;  // directional: colour · intensity
out vec4 oColor;

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec4 s0 = texelFetch(uSurf, ivec3(p, 0), 0);
  oColor = vec4(0.0);
  if (!(s0.w > 0.5)) return;  // a miss pixel: no direct light
  vec4 s1 = texelFetch(uSurf, ivec3(p, 1), 0), s2 = texelFetch(uSurf, ivec3(p, 2), 0);
  vec4 s3 = texelFetch(uSurf, ivec3(p, 3), 0), s4 = texelFetch(uSurf, ivec3(p, 4), 0);
  vec3 n = s0.xyz, ng = s1.xyz, v = s2.xyz;
  vec3 rgb = vec3(0.0);
  if (uMode == 2) {
    for (int i = 0; i < LAYERS; ++i) {
      uvec4 q = texelFetch(uBits, ivec3(p, i), 0);
      for (int c = 0; c < 4; ++c) {
        uint m = q[c];
        while (m != 0u) {
          uint l = uint(i * 128 + c * 32 + findLSB(m));
          rgb += brdf_cos_of(s3.rgb, s4.rgb, s1.w, s2.w, s3.w, n, v, uDir[l].xyz) *
                 vec3(uE[3u * l], uE[3u * l + 1u], uE[3u * l + 2u]);
          m &= m - 1u;
        }
      }
    }
  } else if (uMode == 0) {
    float vis = grid_visibility(p, n, ng, uL, uTapI, uTapW);
    if (vis > 0.0) rgb = (brdf_cos_of(s3.rgb, s4.rgb, s1.w, s2.w, s3.w, n, v, uL) * vis) * uLC;
  } else if (RING) {
    vec4 P = texelFetch(uPoints, p, 0);
    vec3 u;
    float r, sc;
    if (P.w > 0.5 && point_light_at(P.xyz, 1e-6, u, r, sc) && sc != 0.0) {
      uvec4 ti;
      vec4 tw;
      ring_taps(u, HEMI, NPHI, NTHETA, ti, tw);
      float vis = grid_visibility(p, n, ng, u, ti, tw);
      if (vis > 0.0)
        rgb = brdf_cos_of(s3.rgb, s4.rgb, s1.w, s2.w, s3.w, n, v, u) * vis * uColor * sc;
    }
  }
  oColor = vec4(rgb, 0.0);
}
)";

}  // namespace

Name upload_surface(const DirectVisibility& d, uint64_t& bytes) {
  const int W = d.width, H = d.height;
  const size_t P = d.count();
  Name t;
  std::vector<float> layer(P * 4);
  t = make_texture(GL_TEXTURE_2D_ARRAY);
  glTextureStorage3D(t.id(), 1, GL_RGBA32F, W, H, 5);
  for (int i = 0; i < 5; ++i) {
    for (size_t p = 0; p < P; ++p) {
      const BrdfParams& b = d.brdf[p];
      glm::vec3 a;
      float w = 0;
      switch (i) {
        case 0:
          a = d.n[p], w = d.hit[p] ? 1.0f : 0.0f;
          break;
        case 1:
          a = d.ng[p], w = b.specular;
          break;
        case 2:
          a = d.v[p], w = b.metallic;
          break;
        case 3:
          a = b.base_color, w = b.alpha2;
          break;
        default:
          a = b.f0;
          break;
      }
      float* r = &layer[p * 4];
      r[0] = a.x, r[1] = a.y, r[2] = a.z, r[3] = w;
    }
    glTextureSubImage3D(t.id(), 0, 0, 0, i, W, H, 1, GL_RGBA, GL_FLOAT, layer.data());
  }
  bytes += P * 5 * 16;
  glTextureParameteri(t.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(t.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  return t;
}

struct VisPass::Impl {
  std::string source;
  LightGrid grid;
  std::unique_ptr<GridInterpolator> interp;
  bool ring = false;
  size_t N = 0;
  uint64_t bytes = 0;
  Name surf, bits, dirs, env, prog;

  GLint loc(const char* name) const { return glGetUniformLocation(prog.id(), name); }
  // Draws the pass (its uniforms set) added onto the bound framebuffer.
  void add_frame(GLuint points) const {
    glEnable(GL_BLEND);
    glBlendEquation(GL_FUNC_ADD);
    glBlendFunc(GL_ONE, GL_ONE);
    glUseProgram(prog.id());
    glBindTextureUnit(0, surf.id());
    glBindTextureUnit(1, bits.id());
    glBindTextureUnit(2, points);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, dirs.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, env.id());
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glDisable(GL_BLEND);
  }
};

VisPass::VisPass(const DirectVisibility& d, const std::string& source)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.source = source;
  s.grid = d.grid;
  s.interp = std::make_unique<GridInterpolator>(d.grid);
  s.ring = s.interp->bilinear();
  s.N = d.grid.size();
  const int W = d.width, H = d.height;
  const size_t P = d.count(), B = d.bytes_per_pixel;
  if (W < 1 || H < 1 || s.N < 1 || B != (s.N + 7) / 8 || d.bits.size() != P * B ||
      d.hit.size() != P || d.n.size() != P || d.ng.size() != P || d.v.size() != P ||
      d.brdf.size() != P)
    throw_input(source, "inconsistent vis model ({}x{}, {} grid lights)", W, H, s.N);
  const size_t words = (B + 3) / 4, layers = (words + 3) / 4;
  GLint max_layers = 0;
  glGetIntegerv(GL_MAX_ARRAY_TEXTURE_LAYERS, &max_layers);
  if (layers > size_t(max_layers))
    throw_input(source,
                "{} grid lights need {} RGBA32UI texture layers of visibility; this GL "
                "allows {}",
                s.N, layers, max_layers);
  s.surf = upload_surface(d, s.bytes);
  // Visibility bits: 4 little-endian words per texel.
  {
    std::vector<uint32_t> layer(P * 4);
    s.bits = make_texture(GL_TEXTURE_2D_ARRAY);
    glTextureStorage3D(s.bits.id(), 1, GL_RGBA32UI, W, H, GLsizei(layers));
    for (size_t i = 0; i < layers; ++i) {
      std::fill(layer.begin(), layer.end(), 0u);
      for (size_t p = 0; p < P; ++p) {
        const uint8_t* row = &d.bits[p * B];
        for (size_t c = 0; c < 4; ++c) {
          const size_t w = i * 4 + c;
          uint32_t v = 0;
          for (size_t k = 0; k < 4 && w * 4 + k < B; ++k) v |= uint32_t(row[w * 4 + k]) << (8 * k);
          layer[p * 4 + c] = v;
        }
      }
      glTextureSubImage3D(s.bits.id(), 0, 0, 0, GLint(i), W, H, 1, GL_RGBA_INTEGER, GL_UNSIGNED_INT,
                          layer.data());
    }
    s.bytes += P * layers * 16;
  }
  for (const Name* n : {&s.surf, &s.bits}) {
    glTextureParameteri(n->id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(n->id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  }
  {
    std::vector<float> dirs(s.N * 4, 0.0f);
    for (size_t l = 0; l < s.N; ++l) {
      const glm::vec3 t(d.grid.dirs[l]);  // the CPU's float directions
      dirs[l * 4] = t.x, dirs[l * 4 + 1] = t.y, dirs[l * 4 + 2] = t.z;
    }
    s.dirs = make_buffer(dirs.size() * sizeof(float), dirs.data());
    s.env = make_buffer(s.N * 3 * sizeof(float));
    s.bytes += s.N * 28;
  }
  check_gl("vis upload");
  const std::string fs = glsl_header(GlslVersion::Gl450Core) +
                         fmt::format(
                             "const int NPHI = {};\nconst int NTHETA = {};\nconst bool HEMI = {};\n"
                             "const bool RING = {};\nconst int LAYERS = {};\n",
                             std::max(1, d.grid.n_phi), std::max(1, d.grid.n_theta),
                             d.grid.kind == GridKind::HemiLatLong ? "true" : "false",
                             s.ring ? "true" : "false", layers) +
                         light_glsl() + grid_glsl() + brdf_glsl() + vis_grid_glsl() + kVisFs;
  s.prog = make_program(fullscreen_vs(), fs, "vis relight");
}

VisPass::~VisPass() = default;

size_t VisPass::lights() const {
  return impl_->N;
}
uint64_t VisPass::texture_bytes() const {
  return impl_->bytes;
}
std::string VisPass::grid() const {
  return impl_->grid.spec();
}

void VisPass::draw(const Light& light, GLuint points) {
  Impl& s = *impl_;
  const GLuint prog = s.prog.id();
  set_light_uniforms(prog, light);
  if (light.type == LightType::Directional) {
    const GridTaps tp = s.interp->taps(light.direction);
    glProgramUniform1i(prog, s.loc("uMode"), 0);
    glProgramUniform4ui(prog, s.loc("uTapI"), tp.index[0], tp.index[1], tp.index[2], tp.index[3]);
    glProgramUniform4f(prog, s.loc("uTapW"), tp.weight[0], tp.weight[1], tp.weight[2],
                       tp.weight[3]);
    const glm::vec3 L(light.direction);
    glProgramUniform3f(prog, s.loc("uL"), L.x, L.y, L.z);
    // As vis_relight.cpp: colour·intensity in double, then float.
    const glm::vec3 col(light.color * light.intensity);
    glProgramUniform3f(prog, s.loc("uLC"), col.x, col.y, col.z);
  } else {
    if (!s.ring)
      throw_input(s.source,
                  "the GL relighter relights a vis model's point lights on lat-long visibility "
                  "grids only, not {} (pano-relight relights it)",
                  s.grid.spec());
    glProgramUniform1i(prog, s.loc("uMode"), 1);
  }
  s.add_frame(points);
}

std::vector<float> VisPass::environment_lights(const EnvImage& env, double intensity) const {
  const Impl& s = *impl_;
  const std::vector<double> e = env_grid_splat(s.grid, env);
  const double k = intensity / std::numbers::pi;
  std::vector<float> el(s.N * 3);
  for (size_t i = 0; i < el.size(); ++i) el[i] = float(e[i] * k);
  return el;
}

void VisPass::draw_environment(const std::vector<float>& lights) {
  Impl& s = *impl_;
  if (lights.size() != s.N * 3)
    throw std::invalid_argument("VisPass::draw_environment: lights of another grid");
  const GLuint prog = s.prog.id();
  glProgramUniform1i(prog, s.loc("uMode"), 2);
  glNamedBufferSubData(s.env.id(), 0, GLsizeiptr(lights.size() * sizeof(float)), lights.data());
  s.add_frame(0);
}

}  // namespace pano::gl
