// The GL relighter's traced path: shadow maps of the occluder proxy (gl/traced_gl.hpp).
#include "panorelight/gl/traced_gl.hpp"

#include <fmt/format.h>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat4x4.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "panorelight/bake/ray_origin.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/gl/brdf_glsl.hpp"
#include "panorelight/gl/context.hpp"
#include "panorelight/gl/glsl_version.hpp"
#include "panorelight/gl/glutil.hpp"
#include "panorelight/gl/light_glsl.hpp"
#include "panorelight/gl/vis_gl.hpp"
#include "panorelight/gl/visibility_glsl.hpp"

namespace pano::gl {

namespace {

const char* kCasterVs = R"(
layout(location = 0) in vec3 aPos;
layout(location = 1) in vec3 aUvA;
uniform mat4 uMat;
out vec3 vWorld;
out vec3 vUvA;
void main() {
  vWorld = aPos;
  vUvA = aUvA;
  gl_Position = uMat * vec4(aPos, 1.0);
}
)";

const char* kCasterFs = R"(
layout(binding = 0) uniform sampler2D uMask;
in vec3 vWorld;
in vec3 vUvA;
out float oDist;
void main() {
  if (caster_discards(uMask, vUvA)) discard;
  oDist = length(vWorld - uCasterFrom);
}
)";

const char* kTracedFs = R"(
layout(binding = 0) uniform sampler2DArray uSurf;
layout(binding = 1) uniform sampler2DArray uPO;  // layer 0: P, layer 1: the shadow-ray origin
layout(binding = 2) uniform sampler2D uSun;
layout(binding = 3) uniform samplerCube uCube;
layout(binding = 4) uniform sampler2D uSpotT;
uniform int uSpotMap;  // 1: the point light's visibility from the spot map, else the cube
uniform vec3 uSunL;  // directional: unit, toward the light
out vec4 oColor;
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec4 s0 = texelFetch(uSurf, ivec3(p, 0), 0);
  oColor = vec4(0.0);
  if (!(s0.w > 0.5)) return;  // a miss pixel: no direct light
  vec4 s1 = texelFetch(uSurf, ivec3(p, 1), 0), s2 = texelFetch(uSurf, ivec3(p, 2), 0);
  vec4 s3 = texelFetch(uSurf, ivec3(p, 3), 0), s4 = texelFetch(uSurf, ivec3(p, 4), 0);
  vec3 n = s0.xyz, ng = s1.xyz, v = s2.xyz;
  vec3 P = texelFetch(uPO, ivec3(p, 0), 0).xyz, o = texelFetch(uPO, ivec3(p, 1), 0).xyz;
  vec3 l;
  float sc;
  if (uPoint == 0) {
    l = uSunL;
    sc = uIntensity;
  } else {
    float dist;
    if (!point_light_at(P, 1e-6, l, dist, sc)) return;
  }
  if (!(sc > 0.0) || !faces_light(n, ng, l)) return;
  bool lit = uPoint == 0    ? sun_lit(uSun, o, ng)
             : uSpotMap != 0 ? spot_lit(uSpotT, o, ng, uLightPos)
                             : cube_lit(uCube, o, ng, uLightPos);
  if (!lit) return;
  oColor = vec4(brdf_cos_of(s3.rgb, s4.rgb, s1.w, s2.w, s3.w, n, v, l) * sc * uColor, 0.0);
}
)";

GLint gl_wrap(Wrap w) {
  return w == Wrap::Clamp ? GL_CLAMP_TO_EDGE : w == Wrap::Mirror ? GL_MIRRORED_REPEAT : GL_REPEAT;
}

struct MaterialRange {
  uint32_t material = 0, first = 0, count = 0;  // indices
};

}  // namespace

