// SH fit (shfit.hpp): exactness on band-limited tiles, windows, leave-one-out, and ridge vs
// least squares on an upper-hemisphere grid after 8-bit packing.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "panorelight/core/error.hpp"
#include "panorelight/fit/shfit.hpp"
#include "panorelight/math/lightgrid.hpp"
#include "panorelight/math/sh.hpp"

using namespace pano;

namespace {

FitOptions opts(int k, const std::string& method, const std::string& window = "none") {
  FitOptions o;
  o.k = k;
  parse_fit_method(method, o);
  parse_window(window, o);
  return o;
}

// A band-limited tile per channel: T_c(L) = Σ_i c_ic Y_i(L), with fixed pseudo-random c.
std::vector<double> random_coeffs(int k, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> c(size_t(k) * 3);
  for (double& v : c) v = u(rng);
  return c;
}

std::vector<double> eval_tile(const LightGrid& g, int k, const std::vector<double>& c) {
  std::vector<double> t(g.size() * 3, 0.0), y(static_cast<size_t>(k));
  for (size_t j = 0; j < g.size(); ++j) {
    sh_eval(g.dirs[j], k, y.data());
    for (int i = 0; i < k; ++i)
      for (int ch = 0; ch < 3; ++ch) t[j * 3 + ch] += c[size_t(i) * 3 + ch] * y[size_t(i)];
  }
  return t;
}

double rms(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x * x;
  return std::sqrt(s / double(v.size()));
}

}  // namespace

// Every band-limited tile of band <= L is reproduced by every method on grids exact to 2L:
// Fejér latlong:16x32 (exact to L = 7, k = 64) and Gauss gauss:8 (exact to L = 7 for k <= 64).
// Double path (P applied in double): tolerance 1e-9 relative to the coefficients' RMS
// (the projection is exact up to rounding, ~1e-13 seen). Float kernel on float tiles in memory
// (project_pixels): tolerance 4e-6 relative to the RMS (float FMA sums over 512 lights;
// worst seen 1.6e-6 at k = 64 on latlong:16x32).
TEST(ShFit, BandLimitedTileFittedExactly) {
  for (const char* spec : {"latlong:16x32", "gauss:8"}) {
    LightGrid g = make_grid(spec);
    for (int k : {1, 4, 9, 16, 25, 36, 49, 64}) {
      std::vector<double> c = random_coeffs(k, unsigned(k));
      std::vector<double> t = eval_tile(g, k, c);
      for (const char* method : {"quadrature", "lsq", "ridge:0"}) {
        ShProjection P = make_projection(g, opts(k, method));
        EXPECT_NEAR(P.condition, 1.0, 1e-9) << spec << " k=" << k;  // G = I on exact grids
        double scale = rms(c), worst = 0, worst_f = 0;
        std::vector<float> tf(t.begin(), t.end()), cf(size_t(k) * 3);
        FitScratch s;
        project_pixels(P, tf.data(), 1, cf.data(), s);
        for (int i = 0; i < k; ++i)
          for (int ch = 0; ch < 3; ++ch) {
            double v = 0;
            for (size_t j = 0; j < g.size(); ++j)
              v += P.P[size_t(i) * g.size() + j] * t[j * 3 + ch];
            worst = std::max(worst, std::abs(v - c[size_t(i) * 3 + ch]) / scale);
            worst_f =
                std::max(worst_f, std::abs(cf[size_t(i) * 3 + ch] - c[size_t(i) * 3 + ch]) / scale);
          }
        EXPECT_LT(worst, 1e-9) << spec << " k=" << k << " " << method;
        EXPECT_LT(worst_f, 4e-6) << spec << " k=" << k << " " << method << " (float kernel)";
      }
    }
  }
}

// The float kernel batches pixels in pairs; a pixel's result must not depend on the batch.
TEST(ShFit, KernelIndependentOfBatching) {
  LightGrid g = make_grid("latlong:6x12");
  ShProjection P = make_projection(g, opts(25, "lsq"));
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.f, 2.f);
  const size_t npix = 5;
  std::vector<float> tile(npix * g.size() * 3), all(npix * 25 * 3), one(25 * 3);
  for (float& v : tile) v = u(rng);
  FitScratch s;
  project_pixels(P, tile.data(), npix, all.data(), s);
  for (size_t p = 0; p < npix; ++p) {
    project_pixels(P, tile.data() + p * g.size() * 3, 1, one.data(), s);
    for (size_t q = 0; q < one.size(); ++q) EXPECT_EQ(one[q], all[p * 75 + q]);  // bitwise
  }
}

