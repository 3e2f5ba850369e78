// The near-field point-light model in OpenGL compute shaders (gl/nearfield_gl.hpp).
#include "panorelight/gl/nearfield_gl.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "panorelight/core/error.hpp"
#include "panorelight/gl/brdf_glsl.hpp"
#include "panorelight/gl/context.hpp"
#include "panorelight/gl/glsl_version.hpp"
#include "panorelight/gl/light_glsl.hpp"
#include "panorelight/gl/traced_gl.hpp"
#include "panorelight/gl/visibility_glsl.hpp"
#include "panorelight/relight/pointlight.hpp"

namespace pano::gl {

using json = nlohmann::ordered_json;

namespace {

constexpr int kGroup = 64;  // local size of every pass
// Per-pixel record of the pixel buffer (floats): P, shadow-ray origin, N, N_g, V, base colour,
// f0, specular, metallic, α², hit, ρ_d.
constexpr int kPixelStride = 28;
constexpr int kSampleStride = 9;  // cache light sample: origin, N, N_g

// What every pass shares: the invocation index and the record strides (visibility_glsl.hpp's
// shadow tests read the records).
const char* kCommon = R"(
layout(local_size_x = 64) in;
const int PS = 28;
const int LS = 9;
uint gid() { return gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * 64u; }
)";

// 1. The shadow cube: footprints (pass 0: nearest distance, pass 1: first id at it).
const char* kFootprint = R"(
layout(std430, binding = 0) buffer Depth { uint depth[]; };
layout(std430, binding = 1) buffer Ids { uint ids[]; };
layout(std430, binding = 2) readonly buffer Corners { float corner[]; };
layout(std430, binding = 3) readonly buffer Quads { uint quad[]; };  // first corner, count, id
layout(std430, binding = 4) readonly buffer Hidden { float hidden[]; };
layout(std430, binding = 5) readonly buffer HiddenIds { uint hidden_id[]; };
uniform uint uQuads;
uniform uint uHidden;
uniform int uPass;
void put(int f, int i0, int i1, int j0, int j1, float dmin, uint id) {
  uint bits = floatBitsToUint(dmin);
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      uint t = uint((f * uR + j) * uR + i);
      if (uPass == 0) {
        atomicMin(depth[t], bits);
      } else if (depth[t] == bits) {
        atomicMin(ids[t], id);
      }
    }
}
void footprint(vec3 cs[9], int nc, float dmin, uint id) {
  int faces = 0;
  for (int k = 0; k < nc; ++k) faces |= 1 << face_of(cs[k]);
  const float inf = uintBitsToFloat(0x7F800000u);
  for (int f = 0; f < 6; ++f) {
    if (((faces >> f) & 1) == 0) continue;
    float u0 = inf, u1 = -inf, v0 = inf, v1 = -inf;
    bool ok = true;
    for (int k = 0; k < nc && ok; ++k) {
      float u, v;
      ok = face_uv(cs[k], f, u, v);
      u0 = min(u0, u), u1 = max(u1, u), v0 = min(v0, v), v1 = max(v1, v);
    }
    if (!ok || u1 < -1.0 || u0 > 1.0 || v1 < -1.0 || v0 > 1.0) continue;
    put(f, tx(u0), tx(u1), tx(v0), tx(v1), dmin, id);
  }
}
void sphere_footprint(vec3 d, float r, float dmin, uint id) {
  int f = face_of(d);
  int a = f / 2;
  precise float m = (f & 1) != 0 ? -d[a] : d[a];
  float u, v;
  face_uv(d, f, u, v);
  precise float du = r * (1.0 + abs(u)) / (m - r);
  precise float dv = r * (1.0 + abs(v)) / (m - r);
  if (m > 2.0 * r && u - du >= -1.0 && u + du <= 1.0 && v - dv >= -1.0 && v + dv <= 1.0) {
    put(f, tx(u - du), tx(u + du), tx(v - dv), tx(v + dv), dmin, id);
    return;
  }
  vec3 cs[9];
  for (int i = 0; i < 8; ++i)
    cs[i] = d + r * vec3((i & 1) != 0 ? 1.0 : -1.0, (i & 2) != 0 ? 1.0 : -1.0,
                         (i & 4) != 0 ? 1.0 : -1.0);
  footprint(cs, 8, dmin, id);
}
void main() {
  uint k = gid();
  if (k >= uQuads + uHidden) return;
  vec3 cs[9];
  if (k < uQuads) {
    uint c0 = quad[3u * k];
    int nc = int(quad[3u * k + 1u]);
    precise float d2 = uintBitsToFloat(0x7F800000u);
    for (int i = 0; i < nc; ++i) {
      uint b = (c0 + uint(i)) * 3u;
      cs[i] = vec3(corner[b], corner[b + 1u], corner[b + 2u]) - uLightPos;
      d2 = min(d2, dot(cs[i], cs[i]));
    }
    footprint(cs, nc, sqrt(d2), quad[3u * k + 2u]);
  } else {
    uint h = k - uQuads;
    precise vec3 d = vec3(hidden[3u * h], hidden[3u * h + 1u], hidden[3u * h + 2u]) - uLightPos;
    precise float dist = length(d);
    if (!(dist > 2.0 * uBoxR)) return;
    sphere_footprint(d, uBoxR, dist - uBoxR, kSample | hidden_id[h]);
  }
}
)";