struct TracedPass::Impl {
  std::string source;
  int W = 0, H = 0;
  uint64_t bytes = 0;
  size_t opaque_tris = 0, masked_tris = 0;
  std::vector<glm::vec3> receivers;  // the hit pixels' P
  glm::vec3 lo{0}, hi{0};            // the proxy's bounds (and the receivers')
  Name surf, po, prog, caster;
  Name opaque_vao, opaque_vbo, opaque_ibo, masked_vao, masked_vbo, masked_ibo;
  std::vector<MaterialRange> ranges;
  std::vector<MaskedMaterial> materials;
  std::vector<Name> masks;
  Name sun, sun_fbo, cube, cube_depth, cube_fbo, spot, spot_depth, spot_fbo;
  glm::mat4 spot_mat{1.0f};  // the last spot map's world -> clip
  float spot_texel = 0;      // and its centre texel at distance 1
  bool has_map = false;      // the maps hold map_light's (prepare_point_map)
  Light map_light;

  GLint loc(const Name& p, const char* name) const { return glGetUniformLocation(p.id(), name); }

  // Draws the proxy with the caster program's uMat set: opaque, then masked per material.
  void draw_proxy() const {
    const GLuint c = caster.id();
    glUseProgram(c);
    glProgramUniform1i(c, loc(caster, "uMasked"), 0);
    if (opaque_tris) {
      glBindVertexArray(opaque_vao.id());
      glDrawElements(GL_TRIANGLES, GLsizei(opaque_tris * 3), GL_UNSIGNED_INT, nullptr);
    }
    if (masked_tris) {
      glBindVertexArray(masked_vao.id());
      glProgramUniform1i(c, loc(caster, "uMasked"), 1);
      for (const MaterialRange& r : ranges) {
        const MaskedMaterial& m = materials[r.material];
        glProgramUniform1f(c, loc(caster, "uCutoff"), m.cutoff);
        glProgramUniform1i(c, loc(caster, "uHasMask"), m.mask >= 0 ? 1 : 0);
        glBindTextureUnit(0, m.mask >= 0 ? masks[size_t(m.mask)].id() : 0);
        glDrawElements(GL_TRIANGLES, GLsizei(r.count), GL_UNSIGNED_INT,
                       reinterpret_cast<const void*>(uintptr_t(r.first) * sizeof(uint32_t)));
      }
    }
  }

