// The OpenGL relighter, modern and seed paths (gl/relighter.hpp).
#include "panorelight/gl/relighter.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "panorelight/core/error.hpp"
#include "panorelight/fit/cpca.hpp"
#include "panorelight/gl/context.hpp"
#include "panorelight/gl/glsl_version.hpp"
#include "panorelight/gl/light_glsl.hpp"
#include "panorelight/gl/sh_glsl.hpp"
#include "panorelight/math/envmap.hpp"
#include "panorelight/math/sh.hpp"
#include "panorelight/relight/pointlight.hpp"

namespace pano::gl {

RenderPath parse_render_path(const std::string& s) {
  if (s == "seed") return RenderPath::Seed;
  if (s == "modern") return RenderPath::Modern;
  throw_usage("--path {}: must be 'seed' or 'modern'", s);
}

std::string render_path_name(RenderPath p) {
  return p == RenderPath::Seed ? "seed" : "modern";
}

namespace {

const char* kModernFs = R"(
layout(binding = 0) uniform sampler2DArray uMaps;
layout(binding = 1) uniform sampler2D uPoints;
layout(binding = 2) uniform sampler2D uEmissive;
uniform int uK;
uniform float uYdir[SH_K];   // Y_i(L0), directional
uniform int uEnv;            // 1: an environment's weights uWenv (E_i/π · intensity per channel)
uniform vec3 uWenv[SH_K];
out vec4 oColor;
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  float Y[SH_K];
  float s = uIntensity;
  Y = uYdir;  // directional; also finite filler for missed pixels (s = 0 there)
  if (uPoint != 0) {
    vec4 P = texelFetch(uPoints, p, 0);
    vec3 l;
    float d;
    if (P.w > 0.5 && point_light_at(P.xyz, 1e-6, l, d, s))
      sh_eval(l, Y);
    else
      s = 0.0;
  }
  vec3 sum = vec3(0.0);
  if (uEnv != 0) {
@ENVACCUM@    oColor = vec4(sum + texelFetch(uEmissive, p, 0).rgb, 1.0);
    return;
  }
@ACCUM@  oColor = vec4(sum * uColor * s + texelFetch(uEmissive, p, 0).rgb, 1.0);
}
)";

const char* kSeedFs = R"(
layout(binding = 0) uniform sampler2D uMap;     // RGB8 coefficient map, t = q/255
layout(binding = 1) uniform samplerCube uY;     // Y_i cube-map (R8 or R32F)
layout(binding = 2) uniform sampler2D uPoints;
uniform vec3 uScale;
uniform vec3 uBias;
uniform float uYScale;
uniform float uYBias;
uniform vec3 uDir;
out vec4 oColor;
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec3 C = uBias + uScale * texelFetch(uMap, p, 0).rgb;
  vec3 L = uDir;
  float s = uIntensity;
  if (uPoint != 0) {
    vec4 P = texelFetch(uPoints, p, 0);
    float d;
    if (!(P.w > 0.5 && point_light_at(P.xyz, 1e-6, L, d, s))) {
      oColor = vec4(0.0);
      return;
    }
  }
  float Y = uYBias + uYScale * texture(uY, L).r;
  oColor = vec4(C * Y * uColor * s, 0.0);
}
)";

const char* kEmissiveFs = R"(#version 450 core
layout(binding = 0) uniform sampler2D uEmissive;
out vec4 oColor;
void main() { oColor = vec4(texelFetch(uEmissive, ivec2(gl_FragCoord.xy), 0).rgb, 1.0); }
)";

[[noreturn]] void throw_traced_environment(const std::string& source) {
  throw_input(source,
              "a traced model's environments are not relit in GL: its peak lights and the "
              "latlong:16x32 splat would need 512+ shadow maps a frame (relight it with "
              "pano-relight)");
}

GLint loc(const Name& prog, const char* name) {
  return glGetUniformLocation(prog.id(), name);
}

}  // namespace