// 2. B₀ per cache cell; a sample's visibility from the shadow cube, or (a traced model's
// bounces) from the occluder proxy's map (proxy_shadow_glsl, the traced pass's: the cube or the
// spot map at texture units 1 and 2).
const char* kCubeSamples = R"(
uniform float uBias;
bool sample_lit(vec3 o, vec3 ng) { return point_lit(o, ng, uBias, uLightPos); }
)";
const char* kProxySamples = R"(
layout(binding = 1) uniform samplerCube uProxyCube;
layout(binding = 2) uniform sampler2D uProxySpot;
uniform int uSpotMap;
bool sample_lit(vec3 o, vec3 ng) {
  return uSpotMap != 0 ? spot_lit(uProxySpot, o, ng, uLightPos)
                       : cube_lit(uProxyCube, o, ng, uLightPos);
}
)";
const char* kCells = R"(
layout(std430, binding = 4) readonly buffer CellFirst { uint cell_first[]; };
layout(std430, binding = 5) readonly buffer Rho { float rho[]; };
layout(std430, binding = 6) writeonly buffer Total { float total[]; };  // Σ B_n, from B₀
layout(std430, binding = 7) writeonly buffer Cur { float cur[]; };      // the bounce's B_n
uniform uint uCells;
void main() {
  uint x = gid();
  if (x >= uCells) return;
  float sum = 0.0;
  // The bounds read once: llvmpipe (Mesa 22) miscompiled the count from a second read.
  uint k0 = cell_first[x], k1 = cell_first[x + 1u];
  for (uint k = k0; k < k1; ++k) {
    vec3 o = ls3(k, 0), n = ls3(k, 3), ng = ls3(k, 6);
    vec3 l;
    float dist, sc;
    if (!point_light_at(o, 0.0, l, dist, sc)) continue;
    if (!faces_light(n, ng, l) || !(sc > 0.0)) continue;
    if (sample_lit(o, ng)) sum += sc * dot(n, l);
  }
  float mean = sum / float(max(1u, k1 - k0));
  vec3 v = vec3(rho[3u * x], rho[3u * x + 1u], rho[3u * x + 2u]) * uColor * mean;
  total[3u * x] = v.x, total[3u * x + 1u] = v.y, total[3u * x + 2u] = v.z;
  cur[3u * x] = v.x, cur[3u * x + 1u] = v.y, cur[3u * x + 2u] = v.z;
}
)";