  // The sun map for unit direction L (toward the light); sets the shading program's uniforms.
  void render_sun(const glm::dvec3& L) {
    const glm::dvec3 w = glm::normalize(L);
    const glm::dvec3 a = std::abs(w.y) < 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
    const glm::dvec3 u = glm::normalize(glm::cross(a, w)), v = glm::cross(w, u);
    double u0 = 1e300, u1 = -1e300, v0 = 1e300, v1 = -1e300, w0 = 1e300, w1 = -1e300;
    for (const glm::vec3& p : receivers) {
      const glm::dvec3 q(p);
      const double x = glm::dot(q, u), y = glm::dot(q, v), z = glm::dot(q, w);
      u0 = std::min(u0, x), u1 = std::max(u1, x), v0 = std::min(v0, y), v1 = std::max(v1, y);
      w0 = std::min(w0, z), w1 = std::max(w1, z);
    }
    for (int k = 0; k < 8; ++k) {
      const glm::dvec3 c(k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z);
      w1 = std::max(w1, glm::dot(c, w));
    }
    if (receivers.empty()) u0 = v0 = w0 = -1, u1 = v1 = w1 = 1;
    // Margins: the normal offset's look-up may step past the outermost receiver.
    const double ext = std::max({u1 - u0, v1 - v0, 1e-3});
    const double pad = ext * (kShadowNormalOffset + 4.0) / kSunMapSize;
    u0 -= pad, u1 += pad, v0 -= pad, v1 += pad;
    const double du = std::max(u1 - u0, 1e-3), dv = std::max(v1 - v0, 1e-3);
    const double texel = std::max(du, dv) / kSunMapSize;
    w0 -= 4 * texel + 1e-4 * ext, w1 += 4 * texel + 1e-4 * ext;
    const double dw = w1 - w0;
    // Rows: x = 2(u·p − u0)/du − 1, y likewise, z = 2(w1 − w·p)/dw − 1 (depth 0 toward the light).
    glm::mat4 M(0.0f);
    for (int c = 0; c < 3; ++c) {
      M[c][0] = float(2 * u[c] / du);
      M[c][1] = float(2 * v[c] / dv);
      M[c][2] = float(-2 * w[c] / dw);
    }
    M[3][0] = float(-2 * u0 / du - 1);
    M[3][1] = float(-2 * v0 / dv - 1);
    M[3][2] = float(2 * w1 / dw - 1);
    M[3][3] = 1.0f;
    glProgramUniformMatrix4fv(caster.id(), loc(caster, "uMat"), 1, GL_FALSE, glm::value_ptr(M));
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, sun_fbo.id());
    glViewport(0, 0, kSunMapSize, kSunMapSize);
    const float one = 1.0f;
    glClearNamedFramebufferfv(sun_fbo.id(), GL_DEPTH, 0, &one);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glEnable(GL_DEPTH_CLAMP);
    draw_proxy();
    glDisable(GL_DEPTH_CLAMP);
    glDisable(GL_DEPTH_TEST);
    const GLuint s = prog.id();
    glProgramUniformMatrix4fv(s, loc(prog, "uSunMat"), 1, GL_FALSE, glm::value_ptr(M));
    glProgramUniform1f(s, loc(prog, "uSunTexel"), float(texel));
    glProgramUniform1f(s, loc(prog, "uSunDepth"), float(dw));
    const glm::vec3 Lf(glm::normalize(L));
    glProgramUniform3f(s, loc(prog, "uSunL"), Lf.x, Lf.y, Lf.z);
  }

  // The far plane of a map around S: past the farthest corner of the bounds.
  double far_from(const glm::dvec3& S) const {
    double far = 0;
    for (int k = 0; k < 8; ++k) {
      const glm::dvec3 c(k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z);
      far = std::max(far, glm::length(c - S));
    }
    return std::max(far * 1.01, 1e-2);
  }

  // The spot map: one perspective map of distances along the cone's axis, its field the outer
  // cone plus kSpotMargin.
  void render_spot(const Light& light) {
    const glm::vec3 s(light.position), axis(glm::normalize(light.cone.axis));
    const float half = float(light.cone.outer + kSpotMargin);
    const float far = float(far_from(light.position)), near = std::max(1e-5f * far, 1e-5f);
    const glm::vec3 up = std::abs(axis.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
    const glm::mat4 M = glm::perspective(2 * half, 1.0f, near, far) * glm::lookAt(s, s + axis, up);
    const GLuint c = caster.id();
    glProgramUniform3f(c, loc(caster, "uCasterFrom"), s.x, s.y, s.z);
    glProgramUniformMatrix4fv(c, loc(caster, "uMat"), 1, GL_FALSE, glm::value_ptr(M));
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, spot_fbo.id());
    glViewport(0, 0, kSpotMapSize, kSpotMapSize);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    const float clear[4] = {std::numeric_limits<float>::max(), 0, 0, 0}, one = 1.0f;
    glClearNamedFramebufferfv(spot_fbo.id(), GL_COLOR, 0, clear);
    glClearNamedFramebufferfv(spot_fbo.id(), GL_DEPTH, 0, &one);
    draw_proxy();
    glDisable(GL_DEPTH_TEST);
    spot_mat = M;
    spot_texel = 2.0f * std::tan(half) / float(kSpotMapSize);
    set_point_uniforms(prog.id(), true);
  }

  // A program's proxy_shadow_glsl uniforms for a point light's map (the last rendered).
  void set_point_uniforms(GLuint p, bool spot_map) const {
    glProgramUniform1i(p, glGetUniformLocation(p, "uSpotMap"), spot_map ? 1 : 0);
    glProgramUniformMatrix4fv(p, glGetUniformLocation(p, "uSpotMat"), 1, GL_FALSE,
                              glm::value_ptr(spot_mat));
    glProgramUniform1f(p, glGetUniformLocation(p, "uSpotTexel"), spot_texel);
    glProgramUniform1f(p, glGetUniformLocation(p, "uCubeTexel"), 2.0f / float(kCubeMapSize));
    glProgramUniform1f(p, glGetUniformLocation(p, "uNormalOffset"), kShadowNormalOffset);
    glProgramUniform1f(p, glGetUniformLocation(p, "uDepthBias"), kShadowDepthBias);
  }

  // Renders the map of `light` unless prepare_point_map already did.
  void render_map(const Light& light) {
    const bool ready = has_map && same_light(light, map_light, 0.0);
    has_map = false;
    if (ready) return;
    if (light.type == LightType::Directional)
      render_sun(light.direction);
    else if (uses_spot_map(light))
      render_spot(light);
    else
      render_cube(light.position);
  }

  // The distance cube around S (OpenGL's faces: the look-at frames of GL's cube-map rule).
  void render_cube(const glm::dvec3& S) {
    const glm::vec3 s(S);
    const double far = far_from(S);
    const float near = float(std::max(1e-5 * far, 1e-5));
    const glm::mat4 proj = glm::perspective(glm::radians(90.0f), 1.0f, near, float(far));
    const glm::vec3 fwd[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    const glm::vec3 up[6] = {{0, -1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {0, -1, 0}, {0, -1, 0}};
    const GLuint c = caster.id();
    glProgramUniform3f(c, loc(caster, "uCasterFrom"), s.x, s.y, s.z);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, cube_fbo.id());
    glViewport(0, 0, kCubeMapSize, kCubeMapSize);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    const float far_value = std::numeric_limits<float>::max(), one = 1.0f;
    for (int f = 0; f < 6; ++f) {
      glNamedFramebufferTextureLayer(cube_fbo.id(), GL_COLOR_ATTACHMENT0, cube.id(), 0, f);
      const float clear[4] = {far_value, 0, 0, 0};
      glClearNamedFramebufferfv(cube_fbo.id(), GL_COLOR, 0, clear);
      glClearNamedFramebufferfv(cube_fbo.id(), GL_DEPTH, 0, &one);
      const glm::mat4 M = proj * glm::lookAt(s, s + fwd[f], up[f]);
      glProgramUniformMatrix4fv(c, loc(caster, "uMat"), 1, GL_FALSE, glm::value_ptr(M));
      draw_proxy();
    }
    glDisable(GL_DEPTH_TEST);
    glProgramUniform1f(prog.id(), loc(prog, "uCubeTexel"), 2.0f / float(kCubeMapSize));
  }
};

