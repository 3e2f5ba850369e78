// The GL relighter's CPCA path (gl/cpca_gl.hpp).
#include "panorelight/gl/cpca_gl.hpp"

#include <Imath/half.h>
#include <epoxy/gl.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "panorelight/core/error.hpp"
#include "panorelight/gl/context.hpp"
#include "panorelight/gl/glsl_version.hpp"
#include "panorelight/gl/glutil.hpp"
#include "panorelight/gl/grid_glsl.hpp"
#include "panorelight/gl/light_glsl.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/grid_interp.hpp"

namespace pano::gl {

CpcaDirectional parse_cpca_directional(const std::string& s) {
  if (s == "buffer") return CpcaDirectional::Buffer;
  if (s == "lookup") return CpcaDirectional::Lookup;
  throw_usage("--cpca-directional {}: must be 'buffer' or 'lookup'", s);
}
std::string cpca_directional_name(CpcaDirectional d) {
  return d == CpcaDirectional::Buffer ? "buffer" : "lookup";
}
CpcaFunctionLayout parse_cpca_layout(const std::string& s) {
  if (s == "auto") return CpcaFunctionLayout::Auto;
  if (s == "single") return CpcaFunctionLayout::Single;
  if (s == "packed") return CpcaFunctionLayout::Packed;
  throw_usage("--cpca-layout {}: must be 'auto', 'single' or 'packed'", s);
}
std::string cpca_layout_name(CpcaFunctionLayout l) {
  return l == CpcaFunctionLayout::Auto ? "auto"
                                       : (l == CpcaFunctionLayout::Single ? "single" : "packed");
}

double srgb8_decode_error(double* max_abs) {
  std::vector<uint8_t> q(256 * 3);
  for (int i = 0; i < 256; ++i)
    q[size_t(i) * 3] = q[size_t(i) * 3 + 1] = q[size_t(i) * 3 + 2] = uint8_t(i);
  Name tex = make_texture(GL_TEXTURE_2D);
  glTextureStorage2D(tex.id(), 1, GL_SRGB8, 256, 1);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTextureSubImage2D(tex.id(), 0, 0, 0, 256, 1, GL_RGB, GL_UNSIGNED_BYTE, q.data());
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  FloatTarget t;
  t.create(256, 1);
  Name prog = make_program(fullscreen_vs(), R"(#version 450 core
layout(binding = 0) uniform sampler2D uTex;
out vec4 oColor;
void main() { oColor = vec4(texelFetch(uTex, ivec2(gl_FragCoord.xy), 0).rgb, 1.0); }
)",
                           "sRGB decode check");
  Name vao = make_vertex_array();
  GLint vp[4];
  glGetIntegerv(GL_VIEWPORT, vp);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, t.fbo.id());
  glViewport(0, 0, 256, 1);
  glDisable(GL_BLEND);
  glUseProgram(prog.id());
  glBindVertexArray(vao.id());
  glBindTextureUnit(0, tex.id());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
  glViewport(vp[0], vp[1], vp[2], vp[3]);
  Image img = t.read_rgb();
  const double floor = srgb_to_linear(1.0f / 255.0f);
  double worst = 0, worst_abs = 0;
  for (int i = 0; i < 256; ++i) {
    const double ref = srgb_to_linear(float(i) / 255.0f);
    for (int c = 0; c < 3; ++c) {
      double e = std::abs(double(img.data[size_t(i) * 3 + size_t(c)]) - ref) / std::max(ref, floor);
      if (!std::isfinite(e)) e = INFINITY;
      worst = std::max(worst, e);
      worst_abs = std::max(worst_abs, std::abs(double(img.data[size_t(i) * 3 + size_t(c)]) - ref));
    }
  }
  check_gl("sRGB decode check");
  if (max_abs) *max_abs = worst_abs;
  return worst;
}