// 3. y = A·x per row (RGB); with uBounce: y = ρ·(A·x) and total += y.
const char* kCsr = R"(
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer U { uint u[]; };  // row starts, then column indices
layout(std430, binding = 1) readonly buffer Wt { float w[]; };
layout(std430, binding = 2) readonly buffer X { float x[]; };
layout(std430, binding = 3) writeonly buffer Y { float y[]; };
layout(std430, binding = 4) readonly buffer Rho { float rho[]; };
layout(std430, binding = 5) buffer Total { float total[]; };
uniform uint uRows;
uniform uint uIdx;  // where the column indices start in u
uniform int uBounce;
void main() {
  uint r = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * 64u;
  if (r >= uRows) return;
  vec3 acc = vec3(0.0);
  for (uint k = u[r]; k < u[r + 1u]; ++k) {
    uint i = u[uIdx + k];
    acc += w[k] * vec3(x[3u * i], x[3u * i + 1u], x[3u * i + 2u]);
  }
  if (uBounce != 0) {
    acc *= vec3(rho[3u * r], rho[3u * r + 1u], rho[3u * r + 2u]);
    total[3u * r] += acc.x, total[3u * r + 1u] += acc.y, total[3u * r + 2u] += acc.z;
  }
  y[3u * r] = acc.x, y[3u * r + 1u] = acc.y, y[3u * r + 2u] = acc.z;
}
)";

// 4. Per pixel: direct + indirect + emissive.
const char* kPixels = R"(
layout(std430, binding = 4) readonly buffer U { uint u[]; };  // interpolation: starts, indices
layout(std430, binding = 5) readonly buffer Wt { float w[]; };
layout(std430, binding = 6) readonly buffer G { float gathered[]; };
layout(rgba32f, binding = 0) uniform writeonly image2D uOut;
layout(binding = 0) uniform sampler2D uEmissive;
uniform int uH;
uniform uint uIdx;
uniform int uGi;
uniform int uDirect;  // 0: the bounces only (a traced model's point lights: gl/traced_gl.hpp)
// shading.hpp brdf_cos of pixel p's stored parameters (gl/brdf_glsl.hpp).
vec3 brdf_cos(uint p, vec3 n, vec3 v, vec3 l) {
  uint b = p * uint(PS);
  return brdf_cos_of(px3(p, 15), px3(p, 18), px[b + 21u], px[b + 22u], px[b + 23u], n, v, l);
}
void main() {
  uint p = gid();
  if (p >= uint(uW * uH)) return;
  uint b = p * uint(PS);
  vec3 rgb = vec3(0.0);
  vec3 l;
  float dist, sc;
  if (uDirect != 0 && px[b + 24u] > 0.5 && point_light_at(px3(p, 3), 1e-6, l, dist, sc)) {
    vec3 n = px3(p, 6);
    if (sc > 0.0 && faces_light(n, px3(p, 9), l) && pixel_lit(p, uLightPos))
      rgb = brdf_cos(p, n, px3(p, 12), l) * uColor * sc;
  }
  if (uGi != 0) {
    vec3 acc = vec3(0.0);
    for (uint k = u[p]; k < u[p + 1u]; ++k) {
      uint i = u[uIdx + k];
      acc += w[k] * vec3(gathered[3u * i], gathered[3u * i + 1u], gathered[3u * i + 2u]);
    }
    rgb += px3(p, 25) * acc;
  }
  ivec2 xy = ivec2(int(p % uint(uW)), int(p / uint(uW)));
  imageStore(uOut, xy, vec4(rgb + texelFetch(uEmissive, xy, 0).rgb, 1.0));
}
)";

struct GpuCsr {
  Name u, w;
  uint32_t rows = 0, idx_offset = 0;
};

template <class T>
Name buffer_of(const std::vector<T>& v, uint64_t& bytes) {
  bytes += v.size() * sizeof(T);
  return make_buffer(v.size() * sizeof(T), v.data());
}

std::vector<float> floats_of(const std::vector<glm::vec3>& v) {
  std::vector<float> f(v.size() * 3);
  for (size_t i = 0; i < v.size(); ++i)
    f[i * 3] = v[i].x, f[i * 3 + 1] = v[i].y, f[i * 3 + 2] = v[i].z;
  return f;
}

GpuCsr upload_csr(const CsrOperator& o, uint64_t& bytes) {
  GpuCsr g;
  g.rows = uint32_t(o.rows());
  g.idx_offset = uint32_t(o.start.size());
  std::vector<uint32_t> u = o.start;
  u.insert(u.end(), o.idx.begin(), o.idx.end());
  g.u = buffer_of(u, bytes);
  g.w = buffer_of(o.w, bytes);
  return g;
}