struct Relighter::Impl {
  int w = 0, h = 0, k = 0;
  FloatTarget target;
  Name vao, emissive, points;
  Name zero;                 // a black emissive: render_sum's lights after the first
  bool no_emissive = false;  // render_sum: the emissive is already in the sum
  FloatTarget sum;           // render_sum's accumulator (created on first use)
  GLuint em() const { return no_emissive ? zero.id() : emissive.id(); }
  bool modern = false, seed = false;
  // modern
  Name maps_array, modern_prog;
  // seed
  std::vector<Name> seed_maps, seed_cubes;
  std::vector<MapCode> map_codes, cube_codes;
  bool cubes_u8 = true;
  Name seed_prog, emissive_prog;
  // cpca
  std::unique_ptr<CpcaPass> cpca;
  std::unique_ptr<NearFieldPass> nearfield;
  const CpcaModel* cpca_model = nullptr;  // RelightInputs::cpca, for environment weights
  // vis
  std::unique_ptr<VisPass> vis;
  std::unique_ptr<TracedPass> traced;  // a traced model's direct light instead of `vis`
  std::string traced_source;
  std::unique_ptr<CpcaPass> vis_indirect;
  const CpcaModel* vis_indirect_model = nullptr;
};

Relighter::Relighter(const RelightInputs& in) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  if (int(bool(in.maps)) + int(bool(in.cpca)) + int(bool(in.vis)) != 1)
    throw_usage("Relighter: give one of SH maps, a CPCA model or a vis model");
  const ShMaps empty_maps;
  const ShMaps& maps = in.maps ? *in.maps : empty_maps;
  const std::string source = in.vis ? in.vis->source : in.cpca ? in.cpca->source : maps.source;
  if (in.vis) {
    m.w = in.vis->width();
    m.h = in.vis->height();
    m.k = in.vis->indirect ? in.vis->indirect->terms : 0;
    if (m.w < 1 || m.h < 1) throw_input(source, "bad vis model {}x{}", m.w, m.h);
  } else {
    m.w = in.cpca ? in.cpca->width : maps.width;
    m.h = in.cpca ? in.cpca->height : maps.height;
    m.k = in.cpca ? in.cpca->terms : maps.k;
    if (m.w < 1 || m.h < 1 || m.k < 1 || (!in.cpca && m.k > kMaxCoeffs))
      throw_input(source, "bad {} {}x{} k = {}", in.cpca ? "CPCA model" : "SH maps", m.w, m.h, m.k);
  }
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
  if (m.w > max_size || m.h > max_size)
    throw_input(source, "{}x{} exceeds the GL texture limit {}", m.w, m.h, max_size);
  const size_t np = size_t(m.w) * m.h;
  m.target.create(m.w, m.h);
  m.vao = make_vertex_array();
  std::vector<float> em(np * 3, 0.0f);
  const std::vector<float>& emissive = in.vis    ? in.vis->emissive
                                       : in.cpca ? in.cpca->emissive
                                                 : maps.emissive;
  if (emissive.size() == np * 3) em = emissive;
  m.emissive = upload_rgb_float(m.w, m.h, em.data());
  std::fill(em.begin(), em.end(), 0.0f);
  m.zero = upload_rgb_float(m.w, m.h, em.data());
  m.emissive_prog = make_program(fullscreen_vs(), kEmissiveFs, "emissive");
  if (in.points) {
    const Image& P = *in.points;
    if (P.width != m.w || P.height != m.h)
      throw_input("points.exr", "intersection map is {}x{}, the model {}x{}", P.width, P.height,
                  m.w, m.h);
    int ch[4] = {P.channel_index("P.X"), P.channel_index("P.Y"), P.channel_index("P.Z"),
                 P.channel_index("A")};
    for (int c : ch)
      if (c < 0) throw_input("points.exr", "intersection map needs channels P.X P.Y P.Z A");
    std::vector<float> rgba(np * 4);
    for (size_t p = 0; p < np; ++p)
      for (int c = 0; c < 4; ++c) rgba[p * 4 + c] = P.data[p * P.nch() + ch[c]];
    m.points = make_texture(GL_TEXTURE_2D);
    glTextureStorage2D(m.points.id(), 1, GL_RGBA32F, m.w, m.h);
    glTextureSubImage2D(m.points.id(), 0, 0, 0, m.w, m.h, GL_RGBA, GL_FLOAT, rgba.data());
    check_gl("points upload");
  }
  if (in.cpca) {
    m.cpca = std::make_unique<CpcaPass>(*in.cpca, in.cpca_options);
    m.cpca_model = in.cpca;
    m.modern = true;
  }
  if (in.vis) {
    if (in.vis->direct.traced) {
      if (!in.vis->proxy) throw_input(source, "a traced model without its occluder proxy");
      m.traced = std::make_unique<TracedPass>(in.vis->direct, *in.vis->proxy, source);
      m.traced_source = source;
    } else {
      m.vis = std::make_unique<VisPass>(in.vis->direct, source);
    }
    if (in.vis->indirect) {
      m.vis_indirect = std::make_unique<CpcaPass>(*in.vis->indirect, in.cpca_options);
      m.vis_indirect_model = &*in.vis->indirect;
    }
    m.modern = true;
  }
  if (in.maps && maps.coeffs.size() == np * m.k * 3) {
    m.maps_array = make_texture(GL_TEXTURE_2D_ARRAY);
    glTextureStorage3D(m.maps_array.id(), 1, GL_RGB32F, m.w, m.h, m.k);
    glTextureParameteri(m.maps_array.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(m.maps_array.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    std::vector<float> layer(np * 3);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    for (int i = 0; i < m.k; ++i) {
      for (size_t p = 0; p < np; ++p)
        for (int c = 0; c < 3; ++c) layer[p * 3 + c] = maps.coeffs[(p * m.k + i) * 3 + c];
      glTextureSubImage3D(m.maps_array.id(), 0, 0, 0, i, m.w, m.h, 1, GL_RGB, GL_FLOAT,
                          layer.data());
    }
    check_gl("SH map array upload");
    // The sum over coefficients, unrolled with constant indices (uK ≤ SH_K selects k_used).
    std::string accum;
    for (int i = 0; i < m.k; ++i)
      accum += fmt::format(
          "  if (uK > {0}) sum += texelFetch(uMaps, ivec3(p, {0}), 0).rgb * Y[{0}];\n", i);
    std::string env_accum;
    for (int i = 0; i < m.k; ++i)
      env_accum += fmt::format(
          "    if (uK > {0}) sum += texelFetch(uMaps, ivec3(p, {0}), 0).rgb * uWenv[{0}];\n", i);
    std::string body = kModernFs;
    body.replace(body.find("@ENVACCUM@"), 10, env_accum);
    body.replace(body.find("@ACCUM@"), 7, accum);
    std::string fs = glsl_header(GlslVersion::Gl450Core) + sh_glsl(m.k) + light_glsl() + body;
    m.modern_prog = make_program(fullscreen_vs(), fs, "modern relight");
    m.modern = true;
  }
  if (in.maps && in.seed && in.cubes) {
    const SeedMaps& s = *in.seed;
    const SeedCubes& cb = *in.cubes;
    if (s.width != m.w || s.height != m.h || s.k != m.k)
      throw_input(s.source, "8-bit maps are {}x{} k = {}, the SH maps {}x{} k = {}", s.width,
                  s.height, s.k, m.w, m.h, m.k);
    if (cb.k < m.k) throw_input(cb.source, "{} basis cube-maps, need {}", cb.k, m.k);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    for (int i = 0; i < m.k; ++i) {
      Name t = make_texture(GL_TEXTURE_2D);
      glTextureStorage2D(t.id(), 1, GL_RGB8, m.w, m.h);
      glTextureSubImage2D(t.id(), 0, 0, 0, m.w, m.h, GL_RGB, GL_UNSIGNED_BYTE, s.plane(i));
      glTextureParameteri(t.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      glTextureParameteri(t.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
      m.seed_maps.push_back(std::move(t));
      Name c = make_texture(GL_TEXTURE_CUBE_MAP);
      const int n = cb.size;
      const size_t face = size_t(n) * n;
      glTextureStorage2D(c.id(), 1, cb.u8 ? GL_R8 : GL_R32F, n, n);
      for (int f = 0; f < 6; ++f) {
        const size_t off = (size_t(i) * 6 + f) * face;
        if (cb.u8)
          glTextureSubImage3D(c.id(), 0, 0, 0, f, n, n, 1, GL_RED, GL_UNSIGNED_BYTE, &cb.q[off]);
        else
          glTextureSubImage3D(c.id(), 0, 0, 0, f, n, n, 1, GL_RED, GL_FLOAT, &cb.y[off]);
      }
      glTextureParameteri(c.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
      glTextureParameteri(c.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      glTextureParameteri(c.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
      glTextureParameteri(c.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
      m.seed_cubes.push_back(std::move(c));
    }
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    check_gl("seed texture upload");
    m.map_codes = s.codes;
    m.cubes_u8 = cb.u8;
    m.cube_codes = cb.u8 ? cb.codes : std::vector<MapCode>(size_t(cb.k), MapCode{1, 0});
    std::string fs = glsl_header(GlslVersion::Gl450Core) + light_glsl() + kSeedFs;
    m.seed_prog = make_program(fullscreen_vs(), fs, "seed relight pass");
    m.seed = true;
  }
  if (in.nearfield) {
    if (in.nearfield->maps().width != m.w || in.nearfield->maps().height != m.h)
      throw_input(kPointLightFile, "the near-field model is {}x{}, the maps {}x{}",
                  in.nearfield->maps().width, in.nearfield->maps().height, m.w, m.h);
    m.nearfield = std::make_unique<NearFieldPass>(*in.nearfield);
  }
  glEnable(GL_TEXTURE_CUBE_MAP_SEAMLESS);
  check_gl("relighter set-up");
}

Relighter::~Relighter() = default;

int Relighter::width() const {
  return impl_->w;
}
int Relighter::height() const {
  return impl_->h;
}
int Relighter::k() const {
  return impl_->k;
}
Basis Relighter::basis() const {
  return impl_->traced ? Basis::Traced
         : impl_->vis  ? Basis::Vis
         : impl_->cpca ? Basis::Cpca
                       : Basis::Sh;
}
CpcaPass* Relighter::cpca() const {
  return impl_->cpca.get();
}
VisPass* Relighter::vis() const {
  return impl_->vis.get();
}
TracedPass* Relighter::traced() const {
  return impl_->traced.get();
}
CpcaPass* Relighter::vis_indirect() const {
  return impl_->vis_indirect.get();
}
bool Relighter::has_path(RenderPath p) const {
  return p == RenderPath::Seed ? impl_->seed : impl_->modern;
}
bool Relighter::has_points() const {
  return bool(impl_->points);
}
PointModel Relighter::point_model(RenderPath path) const {
  return path == RenderPath::Modern && impl_->nearfield ? PointModel::Nearfield : PointModel::Seed;
}
NearFieldPass* Relighter::nearfield() const {
  return impl_->nearfield.get();
}
GLuint Relighter::frame_texture() const {
  return impl_->target.tex.id();
}

void Relighter::render(RenderPath path, const Light& light, int k_used) {
  Impl& m = *impl_;
  if (!has_path(path)) throw_usage("the {} path has no inputs loaded", render_path_name(path));
  if (light.type == LightType::Point && path == RenderPath::Modern && m.nearfield) {
    // A traced model: the near-field bounces (its direct term off), the traced direct added.
    m.nearfield->draw(light, m.target.tex.id(), m.em(), !m.traced, m.traced.get());
    if (m.traced) {
      glBindVertexArray(m.vao.id());
      m.traced->draw(light, m.target.fbo.id());
      glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
      check_gl("relight render");
    }
    return;
  }
  if (light.type == LightType::Point && !m.points)
    throw_input("points.exr", "a point light needs the intersection map (points.exr)");
  const int k = (k_used <= 0 || k_used > m.k) ? m.k : k_used;
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, m.target.fbo.id());
  glViewport(0, 0, m.w, m.h);
  glBindVertexArray(m.vao.id());
  if (path == RenderPath::Modern && (m.vis || m.traced)) {
    // The indirect light and the emissive (or the emissive alone), then the direct light added.
    if (m.vis_indirect) {
      m.vis_indirect->draw(light, m.points ? m.points.id() : 0, m.em());
    } else {
      glDisable(GL_BLEND);
      glUseProgram(m.emissive_prog.id());
      glBindTextureUnit(0, m.em());
      glDrawArrays(GL_TRIANGLES, 0, 3);
    }
    if (m.traced)
      m.traced->draw(light, m.target.fbo.id());
    else
      m.vis->draw(light, m.points ? m.points.id() : 0);
  } else if (path == RenderPath::Modern && m.cpca) {
    m.cpca->draw(light, m.points ? m.points.id() : 0, m.em(), k);
  } else if (path == RenderPath::Modern) {
    glDisable(GL_BLEND);
    const Name& prog = m.modern_prog;
    set_light_uniforms(prog.id(), light);
    glProgramUniform1i(prog.id(), loc(prog, "uK"), k);
    glProgramUniform1i(prog.id(), loc(prog, "uEnv"), 0);
    if (light.type == LightType::Directional) {
      double y[kMaxCoeffs];
      float yf[kMaxCoeffs];
      sh_eval(light.direction, m.k, y);
      for (int i = 0; i < m.k; ++i) yf[i] = float(y[i]);
      glProgramUniform1fv(prog.id(), loc(prog, "uYdir"), m.k, yf);
    }
    glUseProgram(prog.id());
    glBindTextureUnit(0, m.maps_array.id());
    glBindTextureUnit(1, m.points ? m.points.id() : 0);
    glBindTextureUnit(2, m.em());
    glDrawArrays(GL_TRIANGLES, 0, 3);
  } else {
    // Emissive first, overwriting; then one additive pass per coefficient.
    glDisable(GL_BLEND);
    glUseProgram(m.emissive_prog.id());
    glBindTextureUnit(0, m.em());
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glEnable(GL_BLEND);
    glBlendEquation(GL_FUNC_ADD);
    glBlendFunc(GL_ONE, GL_ONE);
    const Name& prog = m.seed_prog;
    set_light_uniforms(prog.id(), light);
    glProgramUniform3f(prog.id(), loc(prog, "uDir"), float(light.direction.x),
                       float(light.direction.y), float(light.direction.z));
    glUseProgram(prog.id());
    glBindTextureUnit(2, m.points ? m.points.id() : 0);
    const GLint us = loc(prog, "uScale"), ub = loc(prog, "uBias"), uys = loc(prog, "uYScale"),
                uyb = loc(prog, "uYBias");
    for (int i = 0; i < k; ++i) {
      const MapCode* c = &m.map_codes[size_t(i) * 3];
      glProgramUniform3f(prog.id(), us, c[0].scale, c[1].scale, c[2].scale);
      glProgramUniform3f(prog.id(), ub, c[0].bias, c[1].bias, c[2].bias);
      glProgramUniform1f(prog.id(), uys, m.cube_codes[size_t(i)].scale);
      glProgramUniform1f(prog.id(), uyb, m.cube_codes[size_t(i)].bias);
      glBindTextureUnit(0, m.seed_maps[size_t(i)].id());
      glBindTextureUnit(1, m.seed_cubes[size_t(i)].id());
      glDrawArrays(GL_TRIANGLES, 0, 3);
    }
    glDisable(GL_BLEND);
  }
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
  check_gl("relight render");
}

std::vector<float> Relighter::environment_weights(const EnvImage& env, double intensity) const {
  const Impl& m = *impl_;
  if (m.traced) throw_traced_environment(m.traced_source);
  if (m.cpca_model) return cpca_env_weights(*m.cpca_model, env, intensity);
  if (m.vis) {
    std::vector<float> w;
    if (m.vis_indirect_model) w = cpca_env_weights(*m.vis_indirect_model, env, intensity);
    const std::vector<float> e = m.vis->environment_lights(env, intensity);
    w.insert(w.end(), e.begin(), e.end());
    return w;
  }
  std::vector<float> w = env_weights(project_env(env, m.k));
  if (intensity != 1.0)  // as model.cpp's SH add_environment
    for (float& x : w) x = float(double(x) * intensity);
  return w;
}

void Relighter::render_environment(RenderPath path, const std::vector<float>& weights, int k_used) {
  Impl& m = *impl_;
  if (path != RenderPath::Modern)
    throw_usage("the seed path relights directional and point lights only, not environments");
  if (!has_path(path)) throw_usage("the {} path has no inputs loaded", render_path_name(path));
  if (m.traced) throw_traced_environment(m.traced_source);
  const int k = (k_used <= 0 || k_used > m.k) ? m.k : k_used;
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, m.target.fbo.id());
  glViewport(0, 0, m.w, m.h);
  glBindVertexArray(m.vao.id());
  if (m.vis) {
    const size_t n = m.vis->lights() * 3;
    if (weights.size() < n)
      throw std::invalid_argument("Relighter::render_environment: weights of another model");
    const std::vector<float> indirect(weights.begin(), weights.end() - ptrdiff_t(n));
    if (m.vis_indirect) {
      m.vis_indirect->draw_environment(indirect, m.em());
    } else {
      glDisable(GL_BLEND);
      glUseProgram(m.emissive_prog.id());
      glBindTextureUnit(0, m.em());
      glDrawArrays(GL_TRIANGLES, 0, 3);
    }
    m.vis->draw_environment(std::vector<float>(weights.end() - ptrdiff_t(n), weights.end()));
  } else if (m.cpca) {
    m.cpca->draw_environment(weights, m.em(), k);
  } else {
    if (weights.size() != size_t(m.k) * 3)
      throw std::invalid_argument("Relighter::render_environment: weights of another k");
    glDisable(GL_BLEND);
    const Name& prog = m.modern_prog;
    glProgramUniform1i(prog.id(), loc(prog, "uK"), k);
    glProgramUniform1i(prog.id(), loc(prog, "uEnv"), 1);
    glProgramUniform3fv(prog.id(), loc(prog, "uWenv"), m.k, weights.data());
    glUseProgram(prog.id());
    glBindTextureUnit(0, m.maps_array.id());
    glBindTextureUnit(2, m.em());
    glDrawArrays(GL_TRIANGLES, 0, 3);
  }
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
  check_gl("relight environment");
}

void Relighter::render_sum(RenderPath path, const std::vector<Light>& lights,
                           const std::vector<float>* env_weights) {
  Impl& m = *impl_;
  if (!m.sum.tex) m.sum.create(m.w, m.h);
  // Each frame copied (the first) or added onto the sum; the emissive only with the first.
  struct Reset {
    bool& flag;
    ~Reset() { flag = false; }
  } reset{m.no_emissive};
  m.no_emissive = false;
  bool first = true;
  auto add = [&] {
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, m.sum.fbo.id());
    glViewport(0, 0, m.w, m.h);
    glBindVertexArray(m.vao.id());
    if (first) {
      glDisable(GL_BLEND);
    } else {
      glEnable(GL_BLEND);
      glBlendEquation(GL_FUNC_ADD);
      glBlendFunc(GL_ONE, GL_ONE);
    }
    glUseProgram(m.emissive_prog.id());  // texelFetch of unit 0, alpha 1
    glBindTextureUnit(0, m.target.tex.id());
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glDisable(GL_BLEND);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    first = false;
    m.no_emissive = true;
  };
  for (const Light& l : lights) {
    render(path, l);
    add();
  }
  if (env_weights) {
    render_environment(path, *env_weights);
    add();
  }
  if (first) throw_usage("Relighter::render_sum: no lights and no environment");
  glBlitNamedFramebuffer(m.sum.fbo.id(), m.target.fbo.id(), 0, 0, m.w, m.h, 0, 0, m.w, m.h,
                         GL_COLOR_BUFFER_BIT, GL_NEAREST);
  check_gl("relight sum");
}

double Relighter::time_environment(const std::vector<float>& weights, int frames) {
  if (frames < 1) frames = 1;
  render_environment(RenderPath::Modern, weights);
  glFinish();
  auto t0 = std::chrono::steady_clock::now();
  for (int f = 0; f < frames; ++f) render_environment(RenderPath::Modern, weights);
  glFinish();
  auto t1 = std::chrono::steady_clock::now();
  return std::chrono::duration<double>(t1 - t0).count() / frames;
}

Image Relighter::read_frame() const {
  return impl_->target.read_rgb();
}

double Relighter::time_frames(RenderPath path, const Light& light, int frames) {
  if (frames < 1) frames = 1;
  render(path, light);  // warm-up: shader compilation and first use
  glFinish();
  auto t0 = std::chrono::steady_clock::now();
  for (int f = 0; f < frames; ++f) render(path, light);
  glFinish();
  auto t1 = std::chrono::steady_clock::now();
  return std::chrono::duration<double>(t1 - t0).count() / frames;
}

}  // namespace pano::gl
