// The near-field point-light model's relight (pointlight.hpp): per frame the shadow map, the
// cache samples' light and the pixels' direct and indirect light.
#include "panorelight/relight/pointlight.hpp"

#include <fmt/format.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include <immintrin.h>
#include <tbb/cache_aligned_allocator.h>

#include "panorelight/bake/bake.hpp"
#include "panorelight/bake/gi.hpp"
#include "panorelight/bake/raytrace.hpp"
#include "panorelight/core/blob.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/parallel.hpp"
#include "panorelight/math/lanes_x8.hpp"
#include "panorelight/relight/cube_face.hpp"
#include "panorelight/relight/proxy_shadows.hpp"
#include "panorelight/shade/brdf.hpp"
#include "panorelight/shade/light_at.hpp"

#include "nearfield_cube.hpp"
#include "shadow_test.hpp"

namespace pano {

using json = nlohmann::ordered_json;
using namespace nearfield;

namespace {

// A hidden sample's box half-size, in cells (samples lie about half a cell apart). Measured on
// the attic's 7 held-out point lights (mean sRGB PSNR): 0 (points) 29.7 dB, 0.15 31.8, 0.2 31.6,
// 0.25 31.1, 0.35 29.8, 0.5 28.2 dB — larger boxes close more gaps in hidden occluders but
// fatten every shadow they cast; 0.2 has the lowest mean relative RMSE (0.107).
constexpr double kHiddenRadius = 0.2;

}  // namespace

// The cache light samples a frame tests (IndirectOperator::plan's b0_samples, or all), in that
// order as lanes: index, point, shading and geometric normal, each coordinate its own array.
struct PointLightRelighter::Samples {
  std::vector<uint32_t> index;
  std::array<std::vector<float>, 3> org, n, ng;
  size_t size() const { return index.size(); }
  uint64_t bytes() const { return size() * (sizeof(uint32_t) + 9 * sizeof(float)); }
};

// The pixels' BRDF inputs as BrdfLanes, one per block of kLanes pixels (l unused: each frame's
// L comes apart), for the 8-wide pixel pass: no per-lane gathers of the lit pixels.
struct PointLightRelighter::Pixels {
  std::vector<BrdfLanes> block;
  uint64_t bytes() const { return block.size() * sizeof(BrdfLanes); }
};

PointLightRelighter::PointLightRelighter(PointLightMaps maps, ShadowOptions opt)
    : m_(std::move(maps)), opt_(opt) {
  {
    auto px = std::make_shared<Pixels>();
    const size_t P = m_.count();
    px->block.resize((P + kLanes - 1) / kLanes);
    const BrdfParams none{};
    for (size_t p = 0; p < px->block.size() * kLanes; ++p) {
      BrdfLanes& b = px->block[p / kLanes];
      if (p < P)
        b.set(int(p % kLanes), m_.brdf[p], m_.n[p], m_.v[p], glm::vec3(0.0f));
      else  // finite values, never used
        b.set(int(p % kLanes), none, glm::vec3(0, 0, 1), glm::vec3(0, 0, 1), glm::vec3(0.0f));
    }
    pixels_ = std::move(px);
  }
  auto o = std::make_shared<Occluders>();
  build_quads(m_, opt_.continuity, *o);
  hidden_r_ = o->hidden.empty() ? 0.0f : float(kHiddenRadius * m_.indirect->cell);
  occ_ = std::move(o);
  if (const auto& g = m_.indirect) {
    auto sm = std::make_shared<Samples>();
    const size_t n = g->planned ? g->b0_samples.size() : g->ls_org.size();
    sm->index.resize(n);
    for (int k = 0; k < 3; ++k) sm->org[k].resize(n), sm->n[k].resize(n), sm->ng[k].resize(n);
    for (size_t j = 0; j < n; ++j) {
      const uint32_t i = g->planned ? g->b0_samples[j] : uint32_t(j);
      sm->index[j] = i;
      for (int k = 0; k < 3; ++k) {
        sm->org[size_t(k)][j] = g->ls_org[i][k];
        sm->n[size_t(k)][j] = g->ls_n[i][k];
        sm->ng[size_t(k)][j] = g->ls_ng[i][k];
      }
    }
    samples_ = std::move(sm);
  }
}

namespace {

using Samples = PointLightRelighter::Samples;
using Pixels = PointLightRelighter::Pixels;
using Cube = PointLightRelighter::Cube;
constexpr size_t kSampleBlock = 1024;  // cache samples per parallel task
constexpr size_t kTask = 64;           // blocks of kLanes pixels per parallel task

// One task's cache samples [b, e) of the listed ones facing the light: their sample index
// (at), texel (tex, kNoQuad where not lit) and unshadowed value sc·(N·L), the texels prefetched
// (the lookups are random reads into the cube). `x8`: 8 at a time from the samples' lanes
// (a plain point light's cube).
void face_samples(const IndirectOperator& g, const Samples* sm, const LightFrame& f, const Cube& c,
                  size_t b, size_t e, bool x8, uint32_t* tex, uint32_t* at, float* unshadowed) {
  size_t j = b;
  if (x8) {
    const Vec3<F8> s(c.s);
    for (; j + 8 <= e; j += 8) {
      const Vec3<F8> o(F8::load(&sm->org[0][j]), F8::load(&sm->org[1][j]),
                       F8::load(&sm->org[2][j]));
      const Vec3<F8> n(F8::load(&sm->n[0][j]), F8::load(&sm->n[1][j]), F8::load(&sm->n[2][j]));
      const Vec3<F8> ng(F8::load(&sm->ng[0][j]), F8::load(&sm->ng[1][j]), F8::load(&sm->ng[2][j]));
      const LightAt<F8> a = light_at(f, o, 0.0f);
      const M8 ok = facing(a, n, ng);
      const Vec3<F8> d = o - s;  // Cube::locate's x − s
      const __m256 dv[3] = {d.x.v, d.y.v, d.z.v};
      std::memcpy(&at[j - b], &sm->index[j], 8 * sizeof(uint32_t));
      _mm256_storeu_si256(
          reinterpret_cast<__m256i*>(&tex[j - b]),
          _mm256_blendv_epi8(_mm256_set1_epi32(int32_t(kNoQuad)), cube_texel_x8(dv, c.R, c.pitch),
                             _mm256_castps_si256(ok.v)));
      (a.scale * dot(n, a.l)).store(&unshadowed[j - b]);
      for (unsigned bits = bits_of(ok); bits; bits &= bits - 1)
        __builtin_prefetch(&c.texels[tex[j - b + size_t(__builtin_ctz(bits))]]);
    }
  }
  for (; j < e; ++j) {
    const size_t i = g.planned ? g.b0_samples[j] : j;
    at[j - b] = uint32_t(i);
    tex[j - b] = kNoQuad;
    const LightAt<float> a = light_at(f, g.ls_org[i], 0.0f);
    if (!facing(a, g.ls_n[i], g.ls_ng[i])) continue;
    tex[j - b] = uint32_t(c.locate(g.ls_org[i]));
    unshadowed[j - b] = a.scale * dot(g.ls_n[i], a.l);
    __builtin_prefetch(&c.texels[tex[j - b]]);
  }
}

// The shadow tests of face_samples' samples: val[sample] = its unshadowed value where lit, else
// 0. `x8`: 8 at a time (entry_leaves_lit_x8) where the cube allows it.
void shadow_samples(const PointLightMaps& m, const Samples* sm, const Cube& c, size_t b, size_t e,
                    bool x8, const uint32_t* tex, const uint32_t* at, const float* unshadowed,
                    std::vector<float>& val) {
  const IndirectOperator& g = *m.indirect;
  const float bias = float(0.5 * g.cell);
  // The nearest occluders' points are random reads too: fetched a pass ahead of the tests.
  for (size_t k = 0; k < e - b; ++k)
    if (tex[k] != kNoQuad) prefetch_occluder(m, c.texels[tex[k]].id);
  size_t k0 = 0;
  if (x8 && lit_x8_fits(m, c)) {
    const __m256 slack = _mm256_set1_ps(bias);
    for (; k0 + 8 <= e - b; k0 += 8) {
      const __m256i t = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(&tex[k0]));
      const __m256i want = _mm256_xor_si256(
          _mm256_cmpeq_epi32(t, _mm256_set1_epi32(int32_t(kNoQuad))), _mm256_set1_epi32(-1));
      __m256i q;
      __m256 depth, x[3], ng[3];
      texel_entries_x8(c, t, want, q, depth);
      for (size_t d = 0; d < 3; ++d) {
        x[d] = _mm256_loadu_ps(&sm->org[d][b + k0]);
        ng[d] = _mm256_loadu_ps(&sm->ng[d][b + k0]);
      }
      const unsigned lit = entry_leaves_lit_x8(m, c, q, depth, x, ng, slack, want);
      for (size_t i = 0; i < 8; ++i) val[at[k0 + i]] = (lit >> i & 1) ? unshadowed[k0 + i] : 0.0f;
    }
  }
  for (size_t k = k0; k < e - b; ++k) {
    const size_t i = at[k];
    val[i] = tex[k] != kNoQuad && entry_leaves_lit(m, c, tex[k], g.ls_org[i], g.ls_ng[i],
                                                   c.dist(g.ls_org[i]), bias)
                 ? unshadowed[k]
                 : 0.0f;
  }
}

// The indirect light of a frame up to the gathered cache values: the listed cache samples' light
// (the others stay 0), B₀ and the operator.
const RgbVector& light_cache(const PointLightMaps& m, const Samples* sm, const LightFrame& f,
                             const Cube& c, bool simd, FrameScratch& w) {
  const IndirectOperator& g = *m.indirect;
  const size_t L = g.ls_org.size();
  // Every listed sample is written below; the others are 0 from here on.
  if (w.val.size() != L) w.val.assign(L, 0.0f);
  const size_t n = g.planned ? g.b0_samples.size() : L;
  const bool x8 = simd && sm && sm->size() == n;
  parallel_blocks(n, kSampleBlock, [&](size_t b, size_t e) {
    uint32_t tex[kSampleBlock], at[kSampleBlock];
    float unshadowed[kSampleBlock];
    face_samples(g, sm, f, c, b, e, x8, tex, at, unshadowed);
    shadow_samples(m, sm, c, b, e, x8, tex, at, unshadowed, w.val);
  });
  g.cache_b0(w.val, glm::vec3(f.light->color), w.b0);
  return g.gather_cache(w.b0, w.gather);
}

// Prefetches pixel p's shadow lookups (random reads into the cube, then into the occluder's
// point): the texel 64 pixels ahead, its occluder's point 32 ahead.
inline void prefetch_pixel(const PointLightMaps& m, const Cube& c, size_t p) {
  const size_t P = m.count();
  if (p + 64 < P) __builtin_prefetch(&c.texels[c.pixel_texel[p + 64]]);
  if (p + 32 < P) prefetch_occluder(m, c.texels[c.pixel_texel[p + 32]].id);
}

// The pixels [q0, q1) (q1 − q0 a multiple of 8 from q0) lit by a plain point light, 8 at a time,
// shaded in place into rgb (the task's light in the accumulator's layout): brdf_cos · colour ·
// scale where lit, 0 elsewhere.
void shade_pixels_x8(const PointLightMaps& m, const Pixels& px, const LightFrame& f, const Cube& c,
                     size_t q0, size_t q1, float* rgb) {
  const bool lit_x8 = lit_x8_fits(m, c);
  const Vec3<F8> col(glm::vec3(f.light->color));
  for (size_t p0 = q0; p0 < q1; p0 += 8) {
    for (size_t i = 0; i < 8; ++i) prefetch_pixel(m, c, p0 + i);
    uint64_t hits;
    std::memcpy(&hits, &m.hit[p0], 8);
    if (!hits) continue;
    __m256 o[3], nn[3], ng[3];
    load_vec3x8(&m.origin[p0], o);
    load_vec3x8(&m.n[p0], nn);
    load_vec3x8(&m.ng[p0], ng);
    const LightAt<F8> a = light_at(f, Vec3<F8>(o[0], o[1], o[2]), 1e-6f);
    const M8 hit{_mm256_castsi256_ps(_mm256_cmpgt_epi32(
        _mm256_cvtepu8_epi32(_mm_cvtsi64_si128(int64_t(hits))), _mm256_setzero_si256()))};
    unsigned bits =
        bits_of(hit & facing(a, Vec3<F8>(nn[0], nn[1], nn[2]), Vec3<F8>(ng[0], ng[1], ng[2])));
    if (!bits) continue;
    unsigned shown = 0;
    if (lit_x8)
      shown = pixel_lit_x8(m, c, p0, bits);
    else
      for (; bits; bits &= bits - 1) {
        const int i = __builtin_ctz(bits);
        if (pixel_lit(m, c, p0 + size_t(i))) shown |= 1u << i;
      }
    if (!shown) continue;
    const Vec3<F8> v = brdf_cos(px.block[p0 / kLanes], a.l);
    const M8 on = mask_of_bits(shown);
    float* r = &rgb[(p0 - q0) / kLanes * 3 * kLanes];
    for (int ch = 0; ch < 3; ++ch)
      _mm256_store_ps(r + ch * kLanes, keep(on, v[ch] * col[ch] * a.scale).v);
  }
}

// The pixels [p0, q1) one at a time: the lit ones (facing the light, unshadowed) shaded 8 at a
// time from a list, brdf_cos · colour · scale, into rgb (task origin q0).
void shade_pixels(const PointLightMaps& m, const LightFrame& f, const Cube& c, size_t q0, size_t p0,
                  size_t q1, float* rgb) {
  uint32_t lit[kTask * kLanes];
  glm::vec3 lit_l[kTask * kLanes];
  float lit_sc[kTask * kLanes];
  size_t nlit = 0;
  for (size_t p = p0; p < q1; ++p) {
    prefetch_pixel(m, c, p);
    if (!m.hit[p]) continue;
    const LightAt<float> a = light_at(f, m.origin[p], 1e-6f);
    if (!facing(a, m.n[p], m.ng[p]) || !pixel_lit(m, c, p)) continue;
    lit[nlit] = uint32_t(p), lit_l[nlit] = a.l, lit_sc[nlit++] = a.scale;
  }
  const glm::vec3 col(f.light->color);
  auto at = [q0](size_t p, size_t ch) {
    const size_t i = p - q0;
    return (i / kLanes * 3 + ch) * kLanes + i % kLanes;
  };
  BrdfLanes in;
  float out[3][8];
  for (size_t k0 = 0; k0 < nlit; k0 += 8) {
    const int n = int(std::min<size_t>(8, nlit - k0));
    for (int i = 0; i < 8; ++i) {
      const size_t k = k0 + size_t(std::min(i, n - 1));  // spare lanes repeat the last
      in.set(i, m.brdf[lit[k]], m.n[lit[k]], m.v[lit[k]], lit_l[k]);
    }
    store3(brdf_cos(in), out);
    for (int i = 0; i < n; ++i)
      for (size_t ch = 0; ch < 3; ++ch)
        rgb[at(lit[k0 + size_t(i)], ch)] = out[ch][i] * col[ch] * lit_sc[k0 + size_t(i)];
  }
}

// Pixels [0, P) in tasks of kTask blocks of kLanes: shade(q0, q1, rgb) fills a zeroed
// interleaved RGB buffer of the task's pixels [q0, q1), which is then added into the
// accumulator (the padding lanes of its last block add 0).
template <class Shade>
void add_pixel_blocks(RelightAccum& acc, size_t P, const Shade& shade) {
  parallel_blocks(acc.blocks, kTask, [&](size_t b, size_t e) {
    const size_t q0 = b * kLanes, q1 = std::min(P, e * kLanes);
    if (q0 >= q1) return;
    alignas(32) float rgb[3 * kTask * kLanes];
    const size_t nv = 3 * (e - b) * kLanes;
    std::fill(rgb, rgb + nv, 0.0f);
    shade(q0, q1, rgb);
    float* dst = &acc.v[b * 3 * kLanes];
    for (size_t i = 0; i < nv; ++i) dst[i] += rgb[i];
  });
}

}  // namespace