// Windows scale band l of an exact fit by the stated σ_l (tolerance 1e-9 relative).
TEST(ShFit, WindowsScaleBands) {
  LightGrid g = make_grid("gauss:8");
  const int k = 16, band = 3;
  std::vector<double> c = random_coeffs(k, 7);
  std::vector<double> t = eval_tile(g, k, c);
  const double pi = std::numbers::pi;
  struct Case {
    const char* name;
    double expect[4];
  } cases[] = {
      {"hanning", {1.0, 0.5 * (1 + std::cos(pi / 4)), 0.5, 0.5 * (1 + std::cos(3 * pi / 4))}},
      {"lanczos",
       {1.0, std::sin(pi / 4) / (pi / 4), std::sin(pi / 2) / (pi / 2),
        std::sin(3 * pi / 4) / (3 * pi / 4)}},
      {"sloan:0.01", {1.0, 1 / (1 + 0.01 * 4), 1 / (1 + 0.01 * 36), 1 / (1 + 0.01 * 144)}},
  };
  for (const Case& cs : cases) {
    ShProjection P = make_projection(g, opts(k, "lsq", cs.name));
    for (int l = 0; l <= band; ++l) {
      EXPECT_NEAR(window_weight(P.opt.window, P.opt.window_lambda, l, band), cs.expect[l], 1e-12);
      for (int m = -l; m <= l; ++m) {
        int i = sh_index(l, m);
        double v = 0;
        for (size_t j = 0; j < g.size(); ++j) v += P.P[size_t(i) * g.size() + j] * t[j * 3];
        EXPECT_NEAR(v, cs.expect[l] * c[size_t(i) * 3], 1e-9) << cs.name << " i=" << i;
      }
    }
  }
}

// The leave-one-out residual r_j/(1 − H_jj) equals refitting without light j and predicting
// there (weighted least squares and ridge; tolerance 1e-8 absolute on values of order 1).
TEST(ShFit, LeaveOneOutMatchesRefit) {
  LightGrid g = make_grid("fibonacci:40");
  const int k = 9;
  std::vector<double> T(g.size());
  for (size_t j = 0; j < g.size(); ++j)
    T[j] = std::max(0.0, glm::dot(g.dirs[j], glm::normalize(glm::dvec3(0.3, 0.5, 0.8))));
  for (const char* method : {"lsq", "ridge:0.05"}) {
    ShProjection P = make_projection(g, opts(k, method));
    for (size_t out : {size_t(0), size_t(17), size_t(39)}) {
      // Full fit residual at `out`.
      double fit = 0;
      for (int i = 0; i < k; ++i) {
        double ci = 0;
        for (size_t j = 0; j < g.size(); ++j) ci += P.P[size_t(i) * g.size() + j] * T[j];
        fit += ci * P.Y[out * k + size_t(i)];
      }
      double loo_formula = (T[out] - fit) / (1.0 - P.hat_diag[out]);
      // Refit on the grid without `out`.
      LightGrid h = g;
      h.dirs.erase(h.dirs.begin() + std::ptrdiff_t(out));
      h.weights.erase(h.weights.begin() + std::ptrdiff_t(out));
      std::vector<double> Th = T;
      Th.erase(Th.begin() + std::ptrdiff_t(out));
      ShProjection Q = make_projection(h, opts(k, method));
      double pred = 0;
      for (int i = 0; i < k; ++i) {
        double ci = 0;
        for (size_t j = 0; j < h.size(); ++j) ci += Q.P[size_t(i) * h.size() + j] * Th[j];
        pred += ci * P.Y[out * k + size_t(i)];
      }
      EXPECT_NEAR(loo_formula, T[out] - pred, 1e-8) << method << " light " << out;
    }
  }
}

TEST(ShFit, BadOptionsRefused) {
  LightGrid g = make_grid("latlong:8x16");
  for (int k : {0, 2, 15, 65, 81}) {
    try {
      FitOptions o = opts(1, "lsq");
      o.k = k;
      make_projection(g, o);
      ADD_FAILURE() << "k=" << k << " accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), Exit::Usage);
      EXPECT_NE(std::string(e.what()).find("square"), std::string::npos);
    }
  }
  FitOptions o;
  EXPECT_THROW(parse_fit_method("ridge:-1", o), Error);
  EXPECT_THROW(parse_fit_method("newton", o), Error);
  EXPECT_THROW(parse_window("sloan:x", o), Error);
  EXPECT_THROW(parse_window("gauss", o), Error);
  // lsq with fewer lights than coefficients is singular: refused as bad input.
  FitOptions big = opts(64, "lsq");
  try {
    make_projection(make_grid("fibonacci:20"), big);
    ADD_FAILURE() << "singular lsq accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::BadInput);
  }
}