// Invocations for n items: at most 65535 groups along x, the rest along y.
void dispatch(size_t n) {
  const size_t groups = std::max<size_t>(1, (n + kGroup - 1) / kGroup);
  const size_t gx = std::min<size_t>(groups, 65535), gy = (groups + gx - 1) / gx;
  glDispatchCompute(GLuint(gx), GLuint(gy), 1);
}

GLint loc(const Name& p, const char* name) {
  return glGetUniformLocation(p.id(), name);
}

}  // namespace

struct NearFieldPass::Impl {
  const PointLightRelighter* cpu = nullptr;
  int W = 0, H = 0, R = 0;
  float box_r = 0;
  uint32_t quads = 0, hidden = 0;
  bool gi = false;
  uint64_t bytes = 0;
  Name depth, ids, px, ls, corner, quad, hidden_pos, hidden_id;
  // GI
  Name cell_first, rho, total, cur, next, gathered, scratch;
  GpuCsr transport, gather, interp;
  std::vector<GpuCsr> levels;
  uint32_t cells = 0, samples = 0, ls_count = 0;
  int bounces = 0;
  float bias = 0;
  Name footprint_prog, cells_prog, cells_proxy_prog, csr_prog, pixels_prog;

  void common_uniforms(const Name& p) const {
    glProgramUniform1i(p.id(), loc(p, "uR"), R);
    glProgramUniform1i(p.id(), loc(p, "uW"), W);
    const glm::vec3 e(cpu->maps().eye);
    glProgramUniform3f(p.id(), loc(p, "uEye"), e.x, e.y, e.z);
    glProgramUniform1f(p.id(), loc(p, "uBoxR"), box_r);
  }
  // y = A·x (bounce: y = ρ·A·x, total += y).
  void csr(const GpuCsr& a, const Name& x, const Name& y, bool bounce) const {
    glUseProgram(csr_prog.id());
    glProgramUniform1ui(csr_prog.id(), loc(csr_prog, "uRows"), a.rows);
    glProgramUniform1ui(csr_prog.id(), loc(csr_prog, "uIdx"), a.idx_offset);
    glProgramUniform1i(csr_prog.id(), loc(csr_prog, "uBounce"), bounce ? 1 : 0);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, a.u.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, a.w.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, x.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, y.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, rho.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, total.id());
    dispatch(a.rows);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  }
};

