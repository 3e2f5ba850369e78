// CPU relighting kernels over 8-pixel blocks (relight.hpp).
#include "panorelight/relight/relight.hpp"

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "panorelight/core/error.hpp"
#include "panorelight/core/parallel.hpp"
#include "panorelight/math/lanes.hpp"
#include "panorelight/math/sh.hpp"
#include "panorelight/shade/light_at.hpp"

namespace pano {
namespace {

constexpr size_t kGrainBlocks = 256;  // 2048 pixels per task: a fixed partition

size_t block_count(int w, int h) {
  return (size_t(w) * size_t(h) + kLanes - 1) / kLanes;
}

void check_k(int k) {
  if (k < 1 || k > kMaxCoeffs) throw std::invalid_argument("relight: k out of range");
}

}  // namespace

BlockedShMaps block_shmaps(const ShMaps& maps) {
  check_k(maps.k);
  BlockedShMaps out;
  out.width = maps.width;
  out.height = maps.height;
  out.k = maps.k;
  out.blocks = block_count(maps.width, maps.height);
  const size_t n = out.npixels(), k3 = size_t(maps.k) * 3;
  if (maps.coeffs.size() != n * k3) throw std::invalid_argument("relight: map size mismatch");
  out.data.assign(out.blocks * k3 * kLanes, 0.0f);
  parallel_blocks(out.blocks, kGrainBlocks, [&](size_t b0, size_t b1) {
    for (size_t b = b0; b < b1; ++b)
      for (int lane = 0; lane < kLanes; ++lane) {
        size_t p = b * kLanes + lane;
        if (p >= n) break;
        const float* src = &maps.coeffs[p * k3];
        float* dst = &out.data[b * k3 * kLanes + lane];
        for (size_t j = 0; j < k3; ++j) dst[j * kLanes] = src[j];
      }
  });
  return out;
}

BlockedShMapsU8 quantise_u8(const ShMaps& maps) {
  check_k(maps.k);
  BlockedShMapsU8 out;
  out.width = maps.width;
  out.height = maps.height;
  out.k = maps.k;
  out.blocks = block_count(maps.width, maps.height);
  const size_t n = size_t(maps.width) * maps.height, k3 = size_t(maps.k) * 3;
  if (maps.coeffs.size() != n * k3) throw std::invalid_argument("relight: map size mismatch");
  out.scale.assign(k3, 0.0f);
  out.bias.assign(k3, 0.0f);
  for (size_t j = 0; j < k3; ++j) {
    float lo = INFINITY, hi = -INFINITY;
    for (size_t p = 0; p < n; ++p) {
      lo = std::min(lo, maps.coeffs[p * k3 + j]);
      hi = std::max(hi, maps.coeffs[p * k3 + j]);
    }
    out.bias[j] = n ? lo : 0.0f;
    out.scale[j] = n ? hi - lo : 0.0f;
  }
  out.q.assign(out.blocks * k3 * kLanes, 0);
  for (size_t p = 0; p < n; ++p) {
    size_t b = p / kLanes, lane = p % kLanes;
    for (size_t j = 0; j < k3; ++j) {
      float s = out.scale[j];
      float q = s > 0 ? std::nearbyint((maps.coeffs[p * k3 + j] - out.bias[j]) / s * 255.0f) : 0;
      out.q[(b * k3 + j) * kLanes + lane] = uint8_t(std::clamp(q, 0.0f, 255.0f));
    }
  }
  return out;
}

PointMap block_points(const Image& points, const std::string& file) {
  int ch[4] = {points.channel_index("P.X"), points.channel_index("P.Y"),
               points.channel_index("P.Z"), points.channel_index("A")};
  for (int c : ch)
    if (c < 0) throw_input(file, "intersection map needs channels P.X P.Y P.Z A");
  PointMap out;
  out.width = points.width;
  out.height = points.height;
  out.blocks = block_count(points.width, points.height);
  out.data.assign(out.blocks * 4 * kLanes, 0.0f);
  const size_t n = points.npixels();
  const int nc = points.nch();
  for (size_t p = 0; p < n; ++p) {
    const float* px = &points.data[p * nc];
    bool hit = px[ch[3]] > 0.5f;
    size_t b = p / kLanes, lane = p % kLanes;
    for (int j = 0; j < 3; ++j) {
      float v = hit ? px[ch[j]] : 0.0f;
      if (!std::isfinite(v))
        throw_input(file, "non-finite hit point at pixel ({}, {})", p % points.width,
                    p / points.width);
      out.data[(b * 4 + j) * kLanes + lane] = v;
    }
    out.data[(b * 4 + 3) * kLanes + lane] = hit ? 1.0f : 0.0f;
  }
  return out;
}

RelightAccum::RelightAccum(int w, int h)
    : width(w), height(h), blocks(block_count(w, h)), v(blocks * 3 * kLanes, 0.0f) {}

void RelightAccum::clear() {
  std::fill(v.begin(), v.end(), 0.0f);
}

Image RelightAccum::to_image(const std::vector<float>& emissive, bool clamp) const {
  Image img(width, height, {"R", "G", "B"});
  const size_t n = img.npixels();
  const bool em = emissive.size() == n * 3;
  for (size_t p = 0; p < n; ++p) {
    size_t b = p / kLanes, lane = p % kLanes;
    for (int c = 0; c < 3; ++c) {
      float x = v[(b * 3 + c) * kLanes + lane];
      if (em) x += emissive[p * 3 + c];
      if (clamp && x < 0.0f) x = 0.0f;
      img.data[p * 3 + c] = x;
    }
  }
  return img;
}

std::vector<float> directional_weights(const Light& light, int k) {
  check_k(k);
  double y[kMaxCoeffs];
  sh_eval(light.direction, k, y);
  std::vector<float> w(size_t(k) * 3);
  for (int i = 0; i < k; ++i)
    for (int c = 0; c < 3; ++c) w[i * 3 + c] = float(y[i] * light.color[c] * light.intensity);
  return w;
}

void relight_weights(const BlockedShMaps& maps, const float* w, RelightAccum& acc) {
  if (maps.width != acc.width || maps.height != acc.height || maps.blocks != acc.blocks)
    throw std::invalid_argument("relight: accumulator size mismatch");
  const int k = maps.k;
  const size_t stride = size_t(k) * 3 * kLanes;
  parallel_blocks(maps.blocks, kGrainBlocks, [&](size_t b0, size_t b1) {
    for (size_t b = b0; b < b1; ++b) {
      const float* src = &maps.data[b * stride];
      // Two partial sums per channel (even and odd i) hide the FMA latency.
      __m256 r0 = _mm256_setzero_ps(), g0 = r0, c0 = r0, r1 = r0, g1 = r0, c1 = r0;
      int i = 0;
      for (; i + 1 < k; i += 2, src += 6 * kLanes) {
        const float* wi = w + i * 3;
        r0 = _mm256_fmadd_ps(_mm256_loadu_ps(src), _mm256_broadcast_ss(wi + 0), r0);
        g0 = _mm256_fmadd_ps(_mm256_loadu_ps(src + 8), _mm256_broadcast_ss(wi + 1), g0);
        c0 = _mm256_fmadd_ps(_mm256_loadu_ps(src + 16), _mm256_broadcast_ss(wi + 2), c0);
        r1 = _mm256_fmadd_ps(_mm256_loadu_ps(src + 24), _mm256_broadcast_ss(wi + 3), r1);
        g1 = _mm256_fmadd_ps(_mm256_loadu_ps(src + 32), _mm256_broadcast_ss(wi + 4), g1);
        c1 = _mm256_fmadd_ps(_mm256_loadu_ps(src + 40), _mm256_broadcast_ss(wi + 5), c1);
      }
      if (i < k) {
        const float* wi = w + i * 3;
        r0 = _mm256_fmadd_ps(_mm256_loadu_ps(src), _mm256_broadcast_ss(wi + 0), r0);
        g0 = _mm256_fmadd_ps(_mm256_loadu_ps(src + 8), _mm256_broadcast_ss(wi + 1), g0);
        c0 = _mm256_fmadd_ps(_mm256_loadu_ps(src + 16), _mm256_broadcast_ss(wi + 2), c0);
      }
      float* dst = &acc.v[b * 3 * kLanes];
      _mm256_storeu_ps(dst, _mm256_add_ps(_mm256_loadu_ps(dst), _mm256_add_ps(r0, r1)));
      _mm256_storeu_ps(dst + 8, _mm256_add_ps(_mm256_loadu_ps(dst + 8), _mm256_add_ps(g0, g1)));
      _mm256_storeu_ps(dst + 16, _mm256_add_ps(_mm256_loadu_ps(dst + 16), _mm256_add_ps(c0, c1)));
    }
  });
}

void relight_weights(const BlockedShMapsU8& maps, const float* w, RelightAccum& acc) {
  if (maps.width != acc.width || maps.height != acc.height || maps.blocks != acc.blocks)
    throw std::invalid_argument("relight: accumulator size mismatch");
  const int k = maps.k;
  const size_t k3 = size_t(k) * 3, stride = k3 * kLanes;
  // C = bias + scale·q/255: Σ w C = Σ w·bias + Σ (w·scale/255)·q.
  float ws[kMaxCoeffs * 3], base[3] = {0, 0, 0};
  for (size_t j = 0; j < k3; ++j) {
    ws[j] = w[j] * maps.scale[j] / 255.0f;
    base[j % 3] += w[j] * maps.bias[j];
  }
  parallel_blocks(maps.blocks, kGrainBlocks, [&](size_t b0, size_t b1) {
    auto load8 = [](const uint8_t* p) {
      return _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(_mm_loadl_epi64((const __m128i*)p)));
    };
    for (size_t b = b0; b < b1; ++b) {
      const uint8_t* src = &maps.q[b * stride];
      __m256 r = _mm256_set1_ps(base[0]), g = _mm256_set1_ps(base[1]), c = _mm256_set1_ps(base[2]);
      for (int i = 0; i < k; ++i, src += 3 * kLanes) {
        r = _mm256_fmadd_ps(load8(src), _mm256_broadcast_ss(ws + i * 3 + 0), r);
        g = _mm256_fmadd_ps(load8(src + 8), _mm256_broadcast_ss(ws + i * 3 + 1), g);
        c = _mm256_fmadd_ps(load8(src + 16), _mm256_broadcast_ss(ws + i * 3 + 2), c);
      }
      float* dst = &acc.v[b * 3 * kLanes];
      _mm256_storeu_ps(dst, _mm256_add_ps(_mm256_loadu_ps(dst), r));
      _mm256_storeu_ps(dst + 8, _mm256_add_ps(_mm256_loadu_ps(dst + 8), g));
      _mm256_storeu_ps(dst + 16, _mm256_add_ps(_mm256_loadu_ps(dst + 16), c));
    }
  });
}

