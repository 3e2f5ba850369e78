// CPU relighting of a CPCA model (cpca.hpp, model.hpp): per pixel
//   T̃_p(L) = a'(p) · ( Σ_{j<t} w_j(p) B_{c,j}(L) + B_{c,t}(L) ),  c = c(p),
// with B(L) = Σ_taps weight · B(L_index) (grid_interp.hpp: bilinear on lat-long grids, planar
// barycentric on Fibonacci and Gauss grids).
//   directional: the C·(t+1) interpolated function values once, then t + 1 multiply-adds per
//                pixel;
//   point:       the taps per pixel (L(p) = S − P(p)), each a run of t + 1 consecutive floats;
//   environment: E splatted onto the grid lights with the same taps (the adjoint of the
//                interpolation, so ∫ E B̃ dω is exact for the interpolated B̃ over the
//                environment's pixels), then per cluster and channel Σ_l e_l B(L_l).
// The per-pixel arrays are held in 8-pixel blocks as the accumulator is (relight.hpp kLanes):
// colour[(b·3 + c)·8 + lane], coefficients[(b·t + j)·8 + lane], so the directional pass is one
// AVX2 lane per pixel (the clusters' interpolated values gathered by id). Pixels are processed
// in fixed blocks and each pixel's sums in a fixed order (offset, then + w_j·B_j for j = 0..t−1,
// each one fused multiply-add; value = (a'·s)·colour·intensity, added to the accumulator): the
// same bytes at any thread count, and the scalar point and environment paths round as the
// vector one does.
#include <fmt/format.h>
#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "panorelight/core/parallel.hpp"
#include "panorelight/fit/cpca.hpp"
#include "panorelight/math/grid_interp.hpp"
#include "panorelight/relight/model.hpp"
#include "point_taps_x8.hpp"

namespace pano {
namespace {

constexpr size_t kGrain = 1024;  // 8-pixel blocks per parallel work item
constexpr size_t kL = size_t(kLanes);
constexpr int kMaxTerms = 64;  // check_options' limit

class CpcaRelightModel : public RelightModel {
 public:
  explicit CpcaRelightModel(CpcaModel m) : m_(std::move(m)), interp_(m_.grid) {
    width = m_.width;
    height = m_.height;
    pano = m_.pano;
    emissive = m_.emissive;
    bake_hash = m_.bake_hash;
    source = m_.source;
    block_arrays();
  }
  Basis basis() const override { return Basis::Cpca; }
  std::string describe() const override {
    return fmt::format("cpca {} clusters x {} terms ({})", m_.clusters, m_.terms, m_.grid.spec());
  }
  uint64_t memory_bytes() const override {
    return (cluster_.size() + colour_.size() + coeffs_.size() + m_.basis.size()) * 4;
  }

  void add_directional(const Light& light, RelightAccum& acc) const override {
    const size_t F = size_t(m_.functions()), C = size_t(m_.clusters);
    const GridTaps tp = interp_.taps(light.direction);
    std::vector<float> b(C * F, 0.0f);
    for (size_t c = 0; c < C; ++c)
      for (int k = 0; k < 4; ++k) {
        if (tp.weight[k] == 0.0f) continue;
        const float* row = m_.function_row(uint32_t(c), tp.index[k]);
        for (size_t j = 0; j < F; ++j) b[c * F + j] += tp.weight[k] * row[j];
      }
    const float lc[3] = {float(light.color.x * light.intensity),
                         float(light.color.y * light.intensity),
                         float(light.color.z * light.intensity)};
    check_size(acc);
    const int t = m_.terms;
    parallel_blocks(blocks_, kGrain, [&](size_t b0, size_t b1) {
      const __m256 l0 = _mm256_set1_ps(lc[0]), l1 = _mm256_set1_ps(lc[1]),
                   l2 = _mm256_set1_ps(lc[2]);
      for (size_t blk = b0; blk < b1; ++blk) {
        const __m256i base = _mm256_mullo_epi32(
            _mm256_loadu_si256(reinterpret_cast<const __m256i*>(&cluster_[blk * kL])),
            _mm256_set1_epi32(int(F)));
        __m256 s = _mm256_i32gather_ps(b.data() + t, base, 4);
        const float* w = &coeffs_[blk * size_t(t) * kL];
        for (int j = 0; j < t; ++j)
          s = _mm256_fmadd_ps(_mm256_loadu_ps(w + size_t(j) * kL),
                              _mm256_i32gather_ps(b.data() + j, base, 4), s);
        const float* a = &colour_[blk * 3 * kL];
        float* o = &acc.v[blk * 3 * kL];
        const __m256 ls[3] = {l0, l1, l2};
        for (size_t c = 0; c < 3; ++c) {
          const __m256 v = _mm256_mul_ps(_mm256_mul_ps(_mm256_loadu_ps(a + c * kL), s), ls[c]);
          _mm256_storeu_ps(o + c * kL, _mm256_add_ps(_mm256_loadu_ps(o + c * kL), v));
        }
      }
    });
  }