NearFieldPass::NearFieldPass(const PointLightRelighter& cpu) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.cpu = &cpu;
  const PointLightMaps& pm = cpu.maps();
  const PointLightRelighter::Occluders& o = cpu.occluders();
  m.W = pm.width, m.H = pm.height;
  m.R = std::max(8, cpu.options().face);
  m.box_r = cpu.hidden_radius();
  m.quads = uint32_t(o.pixel.size());
  m.hidden = uint32_t(o.hidden.size());
  // Pixels.
  const size_t P = pm.count();
  std::vector<float> px(P * kPixelStride, 0.0f);
  for (size_t p = 0; p < P; ++p) {
    float* r = &px[p * kPixelStride];
    auto put = [&](int at, const glm::vec3& v) { r[at] = v.x, r[at + 1] = v.y, r[at + 2] = v.z; };
    put(0, pm.pos[p]), put(3, pm.origin[p]), put(6, pm.n[p]), put(9, pm.ng[p]), put(12, pm.v[p]);
    put(15, pm.brdf[p].base_color), put(18, pm.brdf[p].f0);
    r[21] = pm.brdf[p].specular, r[22] = pm.brdf[p].metallic, r[23] = pm.brdf[p].alpha2;
    r[24] = pm.hit[p] ? 1.0f : 0.0f;
    if (pm.indirect) put(25, pm.indirect->pixel_rho[p]);
  }
  GLint max_block = 0;
  glGetIntegerv(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &max_block);
  auto fits = [&](uint64_t b, const char* what) {
    if (b > uint64_t(uint32_t(max_block)))
      throw_io("OpenGL", "the near-field {} ({} bytes) exceeds the storage-block limit {}", what, b,
               max_block);
  };
  fits(px.size() * 4, "pixel buffer");
  m.px = buffer_of(px, m.bytes);
  const size_t texels = size_t(6) * size_t(m.R) * size_t(m.R);
  fits(texels * 4, "shadow cube");
  m.depth = make_buffer(texels * 4);
  m.ids = make_buffer(texels * 4);
  m.bytes += texels * 8;
  fits(o.corner.size() * 12, "occluder corners");
  m.corner = buffer_of(floats_of(o.corner), m.bytes);
  std::vector<uint32_t> quad(o.pixel.size() * 3);
  for (size_t q = 0; q < o.pixel.size(); ++q)
    quad[q * 3] = o.first[q], quad[q * 3 + 1] = uint32_t(o.corners(q)),
             quad[q * 3 + 2] = o.pixel[q];
  m.quad = buffer_of(quad, m.bytes);
  m.hidden_pos = buffer_of(floats_of(o.hidden), m.bytes);
  m.hidden_id = buffer_of(o.hidden_id, m.bytes);
  // GI operators.
  if (pm.indirect) {
    const IndirectOperator& g = *pm.indirect;
    m.gi = true;
    m.bounces = g.bounces;
    m.bias = float(0.5 * g.cell);
    m.cells = uint32_t(g.org.size());
    m.samples = uint32_t(g.sample_pixel.size());
    m.ls_count = uint32_t(g.ls_org.size());
    std::vector<float> ls(g.ls_org.size() * kSampleStride);
    for (size_t i = 0; i < g.ls_org.size(); ++i) {
      float* r = &ls[i * kSampleStride];
      const glm::vec3* v[3] = {&g.ls_org[i], &g.ls_n[i], &g.ls_ng[i]};
      for (int k = 0; k < 3; ++k)
        r[k * 3] = v[k]->x, r[k * 3 + 1] = v[k]->y, r[k * 3 + 2] = v[k]->z;
    }
    fits(ls.size() * 4, "cache samples");
    m.ls = buffer_of(ls, m.bytes);
    m.cell_first = buffer_of(g.cell_first, m.bytes);
    m.rho = buffer_of(floats_of(g.rho), m.bytes);
    const size_t c3 = size_t(m.cells) * 12, s3 = size_t(m.samples) * 12;
    m.total = make_buffer(c3), m.cur = make_buffer(c3), m.next = make_buffer(c3);
    m.gathered = make_buffer(s3), m.scratch = make_buffer(s3);
    m.bytes += 3 * c3 + 2 * s3;
    for (const CsrOperator* c : {&g.transport, &g.gather, &g.interp})
      fits((c->start.size() + c->idx.size()) * 4, "GI operator");
    if (g.bounces >= 2) m.transport = upload_csr(g.transport, m.bytes);
    m.gather = upload_csr(g.gather, m.bytes);
    for (const CsrOperator& L : g.levels) m.levels.push_back(upload_csr(L, m.bytes));
    m.interp = upload_csr(g.interp, m.bytes);
  } else {
    m.ls = make_buffer(4);
  }
  const std::string version = glsl_header(GlslVersion::Gl450Core);
  const std::string head = version + kCommon + shadow_cube_glsl() + light_glsl();
  m.footprint_prog = make_compute_program(head + kFootprint, "near-field shadow cube");
  const std::string tests = head + shadow_test_glsl();
  m.pixels_prog = make_compute_program(tests + brdf_glsl() + kPixels, "near-field pixels");
  if (m.gi) {
    m.cells_prog = make_compute_program(tests + kCubeSamples + kCells, "near-field cache");
    m.cells_proxy_prog = make_compute_program(tests + proxy_shadow_glsl() + kProxySamples + kCells,
                                              "near-field cache (proxy)");
    m.csr_prog = make_compute_program(version + kCsr, "GI operator");
  }
  for (const Name* p : {&m.footprint_prog, &m.pixels_prog, &m.cells_prog, &m.cells_proxy_prog})
    if (p->id()) m.common_uniforms(*p);
  check_gl("near-field set-up");
}

NearFieldPass::~NearFieldPass() = default;

uint64_t NearFieldPass::buffer_bytes() const {
  return impl_->bytes;
}

json NearFieldPass::describe() const {
  json d = impl_->cpu->describe();
  d["gl"] = "compute shaders (gl/nearfield_gl.hpp)";
  return d;
}