namespace {

const char* kCpcaFs = R"(
layout(binding = 0) uniform usampler2D uCluster;
layout(binding = 1) uniform sampler2DArray uCoeffs;
layout(binding = 2) uniform sampler2D uColour;
layout(binding = 3) uniform sampler2DArray uFunc;
layout(binding = 4) uniform sampler2D uPoints;
layout(binding = 5) uniform sampler2D uEmissive;
layout(std430, binding = 0) readonly buffer DirValues { float uDirB[]; };
layout(std430, binding = 1) readonly buffer EnvValues { float uEnvE[]; };  // cpca_env_weights
uniform int uMode;  // 0 directional from the buffer, 1 directional lookups at uST, 2 point,
                    // 3 environment (per cluster, function and channel, no lookups)
uniform vec2 uST;
uniform int uT;     // terms used
uniform float uColourScale;
uniform vec3 uLC;   // colour (directional: times intensity)
out vec4 oColor;

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec3 em = texelFetch(uEmissive, p, 0).rgb;
  int c = int(texelFetch(uCluster, p, 0).r);
  float w[T];
  for (int i = 0; i < NW; ++i) {
    vec4 q = texelFetch(uCoeffs, ivec3(p, i), 0);
    for (int k = 0; k < 4; ++k) {
      int j = 4 * i + k;
      if (j < T) w[j] = j < uT ? q[k] : 0.0;
    }
  }
  if (uMode == 3) {  // as cpca_relight.cpp: offset first, then the terms in order
    int b = c * (T + 1);
    vec3 v3 = vec3(uEnvE[(b + T) * 3], uEnvE[(b + T) * 3 + 1], uEnvE[(b + T) * 3 + 2]);
    for (int j = 0; j < T; ++j)
      v3 += w[j] * vec3(uEnvE[(b + j) * 3], uEnvE[(b + j) * 3 + 1], uEnvE[(b + j) * 3 + 2]);
    oColor = vec4(uColourScale * texelFetch(uColour, p, 0).rgb * v3 + em, 1.0);
    return;
  }
  float s = 1.0;
  vec2 st = uST;
  if (uMode == 2) {
    vec4 P = texelFetch(uPoints, p, 0);
    vec3 l;
    float d;
    if (!(P.w > 0.5 && point_light_at(P.xyz, 1e-6, l, d, s))) {
      oColor = vec4(em, 1.0);
      return;
    }
    st = ring_st(l, HEMI);  // (s, t) of the grid's light image
  }
  float v;
  if (uMode == 0) {
    int b = c * (T + 1);
    v = uDirB[b + T];
    for (int j = 0; j < T; ++j) v += w[j] * uDirB[b + j];
  } else {
@LOOKUP@  }
  vec3 a = uColourScale * texelFetch(uColour, p, 0).rgb;
  oColor = vec4(a * v * uLC * s + em, 1.0);
}
)";

// Single: one R32F layer per function; packed: 4 functions per RGBA32F layer.
const char* kLookupSingle = R"(    int b = c * (T + 1);
    v = texture(uFunc, vec3(st, float(b + T))).r;
    for (int j = 0; j < T; ++j)
      if (j < uT) v += w[j] * texture(uFunc, vec3(st, float(b + j))).r;
)";
const char* kLookupPacked = R"(    v = 0.0;
    for (int l = 0; l < FL; ++l) {
      vec4 f = texture(uFunc, vec3(st, float(c * FL + l)));
      for (int k = 0; k < 4; ++k) {
        int j = 4 * l + k;
        if (j < T) v += w[j] * f[k];
        else if (j == T) v += f[k];
      }
    }
)";

// The unorm codes q (0..Q) whose q/Q (float) are exactly `v`, or empty when one is not.
std::vector<uint16_t> unorm_codes(const std::vector<float>& v, uint32_t Q, float scale = 1.0f) {
  std::vector<uint16_t> q(v.size());
  for (size_t i = 0; i < v.size(); ++i) {
    const double x = std::round(double(v[i]) / double(scale) * Q);
    if (!(x >= 0 && x <= Q)) return {};
    q[i] = uint16_t(x);
    if (scale * (float(q[i]) / float(Q)) != v[i]) return {};
  }
  return q;
}

}  // namespace