  // Point lights on a ring grid: the bilinear rule of grid_interp.hpp evaluated in float, 8
  // pixels at a time (φ = atan2(y, x), θ = atan2(√(x²+y²), z) by simd_atan.hpp; hemi-latlong:
  // θ = acosf(2 cosθ − 1) per lane), the four taps' t+1 values gathered and blended, then the
  // pixel's coefficients. Agrees with GridInterpolator's double evaluation to float rounding
  // of the angles (≤ 3e-7 rad). Falloffs other than plain inverse-square are evaluated per lane.
  void add_point(const PointMap& pts, const Light& light, RelightAccum& acc) const override {
    check_size(acc);
    if (pts.blocks != blocks_)
      throw std::invalid_argument("cpca relight: point map size differs from the model's");
    if (m_.grid.kind != GridKind::LatLong && m_.grid.kind != GridKind::HemiLatLong) {
      add_point_taps(pts, light, acc);
      return;
    }
    const int t = m_.terms, F = t + 1;
    const int N = int(m_.grid.size());
    const float lc[3] = {float(light.color.x), float(light.color.y), float(light.color.z)};
    const float* B = m_.basis.data();
    parallel_blocks(blocks_, kGrain, [&](size_t b0, size_t b1) {
      const __m256 zero = _mm256_setzero_ps();
      const __m256i vN = _mm256_set1_epi32(N), vF = _mm256_set1_epi32(F);
      PointTaps8 pt(m_.grid, light);
      for (size_t blk = b0; blk < b1; ++blk) {
        if (!pt.at(&pts.data[blk * 4 * kL])) continue;
        const __m256 ok = pt.ok, scale = pt.scale;
        // Row of (cluster, light): (c·N + l)·F; lanes not shaded read row 0.
        const __m256i okm = _mm256_castps_si256(ok);
        const __m256i cN = _mm256_mullo_epi32(
            _mm256_loadu_si256(reinterpret_cast<const __m256i*>(&cluster_[blk * kL])), vN);
        const __m256i rows[4] = {_mm256_add_epi32(cN, pt.tap[0]), _mm256_add_epi32(cN, pt.tap[1]),
                                 _mm256_add_epi32(cN, pt.tap[2]), _mm256_add_epi32(cN, pt.tap[3])};
        const __m256* wt = pt.w;
        const float* w = &coeffs_[blk * size_t(t) * kL];
        __m256 s = zero;
        for (int k = 0; k < 4; ++k) {
          const __m256i base = _mm256_and_si256(_mm256_mullo_epi32(rows[k], vF), okm);
          __m256 dot = _mm256_i32gather_ps(B + t, base, 4);
          for (int j = 0; j < t; ++j)
            dot = _mm256_fmadd_ps(_mm256_loadu_ps(w + size_t(j) * kL),
                                  _mm256_i32gather_ps(B + j, base, 4), dot);
          s = _mm256_fmadd_ps(wt[k], dot, s);
        }
        s = _mm256_and_ps(_mm256_mul_ps(s, scale), ok);
        const float* a = &colour_[blk * 3 * kL];
        float* o = &acc.v[blk * 3 * kL];
        for (size_t c = 0; c < 3; ++c) {
          const __m256 val =
              _mm256_mul_ps(_mm256_mul_ps(_mm256_loadu_ps(a + c * kL), s), _mm256_set1_ps(lc[c]));
          _mm256_storeu_ps(o + c * kL, _mm256_add_ps(_mm256_loadu_ps(o + c * kL), val));
        }
      }
    });
  }

