// The streamed clustered-PCA fit of a bake (cpca.hpp fit_cpca_stream): the cluster grid in
// memory, then every grid light once through the per-cluster range.
#include <immintrin.h>
#include <tbb/parallel_for.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>

#include "cpca_fit_internal.hpp"
#include "panorelight/bake/bake_replay.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/memlimit.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/core/parallel.hpp"
#include "panorelight/core/progress.hpp"
#include "panorelight/fit/cpca.hpp"
#include "panorelight/tiles/tiles.hpp"

namespace fs = std::filesystem;

namespace pano {
namespace {

using namespace cpca_detail;

// Lights rendered at once (each render is itself parallel over pixels).
constexpr size_t kBatch = 16;

// In place: every value rounded to half and back, as ref/NNNN.exr and tile stores hold it.
void round_to_half(float* v, size_t n) {
  thread_local std::vector<uint16_t> h;
  h.resize(n);
  floats_to_half(v, h.data(), n);
  half_to_floats(h.data(), v, n);
}

// Lat-long bakes of up to this many lights are clustered on their own grid (the tile-store fit,
// bit for bit). Attic, 1024x256, latlong:32x64, cpca 1024x2 u8, 7 held-out suns: clustered on
// 16x32 29.6 dB, on 32x64 30.05 dB (5.6 GB peak instead of 1.6 GB); denser grids keep 16x32
// (64x128 clustered on 32x64: +1.0 dB, but 358 s and 5.6 GB against 185 s and 1.6 GB).
constexpr size_t kOwnClusterGridLights = 2048;

std::string default_cluster_grid(const LightGrid& g) {
  // Fibonacci and Gauss bakes: clustered on latlong:16x32, the grid a seed-size bake uses.
  if (g.kind != GridKind::LatLong && g.kind != GridKind::HemiLatLong) return "latlong:16x32";
  if (g.size() <= kOwnClusterGridLights) return g.spec();
  if (g.kind == GridKind::HemiLatLong)
    return fmt::format("hemi-latlong:{}x{}", std::min(g.n_theta, 8), std::min(g.n_phi, 32));
  return fmt::format("latlong:{}x{}", std::min(g.n_theta, 16), std::min(g.n_phi, 32));
}

// Renders grid lights [0, n) of `grid` in batches; fn(first, count, images) per batch, in
// light order. Adds the seconds spent rendering to *render_seconds when given.
void render_lights(const BakeReplay& rp, const LightGrid& grid, Progress* bar,
                   const std::function<void(size_t, size_t, std::vector<std::vector<float>>&)>& fn,
                   double* render_seconds = nullptr) {
  const size_t P = rp.baker->primary().count, n = grid.size();
  std::vector<std::vector<float>> img(kBatch, std::vector<float>(P * 3));
  for (size_t b0 = 0; b0 < n; b0 += kBatch) {
    const size_t nb = std::min(kBatch, n - b0);
    const auto t0 = std::chrono::steady_clock::now();
    tbb::parallel_for(size_t(0), nb, [&](size_t i) {
      Light l;
      l.type = LightType::Directional;
      l.direction = grid.dirs[b0 + i];
      rp.baker->render(l, img[i].data());
      round_to_half(img[i].data(), P * 3);
    });
    if (render_seconds)
      *render_seconds +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    fn(b0, nb, img);
    if (bar) bar->advance(nb);
  }
}

// Step 1 on the cluster grid: its lights rendered, held pixel-major (half), then the
// responses pixel block by pixel block.
Responses cluster_grid_responses(const BakeReplay& rp, const LightGrid& cg, Progress* bar) {
  const size_t P = rp.baker->primary().count, N = cg.size();
  std::vector<uint16_t> held(P * N * 3);
  render_lights(rp, cg, bar, [&](size_t b0, size_t nb, std::vector<std::vector<float>>& img) {
    parallel_blocks(P, kBlock, [&](size_t lo, size_t hi) {
      for (size_t i = 0; i < nb; ++i)
        for (size_t p = lo; p < hi; ++p)
          for (int c = 0; c < 3; ++c)
            held[(p * N + b0 + i) * 3 + size_t(c)] =
                _cvtss_sh(img[i][p * 3 + size_t(c)], _MM_FROUND_TO_NEAREST_INT);
    });
  });
  Responses r;
  r.resize(P, N);
  std::vector<double> sw(N);
  for (size_t l = 0; l < N; ++l) sw[l] = std::sqrt(cg.weights[l]);
  const size_t nblocks = (P + kBlock - 1) / kBlock;
  std::vector<double> part(nblocks * 2, 0.0);
  parallel_blocks(P, kBlock, [&](size_t lo, size_t hi) {
    std::vector<float> T(N * 3);
    for (size_t p = lo; p < hi; ++p) {
      for (size_t q = 0; q < N * 3; ++q) T[q] = _cvtsh_ss(held[p * N * 3 + q]);
      pixel_response(T.data(), cg, sw, p, r, part[lo / kBlock * 2], part[lo / kBlock * 2 + 1]);
    }
  });
  for (size_t b = 0; b < nblocks; ++b)
    r.energy += part[b * 2], r.colour_residual += part[b * 2 + 1];
  return r;
}

// Per cluster an orthonormal basis (n_c × r) of the pixel space its top t + oversample
// cluster-grid functions span.
std::vector<MatF> cluster_ranges(const Clustering& k, const std::vector<std::vector<uint32_t>>& m,
                                 const CpcaOptions& opt) {
  std::vector<MatF> U(size_t(k.C));
  const int want = opt.terms + opt.oversample;
  parallel_blocks(size_t(k.C), 1, [&](size_t lo, size_t hi) {
    for (size_t c = lo; c < hi; ++c) {
      if (m[c].empty()) continue;
      const int r = std::min<int>({want, int(k.Z.cols()), int(m[c].size())});
      MatF Zc = gather_rows(k.Z, m[c]);
      MatD K = (Zc.transpose() * Zc).cast<double>();
      MatF Q0 = k.V * top_eigenvectors((K + K.transpose()) * 0.5, r).cast<float>();
      MatF Xc = gather_rows(k.Xn, m[c]);
      MatF Yc = Xc * full_functions(Xc, Q0, opt.power_iterations);
      Eigen::HouseholderQR<MatD> qr(Yc.cast<double>());
      MatD Q = qr.householderQ() * MatD::Identity(Yc.rows(), r);
      U[c] = Q.cast<float>();
    }
  });
  return U;
}

}  // namespace

FitInfo fit_cpca_stream(const std::string& bake_dir, const std::string& out_dir,
                        const CpcaOptions& opt, const std::string& tool, Progress* bar,
                        BakeReplay* replay) {
  auto t0 = std::chrono::steady_clock::now();
  const std::string mf = path_join(bake_dir, "manifest.json");
  const BakeManifest bake = read_manifest(bake_dir);
  LightGrid own_grid;
  if (!opt.fit_grid.empty()) {
    try {
      own_grid = make_grid(opt.fit_grid);
    } catch (const Error& e) {
      throw_usage("the fit grid: {}", e.what());
    }
  }
  const LightGrid& grid = opt.fit_grid.empty() ? bake.grid : own_grid;
  check_options(opt, grid.size(), mf);
  if (opt.oversample < 0 || opt.oversample > 64)
    throw_usage("--oversample must be 0..64 (got {})", opt.oversample);
  const std::string cg_spec =
      opt.cluster_grid.empty() ? default_cluster_grid(grid) : opt.cluster_grid;
  LightGrid cg;
  try {
    cg = make_grid(cg_spec);
  } catch (const Error& e) {
    throw_usage("--cluster-grid: {}", e.what());
  }
  if (cg.kind != GridKind::LatLong && cg.kind != GridKind::HemiLatLong)
    throw_usage("--cluster-grid must be a lat-long grid (latlong or hemi-latlong), not '{}'",
                cg.spec());
  if (size_t(opt.terms) > cg.size())
    throw_usage("--terms {} but the cluster grid {} has only {} lights", opt.terms, cg.spec(),
                cg.size());
  const bool same = cg.spec() == grid.spec();
  const size_t P = size_t(bake.pano.width) * size_t(bake.pano.height), N = grid.size();
  const size_t Nc = cg.size();
  const int t = opt.terms, R = std::min<int>(opt.reduce, int(Nc));
  const uint64_t rmax = uint64_t(t + opt.oversample);
  uint64_t estimate = uint64_t(P) * Nc * (6 + 8) + uint64_t(P) * uint64_t(R) * 8 +
                      uint64_t(opt.clusters) * rmax * N * 4 + kBatch * uint64_t(P) * 12 +
                      uint64_t(P) * (rmax * 4 + 200) + (256ull << 20);
  check_max_memory(mf, estimate, opt.max_memory,
                   fmt::format("{}x{} pixels, {} lights, cluster grid {}", bake.pano.width,
                               bake.pano.height, N, cg.spec()));

  std::optional<BakeReplay> own;
  if (!replay) own.emplace(replay_bake(bake_dir));
  BakeReplay& rp = replay ? *replay : *own;
  const RenderPart part = rp.baker->part();
  if (opt.indirect_only) {
    if (!rp.baker->indirect())
      throw_input(mf, "the bake has no bounces (--bounces 0): no indirect light to fit");
    rp.baker->set_part(RenderPart::Indirect);
  }
  struct RestorePart {
    Baker& b;
    RenderPart p;
    ~RestorePart() { b.set_part(p); }
  } restore{*rp.baker, part};
  if (bar) bar->set_total(same ? Nc : Nc + N, "lights");
  Responses r = cluster_grid_responses(rp, cg, bar);
  Clustering k = cluster_pixels(r, opt, mf, nullptr);
  const int C = k.C;

  FitResult f;
  double seconds_dense = 0, seconds_render = 0;
  const double seconds_cluster =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (same) {
    f = fit_functions(r, k, opt);
  } else {
    auto m = members(k.cl, k.active, C);
    std::vector<MatF> U = cluster_ranges(k, m, opt);
    // Free what the dense pass does not need.
    k.Xn = MatF();
    k.Z = MatF();
    r.X = MatF();
    // Y_c = U_cᵀ X̂_c, and Yw_c = U_cᵀ D_c² X̂_c (D: the norms |x_p|) for the exact residual.
    std::vector<MatF> Y(static_cast<size_t>(C)), Yw(static_cast<size_t>(C));
    for (int c = 0; c < C; ++c) {
      Y[size_t(c)] = MatF::Zero(U[size_t(c)].cols(), Eigen::Index(N));
      Yw[size_t(c)] = Y[size_t(c)];
    }
    // Per cluster (index C: the pixels black under the cluster grid) Σ w|T|² and Σ s².
    std::vector<double> e_rgb(size_t(C) + 1, 0.0), e_s(size_t(C) + 1, 0.0);
    std::vector<uint32_t> inactive;
    for (size_t p = 0; p < P; ++p)
      if (!k.active[p]) inactive.push_back(uint32_t(p));
    auto td = std::chrono::steady_clock::now();
    render_lights(
        rp, grid, bar,
        [&](size_t b0, size_t nb, std::vector<std::vector<float>>& img) {
          parallel_blocks(size_t(C) + 1, 1, [&](size_t lo, size_t hi) {
            for (size_t c = lo; c < hi; ++c) {
              const std::vector<uint32_t>& mem = c < size_t(C) ? m[c] : inactive;
              for (size_t i = 0; i < nb; ++i) {
                const size_t l = b0 + i;
                const double w = grid.weights[l], sw = std::sqrt(w);
                double er = 0, es = 0;
                for (size_t q = 0; q < mem.size(); ++q) {
                  const size_t p = mem[q];
                  const float* T = &img[i][p * 3];
                  er += w * (double(T[0]) * T[0] + double(T[1]) * T[1] + double(T[2]) * T[2]);
                  if (c == size_t(C)) continue;
                  const float* a = &r.colour[p * 3];
                  const double s =
                      sw * (double(a[0]) * T[0] + double(a[1]) * T[1] + double(a[2]) * T[2]);
                  es += s * s;
                  const float sn = float(s / double(r.norm[p])), sw2 = float(s * double(r.norm[p]));
                  MatF &Yc = Y[c], &Ywc = Yw[c];
                  for (Eigen::Index j = 0; j < Yc.rows(); ++j) {
                    const float u = U[c](Eigen::Index(q), j);
                    Yc(j, Eigen::Index(l)) += u * sn;
                    Ywc(j, Eigen::Index(l)) += u * sw2;
                  }
                }
                e_rgb[c] += er;
                e_s[c] += es;
              }
            }
          });
        },
        &seconds_render);
    seconds_dense = std::chrono::duration<double>(std::chrono::steady_clock::now() - td).count();
    // Per cluster: Y = P Σ Qᵀ; functions Q_j, coefficients |x_p| (U P Σ)_p.
    f.F.assign(size_t(C), MatF());
    f.coeffs.assign(P * size_t(t), 0.0f);
    // Per cluster Σ|w_p|² and Σ_p x_p·(model_p): the model's squared error over every grid
    // light is Σ|x|² − 2·cross + Σ|w|² (the functions are orthonormal).
    std::vector<double> kept(size_t(C), 0.0), cross(size_t(C), 0.0);
    parallel_blocks(size_t(C), 1, [&](size_t lo, size_t hi) {
      for (size_t c = lo; c < hi; ++c) {
        f.F[c] = MatF::Zero(Eigen::Index(N), t);
        if (m[c].empty()) continue;
        const MatF& Yc = Y[c];
        const int rc = int(Yc.rows()), tj = std::min(t, rc);
        MatD G = (Yc * Yc.transpose()).cast<double>();
        MatD Pm = top_eigenvectors((G + G.transpose()) * 0.5, tj);
        MatD UP = U[c].cast<double>() * Pm;  // n_c × tj
        for (int j = 0; j < tj; ++j) {
          const double sigma2 = std::max(0.0, double(Pm.col(j).transpose() * G * Pm.col(j)));
          const double sigma = std::sqrt(sigma2);
          if (!(sigma > 0)) continue;
          Eigen::VectorXd q = (Yc.transpose().cast<double>() * Pm.col(j)) / sigma;
          Eigen::Index imax;
          q.cwiseAbs().maxCoeff(&imax);
          const double sign = q(imax) < 0 ? -1.0 : 1.0;
          f.F[c].col(j) = (q * sign).cast<float>();
          // Σ_p x_p·(w_pj B_j) = σ_j p_jᵀ Yw q_j.
          cross[c] += sigma * Pm.col(j).dot(Yw[c].cast<double>() * q);
          for (size_t i = 0; i < m[c].size(); ++i) {
            const size_t p = m[c][i];
            const double w = double(r.norm[p]) * UP(Eigen::Index(i), j) * sigma * sign;
            f.coeffs[p * size_t(t) + size_t(j)] = float(w);
            kept[c] += w * w;
          }
        }
      }
    });
    double model_err = 0;
    for (int c = 0; c < C; ++c)
      model_err += std::max(0.0, e_s[size_t(c)] - 2.0 * cross[size_t(c)] + kept[size_t(c)]);
    f.C = C;
    f.t = t;
    f.active = &k.active;
    f.nactive = k.nactive;
    f.cl = &k.cl;
    f.colour = &r.colour;
    f.energy = 0;
    for (double e : e_rgb) f.energy += e;
    f.colour_residual = 0;
    for (int c = 0; c < C; ++c)
      f.colour_residual += std::max(0.0, e_rgb[size_t(c)] - e_s[size_t(c)]);
    f.basis_residual = model_err + e_rgb[size_t(C)];
    for (int c = 0; c < C; ++c) f.sizes.push_back(m[size_t(c)].size());
  }
  if (bar) bar->finish();
  f.width = bake.pano.width;
  f.height = bake.pano.height;
  f.grid = &grid;
  f.bake = &bake;
  f.bake_dir = bake_dir;

  FitInfo fi;
  fi.params = fit_params(opt);
  fi.params["cluster_grid"] = cg.spec();
  fi.params["oversample"] = opt.oversample;
  fi.params["bake"] = bake_dir;
  if (!opt.fit_grid.empty()) fi.params["fit_grid"] = grid.spec();
  if (opt.indirect_only) fi.params["part"] = "indirect (the bounces only)";
  fi.cpca.stream_cluster_grid = cg.spec();
  fi.cpca.stream_rule = same ? "the cluster grid is the bake's grid: the in-memory fit"
                             : "cluster grid in memory, then every grid light once through "
                               "each cluster's pixel range (randomised SVD)";
  fi = write_fit(f, out_dir, std::move(fi), tool);
  fi.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fi.seconds_cluster = seconds_cluster;  // replay, cluster grid, clustering
  fi.seconds_dense = seconds_dense;      // the pass over the bake's grid lights
  fi.seconds_dense_render = seconds_render;
  return fi;
}

}  // namespace pano