TracedPass::TracedPass(const DirectVisibility& d, const OccluderProxy& proxy,
                       const std::string& source)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.source = source;
  s.W = d.width, s.H = d.height;
  const size_t P = d.count();
  if (!d.traced || s.W < 1 || s.H < 1 || d.depth.size() != P || d.hit.size() != P ||
      d.n.size() != P || d.ng.size() != P || d.v.size() != P || d.brdf.size() != P)
    throw_input(source, "inconsistent traced model ({}x{})", s.W, s.H);
  s.surf = upload_surface(d, s.bytes);
  // P and the bake's shadow-ray origins (ray_start), as vis_relight.cpp build_traced.
  {
    std::vector<float> layer0(P * 4, 0.0f), layer1(P * 4, 0.0f);
    for (size_t p = 0; p < P; ++p) {
      if (!d.hit[p]) continue;
      const int x = int(p % size_t(s.W)), y = int(p / size_t(s.W));
      const RayStart rs =
          ray_start(d.eye, d.pano.pixel_direction(x, y), d.depth[p], d.ng[p], d.diagonal);
      for (int c = 0; c < 3; ++c) layer0[p * 4 + c] = rs.p[c], layer1[p * 4 + c] = rs.o[c];
      layer0[p * 4 + 3] = 1.0f;
      s.receivers.push_back(rs.p);
    }
    s.po = make_texture(GL_TEXTURE_2D_ARRAY);
    glTextureStorage3D(s.po.id(), 1, GL_RGBA32F, s.W, s.H, 2);
    glTextureSubImage3D(s.po.id(), 0, 0, 0, 0, s.W, s.H, 1, GL_RGBA, GL_FLOAT, layer0.data());
    glTextureSubImage3D(s.po.id(), 0, 0, 0, 1, s.W, s.H, 1, GL_RGBA, GL_FLOAT, layer1.data());
    glTextureParameteri(s.po.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(s.po.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    s.bytes += P * 32;
  }
  // Bounds: the proxy's vertices and the receivers.
  s.lo = glm::vec3(std::numeric_limits<float>::max());
  s.hi = glm::vec3(-std::numeric_limits<float>::max());
  auto grow = [&](const glm::vec3& p) { s.lo = glm::min(s.lo, p), s.hi = glm::max(s.hi, p); };
  for (const glm::vec3& p : proxy.positions) grow(p);
  for (const MaskedVertex& v : proxy.masked_vertices) grow(v.p);
  for (const glm::vec3& p : s.receivers) grow(p);
  if (!(s.lo.x <= s.hi.x)) s.lo = s.hi = glm::vec3(0.0f);
  // The proxy's triangles.
  s.opaque_tris = proxy.triangles();
  s.masked_tris = proxy.masked_triangles();
  if (s.opaque_tris) {
    s.opaque_vao = make_vertex_array();
    s.opaque_vbo = make_buffer(proxy.positions.size() * sizeof(glm::vec3), proxy.positions.data());
    s.opaque_ibo = make_buffer(proxy.indices.size() * 4, proxy.indices.data());
    glVertexArrayVertexBuffer(s.opaque_vao.id(), 0, s.opaque_vbo.id(), 0, sizeof(glm::vec3));
    glVertexArrayAttribFormat(s.opaque_vao.id(), 0, 3, GL_FLOAT, GL_FALSE, 0);
    glVertexArrayAttribBinding(s.opaque_vao.id(), 0, 0);
    glEnableVertexArrayAttrib(s.opaque_vao.id(), 0);
    glVertexArrayElementBuffer(s.opaque_vao.id(), s.opaque_ibo.id());
    s.bytes += proxy.positions.size() * 12 + proxy.indices.size() * 4;
  }
  if (s.masked_tris) {
    s.materials = proxy.masked_materials;
    std::vector<uint32_t> idx;
    idx.reserve(proxy.masked_indices.size());
    for (uint32_t m = 0; m < s.materials.size(); ++m) {
      MaterialRange r{m, uint32_t(idx.size()), 0};
      for (size_t t = 0; t < s.masked_tris; ++t)
        if (proxy.masked_material[t] == m)
          for (int k = 0; k < 3; ++k) idx.push_back(proxy.masked_indices[t * 3 + size_t(k)]);
      r.count = uint32_t(idx.size()) - r.first;
      if (r.count) s.ranges.push_back(r);
    }
    s.masked_vao = make_vertex_array();
    s.masked_vbo = make_buffer(proxy.masked_vertices.size() * sizeof(MaskedVertex),
                               proxy.masked_vertices.data());
    s.masked_ibo = make_buffer(idx.size() * 4, idx.data());
    const GLuint vao = s.masked_vao.id();
    glVertexArrayVertexBuffer(vao, 0, s.masked_vbo.id(), 0, sizeof(MaskedVertex));
    glVertexArrayAttribFormat(vao, 0, 3, GL_FLOAT, GL_FALSE, 0);
    glVertexArrayAttribFormat(vao, 1, 3, GL_FLOAT, GL_FALSE, 12);  // uv, alpha
    glVertexArrayAttribBinding(vao, 0, 0);
    glVertexArrayAttribBinding(vao, 1, 0);
    glEnableVertexArrayAttrib(vao, 0);
    glEnableVertexArrayAttrib(vao, 1);
    glVertexArrayElementBuffer(vao, s.masked_ibo.id());
    s.bytes += proxy.masked_vertices.size() * sizeof(MaskedVertex) + idx.size() * 4;
    for (const Texture& t : proxy.masks) {
      if (t.width < 1 || t.height < 1 || t.channels != 1 ||
          t.data.size() != size_t(t.width) * size_t(t.height))
        throw_input(source, "an occluder mask of {}x{}x{} texels", t.width, t.height, t.channels);
      Name m = make_texture(GL_TEXTURE_2D);
      glTextureStorage2D(m.id(), 1, GL_R32F, t.width, t.height);
      glTextureSubImage2D(m.id(), 0, 0, 0, t.width, t.height, GL_RED, GL_FLOAT, t.data.data());
      const GLint filter = t.nearest ? GL_NEAREST : GL_LINEAR;
      glTextureParameteri(m.id(), GL_TEXTURE_MIN_FILTER, filter);
      glTextureParameteri(m.id(), GL_TEXTURE_MAG_FILTER, filter);
      glTextureParameteri(m.id(), GL_TEXTURE_WRAP_S, gl_wrap(t.wrap_s));
      glTextureParameteri(m.id(), GL_TEXTURE_WRAP_T, gl_wrap(t.wrap_t));
      s.bytes += t.data.size() * 4;
      s.masks.push_back(std::move(m));
    }
    for (const MaskedMaterial& m : s.materials)
      if (m.mask >= int32_t(s.masks.size()))
        throw_input(source, "an occluder material's mask {} of {}", m.mask, s.masks.size());
  }
  // The maps: the sun's depth, the cube's distances and its depth buffer.
  s.sun = make_texture(GL_TEXTURE_2D);
  glTextureStorage2D(s.sun.id(), 1, GL_DEPTH_COMPONENT32F, kSunMapSize, kSunMapSize);
  s.sun_fbo = make_framebuffer();
  glNamedFramebufferTexture(s.sun_fbo.id(), GL_DEPTH_ATTACHMENT, s.sun.id(), 0);
  glNamedFramebufferDrawBuffer(s.sun_fbo.id(), GL_NONE);
  s.cube = make_texture(GL_TEXTURE_CUBE_MAP);
  glTextureStorage2D(s.cube.id(), 1, GL_R32F, kCubeMapSize, kCubeMapSize);
  s.cube_depth = make_texture(GL_TEXTURE_2D);
  glTextureStorage2D(s.cube_depth.id(), 1, GL_DEPTH_COMPONENT32F, kCubeMapSize, kCubeMapSize);
  s.cube_fbo = make_framebuffer();
  glNamedFramebufferTextureLayer(s.cube_fbo.id(), GL_COLOR_ATTACHMENT0, s.cube.id(), 0, 0);
  glNamedFramebufferTexture(s.cube_fbo.id(), GL_DEPTH_ATTACHMENT, s.cube_depth.id(), 0);
  s.spot = make_texture(GL_TEXTURE_2D);
  glTextureStorage2D(s.spot.id(), 1, GL_R32F, kSpotMapSize, kSpotMapSize);
  s.spot_depth = make_texture(GL_TEXTURE_2D);
  glTextureStorage2D(s.spot_depth.id(), 1, GL_DEPTH_COMPONENT32F, kSpotMapSize, kSpotMapSize);
  s.spot_fbo = make_framebuffer();
  glNamedFramebufferTexture(s.spot_fbo.id(), GL_COLOR_ATTACHMENT0, s.spot.id(), 0);
  glNamedFramebufferTexture(s.spot_fbo.id(), GL_DEPTH_ATTACHMENT, s.spot_depth.id(), 0);
  for (const Name* t : {&s.sun, &s.cube, &s.spot}) {
    glTextureParameteri(t->id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(t->id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTextureParameteri(t->id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(t->id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  }
  s.bytes += uint64_t(kSunMapSize) * kSunMapSize * 4 + uint64_t(kCubeMapSize) * kCubeMapSize * 28;
  s.bytes += uint64_t(kSpotMapSize) * kSpotMapSize * 8;
  for (GLuint fbo : {s.sun_fbo.id(), s.cube_fbo.id(), s.spot_fbo.id()})
    if (glCheckNamedFramebufferStatus(fbo, GL_DRAW_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw_io(source, "the traced pass's shadow-map framebuffer is incomplete");
  check_gl("traced upload");
  const std::string head = glsl_header(GlslVersion::Gl450Core);
  s.caster = make_program(head + kCasterVs, head + proxy_caster_glsl() + kCasterFs,
                          "traced shadow caster");
  const std::string fs = head + light_glsl() + brdf_glsl() + proxy_shadow_glsl() + kTracedFs;
  s.prog = make_program(fullscreen_vs(), fs, "traced relight");
  glProgramUniform1f(s.prog.id(), s.loc(s.prog, "uNormalOffset"), kShadowNormalOffset);
  glProgramUniform1f(s.prog.id(), s.loc(s.prog, "uDepthBias"), kShadowDepthBias);
}

TracedPass::~TracedPass() = default;

bool uses_spot_map(const Light& l) {
  return l.type == LightType::Point && l.spot && !l.rect && l.cone.outer <= kMaxSpotMapAngle;
}

uint64_t TracedPass::texture_bytes() const {
  return impl_->bytes;
}
size_t TracedPass::triangles() const {
  return impl_->opaque_tris;
}
size_t TracedPass::masked_triangles() const {
  return impl_->masked_tris;
}

void TracedPass::prepare_point_map(const Light& light, GLuint prog, GLuint cube_unit,
                                   GLuint spot_unit) {
  Impl& s = *impl_;
  if (light.type == LightType::Directional)
    throw std::invalid_argument("TracedPass::prepare_point_map: a directional light");
  GLint vao = 0, fbo = 0;
  glGetIntegerv(GL_VERTEX_ARRAY_BINDING, &vao);
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &fbo);
  s.has_map = false;
  s.render_map(light);
  s.has_map = true, s.map_light = light;
  s.set_point_uniforms(prog, uses_spot_map(light));
  glBindTextureUnit(cube_unit, s.cube.id());
  glBindTextureUnit(spot_unit, s.spot.id());
  glBindVertexArray(GLuint(vao));
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, GLuint(fbo));
  check_gl("traced point-light map");
}

void TracedPass::draw(const Light& light, GLuint target) {
  Impl& s = *impl_;
  GLint vao = 0;
  glGetIntegerv(GL_VERTEX_ARRAY_BINDING, &vao);
  const bool spot_map = uses_spot_map(light);
  s.render_map(light);
  glProgramUniform1i(s.prog.id(), s.loc(s.prog, "uSpotMap"), spot_map ? 1 : 0);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, target);
  glViewport(0, 0, s.W, s.H);
  glBindVertexArray(GLuint(vao));
  const GLuint prog = s.prog.id();
  set_light_uniforms(prog, light);
  glEnable(GL_BLEND);
  glBlendEquation(GL_FUNC_ADD);
  glBlendFunc(GL_ONE, GL_ONE);
  glUseProgram(prog);
  glBindTextureUnit(0, s.surf.id());
  glBindTextureUnit(1, s.po.id());
  glBindTextureUnit(2, s.sun.id());
  glBindTextureUnit(3, s.cube.id());
  glBindTextureUnit(4, s.spot.id());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glDisable(GL_BLEND);
  check_gl("traced relight");
}

}  // namespace pano::gl