  // Point lights on a Fibonacci or Gauss grid: GridInterpolator's taps (the floor's planar
  // barycentric rule) per pixel, in double.
  void add_point_taps(const PointMap& pts, const Light& light, RelightAccum& acc) const {
    const size_t F = size_t(m_.functions());
    const float lc[3] = {float(light.color.x), float(light.color.y), float(light.color.z)};
    for_pixels(acc, [&](size_t p, float out[3]) {
      out[0] = out[1] = out[2] = 0.0f;
      glm::dvec3 to;
      double r, scale;
      if (!point_toward(&pts.data[p / kL * 4 * kL], p % kL, light, to, r, scale)) return;
      const GridTaps tp = interp_.taps(to / r);
      float s = 0;
      for (int k = 0; k < 4; ++k) {
        if (tp.weight[k] == 0.0f) continue;
        const float* f = m_.function_row(cluster_[p], tp.index[k]);
        float v = f[F - 1];
        for (size_t j = 0; j + 1 < F; ++j) v = std::fma(coeff(p, int(j)), f[j], v);
        s += tp.weight[k] * v;
      }
      for (int q = 0; q < 3; ++q) out[q] = colour(p, q) * s * float(scale) * lc[q];
    });
  }

  nlohmann::ordered_json add_environment(const EnvImage& env, double intensity,
                                         RelightAccum& acc) const override {
    const size_t F = size_t(m_.functions());
    double total[3] = {0, 0, 0};
    const std::vector<float> E = cpca_env_weights(m_, env, intensity, total);
    for_pixels(acc, [&](size_t p, float out[3]) {
      const float* Ec = &E[size_t(cluster_[p]) * F * 3];
      for (int ch = 0; ch < 3; ++ch) {
        float v = Ec[size_t(m_.terms) * 3 + size_t(ch)];
        for (int j = 0; j < m_.terms; ++j)
          v = std::fma(coeff(p, j), Ec[size_t(j) * 3 + size_t(ch)], v);
        out[ch] = colour(p, ch) * v;
      }
    });
    return {{"projection", "radiance splatted onto the grid lights by the interpolation taps"},
            {"irradiance_integral", {total[0], total[1], total[2]}}};
  }

 private:
  // The per-pixel arrays in 8-pixel blocks (see the top); padding pixels have cluster 0 and
  // zero colour and coefficients. The model's own arrays are released.
  void block_arrays() {
    if (m_.terms < 1 || m_.terms > kMaxTerms)
      throw std::invalid_argument("cpca relight: terms out of range 1..64");
    // The vector passes gather functions by 32-bit row index.
    if (m_.basis.size() >= (size_t(1) << 31))
      throw std::length_error("cpca relight: more than 2^31 function values");
    const size_t P = m_.npixels(), t = size_t(m_.terms);
    blocks_ = (P + kL - 1) / kL;
    cluster_.assign(blocks_ * kL, 0);
    colour_.assign(blocks_ * 3 * kL, 0.0f);
    coeffs_.assign(blocks_ * t * kL, 0.0f);
    for (size_t p = 0; p < P; ++p) {
      const size_t b = p / kL, lane = p % kL;
      cluster_[p] = m_.cluster[p];
      for (size_t c = 0; c < 3; ++c) colour_[(b * 3 + c) * kL + lane] = m_.colour[p * 3 + c];
      for (size_t j = 0; j < t; ++j) coeffs_[(b * t + j) * kL + lane] = m_.coeffs[p * t + j];
    }
    std::vector<uint32_t>().swap(m_.cluster);
    std::vector<float>().swap(m_.colour);
    std::vector<float>().swap(m_.coeffs);
  }
  float colour(size_t p, int c) const { return colour_[((p / kL) * 3 + size_t(c)) * kL + p % kL]; }
  float coeff(size_t p, int j) const {
    return coeffs_[((p / kL) * size_t(m_.terms) + size_t(j)) * kL + p % kL];
  }
  void check_size(const RelightAccum& acc) const {
    if (acc.width != width || acc.height != height || acc.blocks != blocks_)
      throw std::invalid_argument("cpca relight: accumulator size differs from the model's");
  }

