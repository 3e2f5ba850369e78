// The near-field model's shadow maps drawn from its occluders (nearfield_cube.hpp): a point
// light's cube, a directional light's orthographic map.
#include <glm/geometric.hpp>

#include <immintrin.h>

#include "nearfield_cube.hpp"
#include "panorelight/core/parallel.hpp"
#include "panorelight/math/lanes_x8.hpp"

namespace pano::nearfield {
namespace {

// Appends the conservative bounding box of corners cs[0..nc) (relative to S) on every face one
// of them projects to.
template <class Out>
void footprint(int R, const glm::vec3* cs, int nc, float dmin, uint32_t id, Out& out) {
  int faces = 0;
  for (int k = 0; k < nc; ++k) faces |= 1 << face_of(cs[k]);
  for (int f = 0; f < 6; ++f) {
    if (!(faces >> f & 1)) continue;
    float u0 = kInf, u1 = -kInf, v0 = kInf, v1 = -kInf;
    bool ok = true;
    for (int k = 0; k < nc && ok; ++k) {
      float u = 0, v = 0;
      ok = face_uv(cs[k], f, u, v);
      u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
    }
    if (!ok || u1 < -1.0f || u0 > 1.0f || v1 < -1.0f || v0 > 1.0f) continue;
    auto tx = [R](float w) { return face_texel(w, R); };
    out.push_back({dmin, id, uint16_t(f), tx(u0), tx(u1), tx(v0), tx(v1)});
  }
}

// a > b per lane.
inline __m256 gt_x8(__m256 a, __m256 b) {
  return _mm256_cmp_ps(a, b, _CMP_GT_OQ);
}

// Appends the footprint of the sphere of radius r around d (relative to S, |d| > 2r): the
// bound |u' − u| ≤ r(1 + |u|)/(m − r) of the face coordinates over a sphere, on the face of d;
// near a face's border, the bounding box of the sphere's enclosing cube on every face it meets.
template <class Out>
void sphere_footprint(int R, const glm::vec3& d, float r, float dmin, uint32_t id, Out& out) {
  const int f = face_of(d);
  float u = 0, v = 0;
  const int a = f / 2;
  const float m = (f & 1) ? -d[a] : d[a];
  face_uv(d, f, u, v);
  const float du = r * (1.0f + std::fabs(u)) / (m - r), dv = r * (1.0f + std::fabs(v)) / (m - r);
  if (m > 2.0f * r && u - du >= -1.0f && u + du <= 1.0f && v - dv >= -1.0f && v + dv <= 1.0f) {
    auto tx = [R](float w) { return face_texel(w, R); };
    out.push_back({dmin, id, uint16_t(f), tx(u - du), tx(u + du), tx(v - dv), tx(v + dv)});
    return;
  }
  glm::vec3 cs[8];
  for (int i = 0; i < 8; ++i)
    cs[i] =
        d + r * glm::vec3((i & 1) ? 1.0f : -1.0f, (i & 2) ? 1.0f : -1.0f, (i & 4) ? 1.0f : -1.0f);
  footprint(R, cs, 8, dmin, id, out);
}

// t[j·pitch + i] = {dmin, id} where (dmin, id) is less than its (depth, id), for i in [i0, i1],
// j in [j0, j1) of a face of R ≥ 4 texels a row that this task owns whole: 4 texels per AVX2
// step, branch-free (the depth test of a shadow map is unpredictable); a step past [i0, i1]
// stores its other texels back unchanged. The steps' lane masks are the same on every row:
// computed once.
inline void min_rect(PointLightRelighter::Cube::Texel* t, int R, int pitch, int i0, int i1, int j0,
                     int j1, float dmin, uint32_t id) {
  static_assert(sizeof(PointLightRelighter::Cube::Texel) == 8, "texel: id, depth");
  uint32_t bits;
  std::memcpy(&bits, &dmin, 4);
  const __m256i rec = _mm256_set1_epi64x(int64_t(uint64_t(bits) << 32 | id));
  const __m256i lane = _mm256_setr_epi64x(0, 1, 2, 3);
  // Steps on groups of 4 from the row's start: a neighbouring record's step loads what this one
  // stored at the same address (a shifted, overlapping load would stall store forwarding).
  constexpr int kSteps = 8;  // wider boxes: in chunks of 8 steps
  for (int c0 = i0 & ~3; c0 <= i1; c0 += 4 * kSteps) {
    int at[kSteps];
    __m256i in[kSteps];
    int n = 0;
    for (int i = c0; i <= i1 && n < kSteps; i += 4, ++n) {
      at[n] = std::min(i, R - 4);
      const __m256i idx = _mm256_add_epi64(_mm256_set1_epi64x(at[n]), lane);
      in[n] = _mm256_andnot_si256(_mm256_cmpgt_epi64(_mm256_set1_epi64x(std::max(i, i0)), idx),
                                  _mm256_cmpgt_epi64(_mm256_set1_epi64x(i1 + 1), idx));
    }
    for (int j = j0; j < j1; ++j) {
      PointLightRelighter::Cube::Texel* row = t + size_t(j) * size_t(pitch);
      for (int k = 0; k < n; ++k) {
        __m256i* p = reinterpret_cast<__m256i*>(row + at[k]);
        const __m256i old = _mm256_loadu_si256(p);
        const __m256i take = _mm256_and_si256(in[k], _mm256_cmpgt_epi64(old, rec));
        _mm256_storeu_si256(p, _mm256_blendv_epi8(old, rec, take));
      }
    }
  }
}

// n texels = {inf, none}, 4 per AVX2 store.
inline void clear_texels(PointLightRelighter::Cube::Texel* t, size_t n) {
  const PointLightRelighter::Cube::Texel none{kNoQuad, kInf};
  int64_t v;
  std::memcpy(&v, &none, 8);
  const __m256i e = _mm256_set1_epi64x(v);
  size_t i = 0;
  for (; i + 4 <= n; i += 4) _mm256_storeu_si256(reinterpret_cast<__m256i*>(t + i), e);
  for (; i < n; ++i) t[i] = none;
}

// Step 2 of a shadow map: the texels, in parallel over (face, band of rows) tasks: each takes
// its bucket of every block and keeps the least (distance, id) (Cube::Texel), so each texel's
// winner is the same whatever the split and order.
void fill_texels(const std::vector<Buckets>& parts, PointLightRelighter::Cube& c) {
  const int R = c.R, pitch = c.pitch;
  c.texels.resize(size_t(c.faces) * size_t(R) * size_t(pitch));
  parallel_blocks(size_t(c.faces) * kBands, 1, [&](size_t t0, size_t t1) {
    for (size_t t = t0; t < t1; ++t) {
      const int f = int(t / kBands), band = int(t % kBands);
      const int j0b = band_start(band, R), j1b = band_start(band + 1, R);
      const size_t base = size_t(f) * size_t(R) * size_t(pitch);
      clear_texels(&c.texels[base + size_t(j0b) * size_t(pitch)],
                   size_t(j1b - j0b) * size_t(pitch));
      for (const Buckets& part : parts)
        for (const Rec& e : part.b[t]) {
          const int j0 = std::max<int>(e.j0, j0b), j1 = std::min<int>(e.j1 + 1, j1b);
          min_rect(&c.texels[base], R, pitch, e.i0, e.i1, j0, j1, e.dmin, e.id);
        }
    }
  });
}

}  // namespace

// Draws the shadow cube of the light at s into w.cube (simd: step 0's pixels 8 at a time).
void build_cube(const PointLightMaps& m, const PointLightRelighter::Occluders& o, int face, float r,
                const glm::vec3& s, bool simd, FrameScratch& w) {
  PointLightRelighter::Cube& c = w.cube;
  c.begin(face, 6, r);
  c.s = s;
  const int R = c.R;
  // 0. Every hit pixel's point P − S: its squared distance, face and face coordinates (the
  //    quads' corners and the pixels' own texels; face 6: the light is at the point).
  const size_t P = m.count();
  std::vector<Proj>& proj = w.proj;
  proj.resize(P + o.extra.size());  // every entry written below (in parallel)
  c.pixel_texel.resize(P);
  parallel_blocks(P + o.extra.size(), 8192, [&](size_t b, size_t en) {
    size_t p0 = b;
    if (simd) {  // the pixels 8 at a time: the loop below's operations, in its order
      const __m256 sv[3] = {_mm256_set1_ps(s.x), _mm256_set1_ps(s.y), _mm256_set1_ps(s.z)};
      alignas(32) float dist[8];
      alignas(32) int32_t f[8], t[8], iu[8], iv[8];
      for (; p0 + 8 <= std::min(en, P); p0 += 8) {
        __m256 d[3];
        load_vec3x8(&m.pos[p0], d);
        for (size_t k = 0; k < 3; ++k) d[k] = _mm256_sub_ps(d[k], sv[k]);
        const CubeFaceX8 cf = cube_face_x8(d);
        _mm256_store_ps(dist, _mm256_sqrt_ps(dot_x8(d, d)));
        const __m256i tu = face_texel_x8(cf.u, R), tv = face_texel_x8(cf.v, R);
        _mm256_store_si256(reinterpret_cast<__m256i*>(iu), tu);
        _mm256_store_si256(reinterpret_cast<__m256i*>(iv), tv);
        _mm256_store_si256(
            reinterpret_cast<__m256i*>(f),
            _mm256_blendv_epi8(_mm256_set1_epi32(6), cf.f, _mm256_castps_si256(cf.ok)));
        // cube_texel_x8's index from the same texels.
        _mm256_store_si256(reinterpret_cast<__m256i*>(t), cube_index_x8(cf.f, tu, tv, R, c.pitch));
        for (size_t i = 0; i < 8; ++i) {
          const size_t p = p0 + i;
          if (!m.hit[p]) {
            proj[p] = Proj{0, 0, 0, 6};
            continue;
          }
          proj[p] = Proj{dist[i], uint16_t(iu[i]), uint16_t(iv[i]), uint8_t(f[i])};
          c.pixel_texel[p] = uint32_t(t[i]);
        }
      }
    }
    for (size_t p = p0; p < en; ++p) {
      Proj& q = proj[p];
      q = Proj{0, 0, 0, 6};
      if (p < P && !m.hit[p]) continue;
      const glm::vec3 d = (p < P ? m.pos[p] : o.extra[p - P]) - s;  // a pixel or an eye-ray corner
      q.d = glm::length(d);
      const int f = face_of(d);
      float u = 0, v = 0;
      if (face_uv(d, f, u, v)) q.f = uint8_t(f);
      q.iu = face_texel(u, R), q.iv = face_texel(v, R);
      // Cube::texel(d) from the same face and coordinates (0, 0 where face_uv fails, as there).
      if (p < P)
        c.pixel_texel[p] = uint32_t((size_t(f) * size_t(R) + q.iv) * size_t(c.pitch) + q.iu);
    }
  });
  // 1. Every occluder's footprint records, in parallel over fixed blocks, kept per block in
  //    occluder order (quads and patches by id, then hidden samples) and bucketed by the (face,
  //    band of rows) tasks of step 2 they reach.
  const size_t nq = o.pixel.size(), nh = o.hidden.size(), n = nq + nh;
  constexpr size_t kGrain = 8192;
  std::vector<Buckets>& parts = w.empty_parts((n + kGrain - 1) / kGrain, R);
  parallel_blocks(n, kGrain, [&](size_t b, size_t en) {
    Buckets& out = parts[b / kGrain];
    const __m256 sv[3] = {_mm256_set1_ps(s.x), _mm256_set1_ps(s.y), _mm256_set1_ps(s.z)};
    for (size_t k = b; k < en; ++k) {
      if (k < nq) {
        const size_t f0 = o.first[k];
        const int nc = int(o.corners(k));
        // Every corner a pixel's point on one face (their faces' AND and OR agree, not 6): the
        // box from their projections (the same values footprint() computes), found in one
        // branch-free pass over the corners.
        const uint32_t* cp = &o.corner_px[f0];
        const Proj& a = proj[cp[0]];
        uint16_t u0 = a.iu, u1 = a.iu, v0 = a.iv, v1 = a.iv;
        float dmin = a.d;
        unsigned f_and = a.f, f_or = a.f;
        for (int i = 1; i < nc; ++i) {
          const Proj& q = proj[cp[i]];
          u0 = std::min(u0, q.iu), u1 = std::max(u1, q.iu), v0 = std::min(v0, q.iv);
          v1 = std::max(v1, q.iv), dmin = std::min(dmin, q.d);
          f_and &= q.f, f_or |= q.f;
        }
        if (f_and == f_or && a.f < 6) {
          out.push_back({dmin, o.pixel[k], uint16_t(a.f), u0, u1, v0, v1});
          continue;
        }
        glm::vec3 cs[kMaxPatch * kMaxPatch];
        float e2 = kInf;
        for (int i = 0; i < nc; ++i) {
          cs[i] = o.corner[f0 + size_t(i)] - s;
          e2 = std::min(e2, glm::dot(cs[i], cs[i]));
        }
        footprint(R, cs, nc, std::sqrt(e2), o.pixel[k], out);
      } else if (simd && k + 8 <= en) {
        // 8 hidden samples: sphere_footprint's single-face box on all lanes (its operations in
        // its order); a lane near a face's border (or the light inside its sphere) one at a time.
        const size_t h = k - nq;
        __m256 d[3];
        load_vec3x8(&o.hidden[h], d);
        for (size_t i = 0; i < 3; ++i) d[i] = _mm256_sub_ps(d[i], sv[i]);
        const __m256 dist = _mm256_sqrt_ps(dot_x8(d, d));
        const CubeFaceX8 cf = cube_face_x8(d);
        const __m256 rv = _mm256_set1_ps(r), one = _mm256_set1_ps(1.0f),
                     minus_one = _mm256_set1_ps(-1.0f), two_r = _mm256_set1_ps(2.0f * r);
        const __m256 abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7FFFFFFF));
        const __m256 den = _mm256_sub_ps(cf.m, rv);
        const __m256 du = _mm256_div_ps(
            _mm256_mul_ps(rv, _mm256_add_ps(one, _mm256_and_ps(cf.u, abs_mask))), den);
        const __m256 dv = _mm256_div_ps(
            _mm256_mul_ps(rv, _mm256_add_ps(one, _mm256_and_ps(cf.v, abs_mask))), den);
        const __m256 u0 = _mm256_sub_ps(cf.u, du), u1 = _mm256_add_ps(cf.u, du);
        const __m256 v0 = _mm256_sub_ps(cf.v, dv), v1 = _mm256_add_ps(cf.v, dv);
        auto ge = [](__m256 x, __m256 y) { return _mm256_cmp_ps(x, y, _CMP_GE_OQ); };
        const __m256 boxed = _mm256_and_ps(
            _mm256_and_ps(_mm256_and_ps(gt_x8(dist, two_r), cf.ok), gt_x8(cf.m, two_r)),
            _mm256_and_ps(_mm256_and_ps(ge(u0, minus_one), ge(one, u1)),
                          _mm256_and_ps(ge(v0, minus_one), ge(one, v1))));
        alignas(32) int32_t f8[8], ti[4][8];
        alignas(32) float dm[8];
        _mm256_store_si256(reinterpret_cast<__m256i*>(f8), cf.f);
        _mm256_store_si256(reinterpret_cast<__m256i*>(ti[0]), face_texel_x8(u0, R));
        _mm256_store_si256(reinterpret_cast<__m256i*>(ti[1]), face_texel_x8(u1, R));
        _mm256_store_si256(reinterpret_cast<__m256i*>(ti[2]), face_texel_x8(v0, R));
        _mm256_store_si256(reinterpret_cast<__m256i*>(ti[3]), face_texel_x8(v1, R));
        _mm256_store_ps(dm, _mm256_sub_ps(dist, rv));
        const unsigned in_face = unsigned(_mm256_movemask_ps(boxed));
        for (size_t i = 0; i < 8; ++i) {
          const uint32_t id = kSampleBit | o.hidden_id[h + i];
          if (in_face >> i & 1) {
            out.push_back({dm[i], id, uint16_t(f8[i]), uint16_t(ti[0][i]), uint16_t(ti[1][i]),
                           uint16_t(ti[2][i]), uint16_t(ti[3][i])});
            continue;
          }
          const glm::vec3 ds = o.hidden[h + i] - s;
          const float dd = glm::length(ds);
          if (dd > 2.0f * r) sphere_footprint(R, ds, r, dd - r, id, out);
        }
        k += 7;
      } else {
        const glm::vec3 d = o.hidden[k - nq] - s;
        const float dist = glm::length(d);
        if (!(dist > 2.0f * r)) continue;  // the light is inside the sample's sphere
        sphere_footprint(R, d, r, dist - r, kSampleBit | o.hidden_id[k - nq], out);
      }
    }
  });
  fill_texels(parts, c);
}