// Upper-hemisphere grid: plain least squares is ill-conditioned; ridge gives far smaller
// coefficients and, after 8-bit packing with per-map scale and bias (simulated here as
// pano-pack's per-map encoding: q = round((c − min)/(max − min)·255)), far lower relit error
// at held-out upper-hemisphere directions. Tiles: 300 pixels albedo·max(0, N·L)·V(L), N random
// over the sphere, V a hard shadow (a blocker cone of half-angle 37° in the upper
// hemisphere), on hemi-latlong:8x32; ridge λ = kDefaultHemiLambda.
namespace {
struct HemiResult {
  double cond, coef_lsq, coef_ridge, relit_lsq, relit_ridge;
};

HemiResult hemisphere_experiment(int k) {
  LightGrid g = make_grid("hemi-latlong:8x32");
  ShProjection lsq = make_projection(g, opts(k, "lsq"));
  ShProjection ridge = make_projection(g, opts(k, fmt::format("ridge:{}", kDefaultHemiLambda)));
  std::mt19937 rng(11);
  std::normal_distribution<double> nd;
  std::uniform_real_distribution<double> ua(0.2, 0.9);
  const size_t npix = 300;
  std::vector<glm::dvec3> normals(npix), blockers(npix);
  std::vector<double> albedo(npix);
  for (size_t p = 0; p < npix; ++p) {
    normals[p] = glm::normalize(glm::dvec3(nd(rng), nd(rng), nd(rng)));
    blockers[p] = glm::normalize(glm::dvec3(nd(rng), nd(rng), std::abs(nd(rng))));
    albedo[p] = ua(rng);
  }
  auto truth = [&](size_t p, const glm::dvec3& L) {
    double vis = glm::dot(blockers[p], L) > 0.8 ? 0.0 : 1.0;
    return vis * albedo[p] * std::max(0.0, glm::dot(normals[p], L));
  };
  // Held-out directions: upper hemisphere, z in [0.05, 1], off the grid (random).
  std::vector<glm::dvec3> held;
  while (held.size() < 200) {
    glm::dvec3 d = glm::normalize(glm::dvec3(nd(rng), nd(rng), nd(rng)));
    if (d.z >= 0.05) held.push_back(d);
  }
  auto evaluate = [&](const ShProjection& P, double& coef_rms, double& relit_rms) {
    const size_t kk = size_t(k);
    std::vector<double> C(npix * kk);
    for (size_t p = 0; p < npix; ++p)
      for (size_t i = 0; i < kk; ++i) {
        double v = 0;
        for (size_t j = 0; j < g.size(); ++j) v += P.P[i * g.size() + j] * truth(p, g.dirs[j]);
        C[p * kk + i] = v;
      }
    double s = 0;
    for (double v : C) s += v * v;
    coef_rms = std::sqrt(s / double(C.size()));
    for (size_t i = 0; i < kk; ++i) {  // 8-bit per-map packing and decoding
      double lo = 1e300, hi = -1e300;
      for (size_t p = 0; p < npix; ++p) {
        lo = std::min(lo, C[p * kk + i]);
        hi = std::max(hi, C[p * kk + i]);
      }
      double scale = hi > lo ? hi - lo : 1.0;
      for (size_t p = 0; p < npix; ++p)
        C[p * kk + i] = lo + std::round((C[p * kk + i] - lo) / scale * 255.0) / 255.0 * scale;
    }
    double e = 0;
    std::vector<double> y(kk);
    for (const auto& L : held) {
      sh_eval(L, k, y.data());
      for (size_t p = 0; p < npix; ++p) {
        double v = 0;
        for (size_t i = 0; i < kk; ++i) v += C[p * kk + i] * y[i];
        e += (v - truth(p, L)) * (v - truth(p, L));
      }
    }
    relit_rms = std::sqrt(e / double(held.size() * npix));
  };
  HemiResult r;
  r.cond = lsq.condition;
  evaluate(lsq, r.coef_lsq, r.relit_lsq);
  evaluate(ridge, r.coef_ridge, r.relit_ridge);
  std::printf(
      "hemi-latlong:8x32 k=%d: cond %.3g; coef RMS lsq %.4g ridge %.4g; relit RMS after "
      "8-bit lsq %.4g ridge %.4g\n",
      k, r.cond, r.coef_lsq, r.coef_ridge, r.relit_lsq, r.relit_ridge);
  return r;
}
}  // namespace

// At k = 49 the ill-conditioning dominates: ridge's coefficient RMS below 1/20 of lsq's and its
// relit RMS error below 1/3 of lsq's (seen: 0.086 vs 10.6, 0.035 vs 0.24).
TEST(ShFit, RidgeBeatsLeastSquaresOnHemisphere) {
  HemiResult r = hemisphere_experiment(49);
  EXPECT_GT(r.cond, kIllConditioned);  // detected as ill-conditioned
  EXPECT_LT(r.coef_ridge, r.coef_lsq / 20);
  EXPECT_LT(r.relit_ridge, r.relit_lsq / 3);
}

// At k = 16 the grid is milder (cond ~6e3): ridge still halves the coefficient RMS (seen 0.163
// vs 0.349) and costs no relit accuracy (within 10% of lsq's; seen 0.0456 vs 0.0444).
TEST(ShFit, RidgeOnHemisphereAtK16) {
  HemiResult r = hemisphere_experiment(16);
  EXPECT_GT(r.cond, kIllConditioned);
  EXPECT_LT(r.coef_ridge, r.coef_lsq / 2);
  EXPECT_LT(r.relit_ridge, r.relit_lsq * 1.1);
}