void relight_point(const BlockedShMaps& maps, const PointMap& points, const Light& light,
                   RelightAccum& acc) {
  if (maps.width != acc.width || maps.height != acc.height || maps.blocks != acc.blocks ||
      points.width != maps.width || points.height != maps.height)
    throw std::invalid_argument("relight: point map size mismatch");
  const int k = maps.k;
  const size_t stride = size_t(k) * 3 * kLanes;
  const LightFrame frame(light);  // shade/light_at.hpp: direction, falloff, range, cone, rect
  const F8 col[3] = {F8(float(light.color.x)), F8(float(light.color.y)), F8(float(light.color.z))};
  parallel_blocks(maps.blocks, kGrainBlocks, [&](size_t b0, size_t b1) {
    alignas(32) float y[kMaxCoeffs * kLanes];
    alignas(32) float dir[3][kLanes];
    for (size_t b = b0; b < b1; ++b) {
      const float* pp = &points.data[b * 4 * kLanes];
      const Lanes3<F8> P{F8::load(pp), F8::load(pp + 8), F8::load(pp + 16)};
      const LightAt<F8> a = light_at(frame, P, 1e-6f);
      const M8 ok = a.ok & (F8::load(pp + 24) > F8(0.5f));
      if (none(ok)) continue;  // nothing lit in this block: adds 0
      // Unlit lanes get direction +Z (finite Y) and scale 0.
      store3(select(ok, a.l, Lanes3<F8>{F8(0.0f), F8(0.0f), F8(1.0f)}), dir);
      const F8 scale = keep(ok, a.scale);
      sh_eval_fast8(dir[0], dir[1], dir[2], k, y);
      const float* src = &maps.data[b * stride];
      __m256 out[3] = {_mm256_setzero_ps(), _mm256_setzero_ps(), _mm256_setzero_ps()};
      for (int i = 0; i < k; ++i, src += 3 * kLanes) {
        __m256 yi = _mm256_load_ps(y + i * kLanes);
        for (int ch = 0; ch < 3; ++ch)
          out[ch] = _mm256_fmadd_ps(_mm256_loadu_ps(src + ch * 8), yi, out[ch]);
      }
      float* dst = &acc.v[b * 3 * kLanes];
      for (int ch = 0; ch < 3; ++ch) {
        const F8 v = F8(out[ch]) * (scale * col[ch]);
        _mm256_storeu_ps(dst + ch * 8, _mm256_add_ps(_mm256_loadu_ps(dst + ch * 8), v.v));
      }
    }
  });
}

}  // namespace pano