// Draws the orthographic shadow map of a directional light toward unit L (size R x R over the
// occluders' extent across L) into w.cube: the same footprints as a cube face's, in the map's
// texel coordinates, distances from the plane through the occluder nearest the light.
void build_ortho(const PointLightMaps& m, const PointLightRelighter::Occluders& o, int size,
                 float r, const glm::vec3& L, FrameScratch& w) {
  PointLightRelighter::Cube& c = w.cube;
  c.begin(size, 1, r);
  c.L = L;
  const glm::vec3 up = std::fabs(L.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
  c.ax = glm::normalize(glm::cross(up, L));
  c.ay = glm::cross(L, c.ax);
  const int R = c.R;
  // The extent: every occluder corner and hidden sample (with its box).
  float u0 = kInf, u1 = -kInf, v0 = kInf, v1 = -kInf, top = -kInf;
  auto grow = [&](const glm::vec3& x, float pad) {
    const float u = glm::dot(c.ax, x), v = glm::dot(c.ay, x), t = glm::dot(L, x);
    u0 = std::min(u0, u - pad), u1 = std::max(u1, u + pad), v0 = std::min(v0, v - pad);
    v1 = std::max(v1, v + pad), top = std::max(top, t + pad);
  };
  for (size_t q = 0; q < o.pixel.size(); ++q)
    for (size_t i = o.first[q]; i < o.first[q + 1]; ++i) grow(o.corner[i], 0.0f);
  for (const glm::vec3& x : o.hidden) grow(x, r);
  if (!(u1 >= u0)) u0 = u1 = v0 = v1 = top = 0.0f;  // no occluders
  const float extent = std::max({u1 - u0, v1 - v0, 1e-6f});
  c.u0 = u0, c.v0 = v0, c.top = top;
  c.inv = float(R) / (extent * (1.0f + 1e-6f));
  auto texel_of = [R](float t) { return uint16_t(std::clamp(int(std::floor(t)), 0, R - 1)); };
  // 0. Every hit pixel's point: its map coordinates (in texels), distance and texel.
  const size_t P = m.count();
  std::vector<OrthoProj>& proj = w.ortho_proj;
  proj.resize(P + o.extra.size());  // every entry written below (in parallel)
  c.pixel_texel.resize(P);
  parallel_blocks(P + o.extra.size(), 8192, [&](size_t b, size_t en) {
    for (size_t p = b; p < en; ++p) {
      OrthoProj& q = proj[p];
      q = OrthoProj{0, 0, 0};
      if (p < P && !m.hit[p]) continue;
      const glm::vec3& x = p < P ? m.pos[p] : o.extra[p - P];
      q.u = (glm::dot(c.ax, x) - c.u0) * c.inv;
      q.v = (glm::dot(c.ay, x) - c.v0) * c.inv;
      q.d = c.dist(x);
      if (p < P) c.pixel_texel[p] = uint32_t(c.ortho_texel(x));
    }
  });
  // 1. The footprints, bucketed as build_cube's.
  const size_t nq = o.pixel.size(), nh = o.hidden.size(), n = nq + nh;
  constexpr size_t kGrain = 8192;
  std::vector<Buckets>& parts = w.empty_parts((n + kGrain - 1) / kGrain, R);
  parallel_blocks(n, kGrain, [&](size_t b, size_t en) {
    Buckets& out = parts[b / kGrain];
    for (size_t k = b; k < en; ++k) {
      float u0k = kInf, u1k = -kInf, v0k = kInf, v1k = -kInf, dmin = kInf;
      uint32_t id = 0;
      auto add = [&](float u, float v, float d, float pad) {
        u0k = std::min(u0k, u - pad), u1k = std::max(u1k, u + pad);
        v0k = std::min(v0k, v - pad), v1k = std::max(v1k, v + pad), dmin = std::min(dmin, d - pad);
      };
      if (k < nq) {
        id = o.pixel[k];
        for (size_t i = o.first[k]; i < o.first[k + 1]; ++i) {
          const OrthoProj& q = proj[o.corner_px[i]];
          add(q.u, q.v, q.d, 0.0f);
        }
      } else {
        const glm::vec3& x = o.hidden[k - nq];
        id = kSampleBit | o.hidden_id[k - nq];
        const float pu = r * c.inv;
        u0k = (glm::dot(c.ax, x) - c.u0) * c.inv - pu, u1k = u0k + 2.0f * pu;
        v0k = (glm::dot(c.ay, x) - c.v0) * c.inv - pu, v1k = v0k + 2.0f * pu;
        dmin = c.dist(x) - r;
      }
      out.push_back({dmin, id, 0, texel_of(u0k), texel_of(u1k), texel_of(v0k), texel_of(v1k)});
    }
  });
  fill_texels(parts, c);
}

}  // namespace pano::nearfield
