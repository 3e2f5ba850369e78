// CPU relighting of a CPCA model (cpca.hpp, model.hpp): per pixel
//   T̃_p(L) = a'(p) · ( Σ_{j<t} w_j(p) B_{c,j}(L) + B_{c,t}(L) ),  c = c(p),
// with B(L) = Σ_taps weight · B(L_index) (grid_interp.hpp: bilinear on lat-long grids).
//   directional: the C·(t+1) interpolated function values once, then t + 1 multiply-adds per
//                pixel;
//   point:       the taps per pixel (L(p) = S − P(p)), each a run of t + 1 consecutive floats;
//   environment: E splatted onto the grid lights with the same taps (the adjoint of the
//                interpolation, so ∫ E B̃ dω is exact for the interpolated B̃ over the
//                environment's pixels), then per cluster and channel Σ_l e_l B(L_l).
// Pixels are processed in fixed blocks and each pixel's sums in a fixed order: the same bytes
// at any thread count.
#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "panorelight/cpca.hpp"
#include "panorelight/grid_interp.hpp"
#include "panorelight/model.hpp"
#include "panorelight/parallel.hpp"

namespace pano {
namespace {

constexpr size_t kGrain = 1024;  // 8-pixel blocks per parallel work item
constexpr size_t kL = size_t(kLanes);

class CpcaRelightModel : public RelightModel {
 public:
  explicit CpcaRelightModel(CpcaModel m) : m_(std::move(m)), interp_(m_.grid) {
    width = m_.width;
    height = m_.height;
    pano = m_.pano;
    emissive = m_.emissive;
    bake_hash = m_.bake_hash;
    source = m_.source;
    meta = m_.meta;
  }
  std::string basis() const override { return "cpca"; }
  std::string describe() const override {
    return fmt::format("cpca {} clusters x {} terms ({})", m_.clusters, m_.terms, m_.grid.spec());
  }
  uint64_t memory_bytes() const override {
    return m_.npixels() * (4 + 12 + 4 * uint64_t(m_.terms)) + m_.basis.size() * 4;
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
    for_pixels(acc, [&](size_t p, float out[3]) {
      const float* bc = &b[size_t(m_.cluster[p]) * F];
      const float s = dot_with_offset(&m_.coeffs[p * size_t(m_.terms)], bc);
      for (int c = 0; c < 3; ++c) out[c] = m_.colour[p * 3 + size_t(c)] * s * lc[c];
    });
  }

  void add_point(const PointMap& pts, const Light& light, RelightAccum& acc) const override {
    const size_t F = size_t(m_.functions());
    const float lc[3] = {float(light.color.x), float(light.color.y), float(light.color.z)};
    for_pixels(acc, [&](size_t p, float out[3]) {
      out[0] = out[1] = out[2] = 0.0f;
      const size_t b = p / kL, lane = p % kL;
      const float* d = &pts.data[b * 4 * kL];
      if (!(d[3 * kL + lane] > 0.5f)) return;
      const glm::dvec3 P(d[lane], d[kL + lane], d[2 * kL + lane]);
      const glm::dvec3 L = light.position - P;
      const double dist = std::sqrt(L.x * L.x + L.y * L.y + L.z * L.z);
      if (!(dist > 1e-6)) return;
      const float scale = float(light.scale_toward(L, dist));
      if (scale == 0.0f) return;
      const GridTaps tp = interp_.taps(L);
      const uint32_t c = m_.cluster[p];
      const float* w = &m_.coeffs[p * size_t(m_.terms)];
      float s = 0;
      for (int k = 0; k < 4; ++k)
        if (tp.weight[k] != 0.0f)
          s += tp.weight[k] * dot_with_offset(w, m_.function_row(c, tp.index[k]));
      (void)F;
      for (int q = 0; q < 3; ++q) out[q] = m_.colour[p * 3 + size_t(q)] * s * scale * lc[q];
    });
  }

  nlohmann::ordered_json add_environment(const EnvImage& env, double intensity,
                                         RelightAccum& acc) const override {
    const size_t N = m_.grid.size(), F = size_t(m_.functions()), C = size_t(m_.clusters);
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
          const GridTaps tp = interp_.taps(ep.dir);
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
    // Per cluster, function and channel: (intensity/π) Σ_l e_l B(L_l).
    std::vector<float> E(C * F * 3, 0.0f);
    const double s = intensity / std::numbers::pi;
    parallel_blocks(C, 16, [&](size_t c0, size_t c1) {
      for (size_t c = c0; c < c1; ++c)
        for (size_t j = 0; j < F; ++j)
          for (int ch = 0; ch < 3; ++ch) {
            double v = 0;
            for (size_t l = 0; l < N; ++l)
              v += e[l * 3 + size_t(ch)] * m_.function_row(uint32_t(c), l)[j];
            E[(c * F + j) * 3 + size_t(ch)] = float(v * s);
          }
    });
    for_pixels(acc, [&](size_t p, float out[3]) {
      const float* Ec = &E[size_t(m_.cluster[p]) * F * 3];
      const float* w = &m_.coeffs[p * size_t(m_.terms)];
      for (int ch = 0; ch < 3; ++ch) {
        float v = Ec[size_t(m_.terms) * 3 + size_t(ch)];
        for (int j = 0; j < m_.terms; ++j) v += w[j] * Ec[size_t(j) * 3 + size_t(ch)];
        out[ch] = m_.colour[p * 3 + size_t(ch)] * v;
      }
    });
    double total[3] = {0, 0, 0};
    for (size_t l = 0; l < N; ++l)
      for (int c = 0; c < 3; ++c) total[c] += e[l * 3 + size_t(c)];
    return {{"projection", "radiance splatted onto the grid lights by the interpolation taps"},
            {"irradiance_integral", {total[0], total[1], total[2]}}};
  }

 private:
  // Σ_{j<t} w_j f_j + f_t.
  float dot_with_offset(const float* w, const float* f) const {
    float s = f[m_.terms];
    for (int j = 0; j < m_.terms; ++j) s += w[j] * f[j];
    return s;
  }

  // acc += fn(p) for every pixel, over fixed blocks of 8-pixel blocks.
  template <class Fn>
  void for_pixels(RelightAccum& acc, const Fn& fn) const {
    if (acc.width != width || acc.height != height)
      throw std::invalid_argument("cpca relight: accumulator size differs from the model's");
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

  CpcaModel m_;
  GridInterpolator interp_;
};

}  // namespace

std::unique_ptr<RelightModel> make_model(CpcaModel model) {
  return std::make_unique<CpcaRelightModel>(std::move(model));
}

}  // namespace pano