void PointLightRelighter::add(const Light& light, RelightAccum& acc, PointLightTimes* times,
                              bool direct) const {
  using clock = std::chrono::steady_clock;
  auto t0 = clock::now();
  if (acc.width != m_.width || acc.height != m_.height)
    throw std::invalid_argument("PointLightRelighter: accumulator size");
  const LightFrame f(light);
  // The 8-wide passes (ShadowOptions::simd) for the plain point light.
  const bool simd = opt_.simd && f.plain;
  thread_local FrameScratch scratch;
  if (f.directional)
    build_ortho(m_, *occ_, opt_.ortho,
                hidden_r_ > 0 ? float(opt_.ortho_hidden * m_.indirect->cell) : 0.0f, f.dir,
                scratch);
  else
    build_cube(m_, *occ_, opt_.face, hidden_r_, f.pos, opt_.simd, scratch);
  const Cube& c = scratch.cube;
  auto t1 = clock::now();
  // Indirect first (its gathered samples), then direct + indirect per pixel in one pass.
  const IndirectOperator* g = m_.indirect ? &*m_.indirect : nullptr;
  const RgbVector* gathered = g ? &light_cache(m_, samples_.get(), f, c, simd, scratch) : nullptr;
  auto t2 = clock::now();
  add_pixel_blocks(acc, m_.count(), [&](size_t q0, size_t q1, float* rgb) {
    // The lit pixels: 8 at a time shaded in place (the plain point light), the rest one at a
    // time; then the indirect light.
    const size_t p0 = simd ? q0 + (q1 - q0) / 8 * 8 : q0;
    if (direct && simd) shade_pixels_x8(m_, *pixels_, f, c, q0, p0, rgb);
    if (direct) shade_pixels(m_, f, c, q0, p0, q1, rgb);
    if (g) g->add_range(*gathered, q0, q1, rgb, kLanes);
  });
  if (times) {
    auto sec = [](clock::duration d) { return std::chrono::duration<double>(d).count(); };
    times->cube = sec(t1 - t0);
    times->indirect = sec(t2 - t1);
    times->pixels = sec(clock::now() - t2);
  }
}