void NearFieldPass::draw(const Light& light, GLuint target, GLuint emissive, bool direct,
                         TracedPass* proxy) {
  Impl& m = *impl_;
  if (light.type == LightType::Directional)
    throw std::invalid_argument("NearFieldPass: a directional light");
  if (proxy && direct)
    throw std::invalid_argument("NearFieldPass: the proxy shadows the bounces only");
  const glm::vec3 s(light.position);
  // 1. The shadow cube (not read when the proxy shadows the cache and no direct light is drawn).
  if (!proxy) {
    const GLuint inf = 0x7F800000u, none = PointLightRelighter::kNoOccluder;
    glClearNamedBufferData(m.depth.id(), GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &inf);
    glClearNamedBufferData(m.ids.id(), GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &none);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    const Name& fp = m.footprint_prog;
    glUseProgram(fp.id());
    glProgramUniform1ui(fp.id(), loc(fp, "uQuads"), m.quads);
    glProgramUniform1ui(fp.id(), loc(fp, "uHidden"), m.hidden);
    glProgramUniform3f(fp.id(), loc(fp, "uLightPos"), s.x, s.y, s.z);
    const GLuint bufs[6] = {m.depth.id(), m.ids.id(),        m.corner.id(),
                            m.quad.id(),  m.hidden_pos.id(), m.hidden_id.id()};
    for (GLuint i = 0; i < 6; ++i) glBindBufferBase(GL_SHADER_STORAGE_BUFFER, i, bufs[i]);
    for (int pass = 0; pass < 2; ++pass) {
      glProgramUniform1i(fp.id(), loc(fp, "uPass"), pass);
      dispatch(size_t(m.quads) + m.hidden);
      glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    }
  }
  auto bind_tests = [&]() {
    const GLuint t[4] = {m.depth.id(), m.ids.id(), m.px.id(), m.ls.id()};
    for (GLuint i = 0; i < 4; ++i) glBindBufferBase(GL_SHADER_STORAGE_BUFFER, i, t[i]);
  };
  // 2-3. The cache and the operators.
  if (m.gi) {
    const Name& cp = proxy ? m.cells_proxy_prog : m.cells_prog;
    if (proxy) proxy->prepare_point_map(light, cp.id(), 1, 2);
    set_light_uniforms(cp.id(), light);
    glProgramUniform1ui(cp.id(), loc(cp, "uCells"), m.cells);
    glProgramUniform1f(cp.id(), loc(cp, "uBias"), m.bias);
    glUseProgram(cp.id());
    bind_tests();
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, m.cell_first.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, m.rho.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 6, m.total.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 7, m.cur.id());
    dispatch(m.cells);  // total = cur = B₀
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    Name* cur = &m.cur;
    Name* next = &m.next;
    for (int b = 1; b < m.bounces; ++b) {
      m.csr(m.transport, *cur, *next, true);
      std::swap(cur, next);
    }
    m.csr(m.gather, m.total, m.gathered, false);
    Name* g = &m.gathered;
    Name* f = &m.scratch;
    for (const GpuCsr& L : m.levels) {
      m.csr(L, *g, *f, false);
      std::swap(g, f);
    }
    // The pixel pass reads binding 6.
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 6, g->id());
  }
  // 4. The pixels.
  const Name& pp = m.pixels_prog;
  set_light_uniforms(pp.id(), light);
  glProgramUniform1i(pp.id(), loc(pp, "uH"), m.H);
  glProgramUniform1i(pp.id(), loc(pp, "uGi"), m.gi ? 1 : 0);
  glProgramUniform1i(pp.id(), loc(pp, "uDirect"), direct ? 1 : 0);
  glProgramUniform1ui(pp.id(), loc(pp, "uIdx"), m.gi ? m.interp.idx_offset : 0u);
  glUseProgram(pp.id());
  bind_tests();
  if (m.gi) {
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, m.interp.u.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, m.interp.w.id());
  } else {
    for (GLuint i = 4; i < 7; ++i) glBindBufferBase(GL_SHADER_STORAGE_BUFFER, i, m.ls.id());
  }
  glBindImageTexture(0, target, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32F);
  glBindTextureUnit(0, emissive);
  dispatch(size_t(m.W) * size_t(m.H));
  glMemoryBarrier(GL_FRAMEBUFFER_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT |
                  GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT);
  check_gl("near-field relight");
}

}  // namespace pano::gl