struct CpcaPass::Impl {
  int w = 0, h = 0, t = 0, F = 0, C = 0, nw = 0;
  CpcaGlOptions opt;
  CpcaGlLayout layout;
  LightGrid grid;
  std::vector<float> basis;  // CpcaModel::basis
  std::unique_ptr<GridInterpolator> interp;
  float colour_scale = 1.0f;
  Name cluster, coeffs, colour, funcs, dir_buffer, env_buffer, prog;
  std::vector<float> dir_values;  // C·F, per frame

  GLint loc(const char* name) const { return glGetUniformLocation(prog.id(), name); }
};

CpcaPass::CpcaPass(const CpcaModel& m, const CpcaGlOptions& o) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.opt = o;
  s.w = m.width;
  s.h = m.height;
  s.t = m.terms;
  s.F = m.functions();
  s.C = m.clusters;
  s.nw = (s.t + 3) / 4;
  s.grid = m.grid;
  s.basis = m.basis;
  const size_t P = m.npixels(), T = size_t(s.t), N = m.grid.size();
  const std::string& src = m.source;
  if (m.grid.kind != GridKind::LatLong && m.grid.kind != GridKind::HemiLatLong)
    throw_input(src, "the GL relighter holds CPCA functions on lat-long grids only, not {}",
                m.grid.spec());
  if (m.cluster.size() != P || m.colour.size() != P * 3 || m.coeffs.size() != P * T ||
      m.basis.size() != size_t(s.C) * N * size_t(s.F) || s.C > 65535)
    throw_input(src, "inconsistent CPCA model ({}x{}, {} clusters, {} terms)", s.w, s.h, s.C, s.t);
  s.interp = std::make_unique<GridInterpolator>(m.grid);
  auto account = [&](uint64_t bytes) { s.layout.texture_bytes += bytes; };

  // Cluster ids.
  {
    std::vector<uint16_t> id(P);
    for (size_t p = 0; p < P; ++p) id[p] = uint16_t(m.cluster[p]);
    s.cluster = make_texture(GL_TEXTURE_2D);
    glTextureStorage2D(s.cluster.id(), 1, GL_R16UI, s.w, s.h);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 2);
    glTextureSubImage2D(s.cluster.id(), 0, 0, 0, s.w, s.h, GL_RED_INTEGER, GL_UNSIGNED_SHORT,
                        id.data());
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    account(P * 2);
  }
  const bool u8 = src == "pack:u8", u16 = src == "pack:u16", half = src == "pack:half";
  // Coefficients, 4 terms per layer.
  {
    std::vector<float> layers(size_t(s.nw) * P * 4, 0.0f);
    for (size_t p = 0; p < P; ++p)
      for (size_t j = 0; j < T; ++j) layers[((j / 4) * P + p) * 4 + j % 4] = m.coeffs[p * T + j];
    std::vector<uint16_t> q;
    if (u8 || u16) q = unorm_codes(layers, u8 ? 255u : 65535u);
    bool is_half = half;
    for (size_t i = 0; is_half && i < layers.size(); ++i)
      is_half = std::abs(layers[i]) <= 65504.0f && float(Imath::half(layers[i])) == layers[i];
    GLenum fmt_ = GL_RGBA32F;
    s.layout.coeff_format = "RGBA32F";
    int bytes = 16;
    if (!q.empty()) {
      fmt_ = u8 ? GL_RGBA8 : GL_RGBA16;
      s.layout.coeff_format = u8 ? "RGBA8" : "RGBA16";
      bytes = u8 ? 4 : 8;
    } else if (is_half) {
      fmt_ = GL_RGBA16F;
      s.layout.coeff_format = "RGBA16F";
      bytes = 8;
    }
    s.coeffs = make_texture(GL_TEXTURE_2D_ARRAY);
    glTextureStorage3D(s.coeffs.id(), 1, fmt_, s.w, s.h, s.nw);
    std::vector<uint8_t> b8;
    if (fmt_ == GL_RGBA8) b8.assign(q.begin(), q.end());
    for (int i = 0; i < s.nw; ++i) {
      const size_t off = size_t(i) * P * 4;
      if (fmt_ == GL_RGBA8)
        glTextureSubImage3D(s.coeffs.id(), 0, 0, 0, i, s.w, s.h, 1, GL_RGBA, GL_UNSIGNED_BYTE,
                            &b8[off]);
      else if (fmt_ == GL_RGBA16)
        glTextureSubImage3D(s.coeffs.id(), 0, 0, 0, i, s.w, s.h, 1, GL_RGBA, GL_UNSIGNED_SHORT,
                            &q[off]);
      else
        glTextureSubImage3D(s.coeffs.id(), 0, 0, 0, i, s.w, s.h, 1, GL_RGBA, GL_FLOAT,
                            &layers[off]);
    }
    account(uint64_t(s.nw) * P * uint64_t(bytes));
  }
  // Colour a'.
  {
    std::vector<uint16_t> q;
    const float cscale = u8 || u16 ? m.colour_scale : 1.0f;
    if (u8 && o.srgb_colour) {
      // Re-encode: the byte whose CPU decode (cpca_model.cpp) is exactly the value held.
      q.resize(P * 3);
      for (size_t i = 0; i < P * 3 && !q.empty(); ++i) {
        const double x = std::round(double(linear_to_srgb(m.colour[i] / cscale)) * 255.0);
        const uint16_t b = uint16_t(std::clamp(x, 0.0, 255.0));
        if (cscale * srgb_to_linear(float(b) / 255.0f) != m.colour[i])
          q.clear();
        else
          q[i] = b;
      }
      if (!q.empty()) {
        s.layout.srgb_decode_error = srgb8_decode_error();
        if (!(s.layout.srgb_decode_error <= 1e-4)) q.clear();
      }
    } else if (u16) {
      q = unorm_codes(m.colour, 65535u, cscale);
    }
    s.colour = make_texture(GL_TEXTURE_2D);
    if (!q.empty() && u8) {
      std::vector<uint8_t> b(q.begin(), q.end());
      glTextureStorage2D(s.colour.id(), 1, GL_SRGB8, s.w, s.h);
      glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
      glTextureSubImage2D(s.colour.id(), 0, 0, 0, s.w, s.h, GL_RGB, GL_UNSIGNED_BYTE, b.data());
      s.layout.colour_format = "SRGB8";
      s.colour_scale = cscale;
      account(P * 3);
    } else if (!q.empty()) {
      glTextureStorage2D(s.colour.id(), 1, GL_RGB16, s.w, s.h);
      glPixelStorei(GL_UNPACK_ALIGNMENT, 2);
      glTextureSubImage2D(s.colour.id(), 0, 0, 0, s.w, s.h, GL_RGB, GL_UNSIGNED_SHORT, q.data());
      s.layout.colour_format = "RGB16";
      s.colour_scale = cscale;
      account(P * 6);
    } else {
      glTextureStorage2D(s.colour.id(), 1, GL_RGB32F, s.w, s.h);
      glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
      glTextureSubImage2D(s.colour.id(), 0, 0, 0, s.w, s.h, GL_RGB, GL_FLOAT, m.colour.data());
      s.layout.colour_format = "RGB32F";
      s.colour_scale = 1.0f;
      account(P * 12);
    }
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    for (const Name* n : {&s.cluster, &s.colour}) {
      glTextureParameteri(n->id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      glTextureParameteri(n->id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    }
  }
  // Functions.
  GLint max_layers = 0;
  glGetIntegerv(GL_MAX_ARRAY_TEXTURE_LAYERS, &max_layers);
  if (o.max_layers > 0) max_layers = std::min(max_layers, GLint(o.max_layers));
  s.layout.max_layers = max_layers;
  const int FL = (s.F + 3) / 4;
  const int single_layers = s.C * s.F, packed_layers = s.C * FL;
  s.layout.packed = o.layout == CpcaFunctionLayout::Packed ||
                    (o.layout == CpcaFunctionLayout::Auto && single_layers > max_layers);
  s.layout.function_layers = s.layout.packed ? packed_layers : single_layers;
  if (s.layout.function_layers > max_layers)
    throw_input(src, "{} clusters x {} functions need {} {} texture layers; this GL allows {}", s.C,
                s.F, s.layout.function_layers, s.layout.packed ? "RGBA32F" : "R32F", max_layers);
  {
    const int np = m.grid.n_phi, nt = m.grid.n_theta;
    const int nch = s.layout.packed ? 4 : 1;
    s.layout.function_format = s.layout.packed ? "RGBA32F (4 functions per layer)" : "R32F";
    s.funcs = make_texture(GL_TEXTURE_2D_ARRAY);
    glTextureStorage3D(s.funcs.id(), 1, s.layout.packed ? GL_RGBA32F : GL_R32F, np, nt,
                       s.layout.function_layers);
    std::vector<float> img(N * size_t(nch));
    for (int layer = 0; layer < s.layout.function_layers; ++layer) {
      std::fill(img.begin(), img.end(), 0.0f);
      const int c = s.layout.packed ? layer / FL : layer / s.F;
      for (int k = 0; k < nch; ++k) {
        const int j = s.layout.packed ? (layer % FL) * 4 + k : layer % s.F;
        if (j >= s.F) continue;
        for (size_t l = 0; l < N; ++l)
          img[l * size_t(nch) + size_t(k)] = m.function_row(uint32_t(c), l)[j];
      }
      glTextureSubImage3D(s.funcs.id(), 0, 0, 0, layer, np, nt, 1,
                          s.layout.packed ? GL_RGBA : GL_RED, GL_FLOAT, img.data());
    }
    glTextureParameteri(s.funcs.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(s.funcs.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTextureParameteri(s.funcs.id(), GL_TEXTURE_WRAP_S, GL_REPEAT);
    glTextureParameteri(s.funcs.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    account(uint64_t(s.layout.function_layers) * N * uint64_t(nch) * 4);
  }
  // Directional values buffer.
  s.dir_values.assign(size_t(s.C) * size_t(s.F), 0.0f);
  {
    GLuint id = 0;
    glCreateBuffers(1, &id);
    s.dir_buffer = Name(id, [](GLuint n) { glDeleteBuffers(1, &n); });
    glNamedBufferStorage(id, GLsizeiptr(s.dir_values.size() * sizeof(float)), nullptr,
                         GL_DYNAMIC_STORAGE_BIT);
    glCreateBuffers(1, &id);
    s.env_buffer = Name(id, [](GLuint n) { glDeleteBuffers(1, &n); });
    glNamedBufferStorage(id, GLsizeiptr(s.dir_values.size() * 3 * sizeof(float)), nullptr,
                         GL_DYNAMIC_STORAGE_BIT);
  }
  check_gl("CPCA upload");
  std::string body = kCpcaFs;
  body.replace(body.find("@LOOKUP@"), 8, s.layout.packed ? kLookupPacked : kLookupSingle);
  const std::string fs =
      glsl_header(GlslVersion::Gl450Core) +
      fmt::format(
          "const int T = {};\nconst int NW = {};\nconst int FL = {};\nconst bool HEMI = {};\n", s.t,
          s.nw, FL, m.grid.kind == GridKind::HemiLatLong ? "true" : "false") +
      light_glsl() + grid_glsl() + body;
  s.prog = make_program(fullscreen_vs(), fs, "cpca relight");
}

CpcaPass::~CpcaPass() = default;

const CpcaGlLayout& CpcaPass::layout() const {
  return impl_->layout;
}
int CpcaPass::terms() const {
  return impl_->t;
}
CpcaDirectional CpcaPass::directional() const {
  return impl_->opt.directional;
}
void CpcaPass::set_directional(CpcaDirectional d) {
  impl_->opt.directional = d;
}
bool CpcaPass::filters(const Light& light) const {
  return light.type == LightType::Point || impl_->opt.directional == CpcaDirectional::Lookup;
}

void CpcaPass::draw(const Light& light, GLuint points, GLuint emissive, int terms_used) {
  Impl& s = *impl_;
  const GLuint prog = s.prog.id();
  set_light_uniforms(prog, light);
  const int tu = (terms_used <= 0 || terms_used > s.t) ? s.t : terms_used;
  glProgramUniform1i(prog, s.loc("uT"), tu);
  glProgramUniform1f(prog, s.loc("uColourScale"), s.colour_scale);
  int mode = 2;
  if (light.type == LightType::Directional) {
    // As cpca_relight.cpp: colour·intensity in float.
    glProgramUniform3f(prog, s.loc("uLC"), float(light.color.x * light.intensity),
                       float(light.color.y * light.intensity),
                       float(light.color.z * light.intensity));
    if (s.opt.directional == CpcaDirectional::Buffer) {
      mode = 0;
      // The CPU relighter's interpolation, same order (cpca_relight.cpp add_directional).
      const GridTaps tp = s.interp->taps(light.direction);
      const size_t F = size_t(s.F), N = s.grid.size();
      std::fill(s.dir_values.begin(), s.dir_values.end(), 0.0f);
      for (size_t c = 0; c < size_t(s.C); ++c)
        for (int k = 0; k < 4; ++k) {
          if (tp.weight[k] == 0.0f) continue;
          const float* row = &s.basis[(c * N + tp.index[k]) * F];
          for (size_t j = 0; j < F; ++j) s.dir_values[c * F + j] += tp.weight[k] * row[j];
        }
      glNamedBufferSubData(s.dir_buffer.id(), 0, GLsizeiptr(s.dir_values.size() * sizeof(float)),
                           s.dir_values.data());
    } else {
      mode = 1;
      double u = 0, v = 0;
      s.interp->ring_coords(light.direction, u, v);
      glProgramUniform2f(prog, s.loc("uST"), float((u + 0.5) / s.grid.n_phi),
                         float((v + 0.5) / s.grid.n_theta));
    }
  } else {
    glProgramUniform3f(prog, s.loc("uLC"), float(light.color.x), float(light.color.y),
                       float(light.color.z));
  }
  glProgramUniform1i(prog, s.loc("uMode"), mode);
  glDisable(GL_BLEND);
  glUseProgram(prog);
  glBindTextureUnit(0, s.cluster.id());
  glBindTextureUnit(1, s.coeffs.id());
  glBindTextureUnit(2, s.colour.id());
  glBindTextureUnit(3, s.funcs.id());
  glBindTextureUnit(4, points);
  glBindTextureUnit(5, emissive);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, s.dir_buffer.id());
  glDrawArrays(GL_TRIANGLES, 0, 3);
}

void CpcaPass::draw_environment(const std::vector<float>& E, GLuint emissive, int terms_used) {
  Impl& s = *impl_;
  if (E.size() != s.dir_values.size() * 3)
    throw std::invalid_argument("CpcaPass::draw_environment: weights of another model");
  const GLuint prog = s.prog.id();
  const int tu = (terms_used <= 0 || terms_used > s.t) ? s.t : terms_used;
  glProgramUniform1i(prog, s.loc("uT"), tu);
  glProgramUniform1f(prog, s.loc("uColourScale"), s.colour_scale);
  glProgramUniform1i(prog, s.loc("uMode"), 3);
  glNamedBufferSubData(s.env_buffer.id(), 0, GLsizeiptr(E.size() * sizeof(float)), E.data());
  glDisable(GL_BLEND);
  glUseProgram(prog);
  glBindTextureUnit(0, s.cluster.id());
  glBindTextureUnit(1, s.coeffs.id());
  glBindTextureUnit(2, s.colour.id());
  glBindTextureUnit(5, emissive);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, s.env_buffer.id());
  glDrawArrays(GL_TRIANGLES, 0, 3);
}

}  // namespace pano::gl