void PointLightRelighter::add_indirect(const Light& light, const ProxyShadows& proxy,
                                       RelightAccum& acc) const {
  if (acc.width != m_.width || acc.height != m_.height)
    throw std::invalid_argument("PointLightRelighter: accumulator size");
  if (!m_.indirect) return;
  const IndirectOperator& g = *m_.indirect;
  const LightFrame f(light);
  thread_local FrameScratch scratch;
  FrameScratch& w = scratch;  // this thread's, shared with the tasks below
  const size_t L = g.ls_org.size(), n = g.planned ? g.b0_samples.size() : L;
  w.val.assign(L, 0.0f);
  const F8 inf(std::numeric_limits<float>::infinity()), shorten(1.0f - 1e-4f);
  parallel_blocks((n + 7) / 8, kSampleBlock / 8, [&](size_t b0, size_t b1) {
    for (size_t b = b0; b < b1; ++b) {
      alignas(32) float c[9][8] = {};
      uint32_t at[8];
      int cnt = 0;
      for (size_t j = b * 8; j < std::min(n, b * 8 + 8); ++j, ++cnt) {
        const size_t i = g.planned ? g.b0_samples[j] : j;
        at[cnt] = uint32_t(i);
        for (int d = 0; d < 3; ++d)
          c[d][cnt] = g.ls_org[i][d], c[3 + d][cnt] = g.ls_n[i][d], c[6 + d][cnt] = g.ls_ng[i][d];
      }
      const Vec3<F8> o(F8::load(c[0]), F8::load(c[1]), F8::load(c[2]));
      const Vec3<F8> nn(F8::load(c[3]), F8::load(c[4]), F8::load(c[5]));
      const Vec3<F8> ng(F8::load(c[6]), F8::load(c[7]), F8::load(c[8]));
      const LightAt<F8> a = light_at(f, o, 0.0f);
      const M8 in{_mm256_cmp_ps(_mm256_setr_ps(0, 1, 2, 3, 4, 5, 6, 7), _mm256_set1_ps(float(cnt)),
                                _CMP_LT_OQ)};
      const M8 on = in & facing(a, nn, ng);
      if (none(on)) continue;
      const unsigned lit = bits_of(proxy.lit(on, o, a.l, f.directional ? inf : a.dist * shorten));
      alignas(32) float v[8];
      (a.scale * dot(nn, a.l)).store(v);
      for (int k = 0; k < cnt; ++k)
        if (lit >> k & 1u) w.val[at[k]] = v[k];
    }
  });
  g.cache_b0(w.val, glm::vec3(light.color), w.b0);
  const RgbVector& gathered = g.gather_cache(w.b0, w.gather);
  add_pixel_blocks(acc, m_.count(), [&](size_t q0, size_t q1, float* rgb) {
    g.add_range(gathered, q0, q1, rgb, kLanes);
  });
}

uint64_t PointLightRelighter::memory_bytes() const {
  const uint64_t P = m_.count();
  uint64_t b = P * (1 + 5 * sizeof(glm::vec3) + sizeof(BrdfParams));
  if (m_.indirect) b += m_.indirect->bytes();
  if (samples_) b += samples_->bytes();
  if (pixels_) b += pixels_->bytes();
  return b + uint64_t(6) * uint64_t(opt_.face) * uint64_t(opt_.face + Cube::kRowPad) * 8;
}

json PointLightRelighter::describe() const {
  return {
      {"model", point_model_name(PointModel::Nearfield)},
      {"shadow", "ID shadow cube map from the panorama surface (pointlight.hpp)"},
      {"shadow_face", opt_.face},
      {"continuity", opt_.continuity},
      {"indirect", m_.indirect ? json(fmt::format("bake GI operators, {} bounces, {} cache points",
                                                  m_.indirect->bounces, m_.indirect->org.size()))
                               : json("none (the bake has no bounces)")}};
}

}  // namespace pano