  // acc += fn(p) for every pixel, over fixed blocks of 8-pixel blocks.
  template <class Fn>
  void for_pixels(RelightAccum& acc, const Fn& fn) const {
    check_size(acc);
    const size_t P = m_.npixels();
    parallel_blocks(acc.blocks, kGrain, [&](size_t b0, size_t b1) {
      float out[3];
      for (size_t b = b0; b < b1; ++b)
        for (size_t lane = 0; lane < kL; ++lane) {
          const size_t p = b * kL + lane;
          if (p >= P) break;
          fn(p, out);
          for (int c = 0; c < 3; ++c) acc.v[(b * 3 + size_t(c)) * kL + lane] += out[c];
        }
    });
  }

  CpcaModel m_;  // grid, functions and sizes (its per-pixel arrays moved to the blocks below)
  GridInterpolator interp_;
  size_t blocks_ = 0;
  std::vector<uint32_t> cluster_;  // blocks_·8
  std::vector<float> colour_;      // blocks_·3·8
  std::vector<float> coeffs_;      // blocks_·t·8
};

}  // namespace

std::vector<double> env_grid_splat(const LightGrid& grid, const EnvImage& env) {
  const GridInterpolator interp(grid);
  const size_t N = grid.size();
  const Image& img = env.image;
  const int nc = img.nch();
  const bool grey = nc < 3;
  // Splat: e[l·3 + ch] = Σ_pixels E_ch ΔΩ weight(l), rows in parallel, summed in row order.
  std::vector<double> rows(size_t(img.height) * N * 3, 0.0);
  parallel_blocks(size_t(img.height), 1, [&](size_t y0, size_t y1) {
    for (size_t y = y0; y < y1; ++y) {
      double* e = &rows[y * N * 3];
      for (int x = 0; x < img.width; ++x) {
        const EnvPixel ep = env_pixel(env.layout, x, int(y), img.width, img.height);
        const GridTaps tp = interp.taps(ep.dir);
        const float* px = img.px(x, int(y));
        for (int k = 0; k < 4; ++k) {
          if (tp.weight[k] == 0.0f) continue;
          const double w = double(tp.weight[k]) * ep.solid_angle;
          for (int c = 0; c < 3; ++c) e[tp.index[k] * 3 + size_t(c)] += w * px[grey ? 0 : c];
        }
      }
    }
  });
  std::vector<double> e(N * 3, 0.0);
  for (size_t y = 0; y < size_t(img.height); ++y)
    for (size_t i = 0; i < N * 3; ++i) e[i] += rows[y * N * 3 + i];
  return e;
}

std::vector<float> cpca_env_weights(const CpcaModel& m, const EnvImage& env, double intensity,
                                    double irradiance[3]) {
  const size_t N = m.grid.size(), F = size_t(m.functions()), C = size_t(m.clusters);
  const std::vector<double> e = env_grid_splat(m.grid, env);
  // Per cluster, function and channel: (intensity/π) Σ_l e_l B(L_l).
  std::vector<float> E(C * F * 3, 0.0f);
  const double s = intensity / std::numbers::pi;
  parallel_blocks(C, 16, [&](size_t c0, size_t c1) {
    for (size_t c = c0; c < c1; ++c)
      for (size_t j = 0; j < F; ++j)
        for (int ch = 0; ch < 3; ++ch) {
          double v = 0;
          for (size_t l = 0; l < N; ++l)
            v += e[l * 3 + size_t(ch)] * m.function_row(uint32_t(c), l)[j];
          E[(c * F + j) * 3 + size_t(ch)] = float(v * s);
        }
  });
  if (irradiance) {
    irradiance[0] = irradiance[1] = irradiance[2] = 0;
    for (size_t l = 0; l < N; ++l)
      for (int c = 0; c < 3; ++c) irradiance[c] += e[l * 3 + size_t(c)];
  }
  return E;
}

std::unique_ptr<RelightModel> make_model(CpcaModel model) {
  return std::make_unique<CpcaRelightModel>(std::move(model));
}

}  // namespace pano
