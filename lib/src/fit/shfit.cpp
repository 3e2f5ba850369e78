// SH fit: options, windows, the projection matrix (double, Eigen) and the streamed fit of a
// tile store into fit/ (shfit.hpp). The float kernels are in shfit_kernel.cpp.
#include "panorelight/fit/shfit.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <numbers>

#include "panorelight/bake/pointlight_file.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/hash.hpp"
#include "panorelight/core/memlimit.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/core/parallel.hpp"
#include "panorelight/core/progress.hpp"
#include "panorelight/fit/shmap.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/sh.hpp"
#include "panorelight/tiles/tiles.hpp"

namespace fs = std::filesystem;

namespace pano {

namespace {

double parse_param(const std::string& s, const std::string& what) {
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(s, &used);
  } catch (...) {
    used = 0;
  }
  if (used != s.size() || s.empty() || !std::isfinite(v) || v < 0)
    throw_usage("bad {} '{}': expected a finite number >= 0", what, s);
  return v;
}

std::string fmt_g(double v) {
  return fmt::format("{:g}", v);
}

}  // namespace

void parse_fit_method(const std::string& s, FitOptions& o) {
  o.method_given = true;
  o.lambda = 0;
  if (s == "quadrature") {
    o.method = FitMethod::Quadrature;
  } else if (s == "lsq") {
    o.method = FitMethod::LeastSquares;
  } else if (s.rfind("ridge:", 0) == 0) {
    o.method = FitMethod::Ridge;
    o.lambda = parse_param(s.substr(6), "ridge lambda");
  } else if (s == "ridge") {
    o.method = FitMethod::Ridge;
    o.lambda = kDefaultHemiLambda;
  } else {
    throw_usage("bad --method '{}': expected quadrature, lsq or ridge:LAMBDA", s);
  }
}

void parse_window(const std::string& s, FitOptions& o) {
  o.window_lambda = 0;
  if (s == "none") {
    o.window = ShWindow::None;
  } else if (s == "hanning") {
    o.window = ShWindow::Hanning;
  } else if (s == "lanczos") {
    o.window = ShWindow::Lanczos;
  } else if (s.rfind("sloan:", 0) == 0) {
    o.window = ShWindow::Sloan;
    o.window_lambda = parse_param(s.substr(6), "sloan lambda");
  } else {
    throw_usage("bad --window '{}': expected none, hanning, lanczos or sloan:LAMBDA", s);
  }
}

std::string fit_method_name(const FitOptions& o) {
  switch (o.method) {
    case FitMethod::Quadrature:
      return "quadrature";
    case FitMethod::LeastSquares:
      return "lsq";
    case FitMethod::Ridge:
      return "ridge:" + fmt_g(o.lambda);
  }
  return "?";
}

std::string window_name(const FitOptions& o) {
  switch (o.window) {
    case ShWindow::None:
      return "none";
    case ShWindow::Hanning:
      return "hanning";
    case ShWindow::Lanczos:
      return "lanczos";
    case ShWindow::Sloan:
      return "sloan:" + fmt_g(o.window_lambda);
  }
  return "?";
}

FitOptions sh_fit_options(const FitInfo& fit) {
  FitOptions o;
  o.k = fit.k;
  o.method_given = true;
  if (fit.sh.method == "quadrature") {
    o.method = FitMethod::Quadrature;
  } else if (fit.sh.method == "lsq") {
    o.method = FitMethod::LeastSquares;
  } else if (fit.sh.method == "ridge") {
    o.method = FitMethod::Ridge;
    o.lambda = fit.sh.lambda;
  } else {
    throw_input("fit.json", "method '{}' is not an SH projection (quadrature, lsq, ridge)",
                fit.sh.method);
  }
  try {
    parse_window(fit.sh.window, o);
  } catch (const Error& e) {
    throw_input("fit.json", "{}", e.what());
  }
  return o;
}

double window_weight(ShWindow w, double lambda, int l, int band) {
  const double pi = std::numbers::pi;
  double x = double(l) / double(band + 1);
  switch (w) {
    case ShWindow::None:
      return 1.0;
    case ShWindow::Hanning:
      return 0.5 * (1.0 + std::cos(pi * x));
    case ShWindow::Lanczos:
      return l == 0 ? 1.0 : std::sin(pi * x) / (pi * x);
    case ShWindow::Sloan:
      return 1.0 / (1.0 + lambda * double(l * l) * double((l + 1) * (l + 1)));
  }
  return 1.0;
}

ShProjection make_projection(const LightGrid& grid, const FitOptions& opt) {
  ShProjection R;
  R.opt = opt;
  R.k = opt.k;
  R.band = sh_band_for_count(opt.k);
  if (R.band < 0) throw_usage("k must be a square 1..64 (got {})", opt.k);
  const int k = R.k;
  const size_t N = grid.size();
  R.lights = N;
  if (N == 0) throw_input("", "the light grid is empty");

  Eigen::MatrixXd Y(static_cast<Eigen::Index>(N), k);
  std::vector<double> row(static_cast<size_t>(k));
  for (size_t j = 0; j < N; ++j) {
    sh_eval(grid.dirs[j], k, row.data());
    for (int i = 0; i < k; ++i) Y(Eigen::Index(j), i) = row[size_t(i)];
  }
  Eigen::VectorXd w(static_cast<Eigen::Index>(N));
  for (size_t j = 0; j < N; ++j) w(Eigen::Index(j)) = grid.weights[j];
  Eigen::MatrixXd YtW = Y.transpose() * w.asDiagonal();  // k×N
  Eigen::MatrixXd G = YtW * Y;                           // k×k
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(G, Eigen::EigenvaluesOnly);
  R.gram_min_eig = es.eigenvalues().minCoeff();
  R.gram_max_eig = es.eigenvalues().maxCoeff();
  R.condition = R.gram_min_eig > 0 ? R.gram_max_eig / R.gram_min_eig
                                   : std::numeric_limits<double>::infinity();

  Eigen::MatrixXd P;
  switch (opt.method) {
    case FitMethod::Quadrature:
      P = YtW;
      R.fit_condition = R.condition;
      break;
    case FitMethod::LeastSquares:
      if (N < size_t(k))
        throw_input("", "lsq needs at least k = {} grid lights, the grid '{}' has {}", k,
                    grid.spec(), N);
      if (!(R.condition < 1e14))
        throw_input("",
                    "grid '{}': the weighted Gram matrix is singular for k = {} "
                    "(condition {:.3g}); use --method ridge:LAMBDA",
                    grid.spec(), k, R.condition);
      P = G.ldlt().solve(YtW);
      R.fit_condition = R.condition;
      break;
    case FitMethod::Ridge: {
      Eigen::MatrixXd A = G + opt.lambda * Eigen::MatrixXd::Identity(k, k);
      double lo = R.gram_min_eig + opt.lambda, hi = R.gram_max_eig + opt.lambda;
      R.fit_condition = lo > 0 ? hi / lo : std::numeric_limits<double>::infinity();
      if (!(R.fit_condition < 1e14))
        throw_input("",
                    "grid '{}': G + lambda I is singular for k = {} (lambda {:g}); use a "
                    "larger lambda",
                    grid.spec(), k, opt.lambda);
      P = A.ldlt().solve(YtW);
      break;
    }
  }
  for (int l = 0; l <= R.band; ++l) {
    double s = window_weight(opt.window, opt.window_lambda, l, R.band);
    for (int m = -l; m <= l; ++m) P.row(sh_index(l, m)) *= s;
  }

  R.P.resize(size_t(k) * N);
  R.Y.resize(N * size_t(k));
  R.hat_diag.resize(N);
  for (int i = 0; i < k; ++i)
    for (size_t j = 0; j < N; ++j) R.P[size_t(i) * N + j] = P(i, Eigen::Index(j));
  for (size_t j = 0; j < N; ++j) {
    double h = 0;
    for (int i = 0; i < k; ++i) {
      R.Y[j * size_t(k) + size_t(i)] = Y(Eigen::Index(j), i);
      h += Y(Eigen::Index(j), i) * P(i, Eigen::Index(j));
    }
    R.hat_diag[j] = h;
  }

  R.kp = (k + 7) / 8 * 8;
  R.np = (N + 7) / 8 * 8;
  R.Pt.assign(N * size_t(R.kp), 0.0f);
  R.Yt.assign(size_t(k) * R.np, 0.0f);
  R.w.assign(R.np, 0.0f);
  R.loo.assign(R.np, 0.0f);
  for (size_t j = 0; j < N; ++j) {
    for (int i = 0; i < k; ++i) {
      R.Pt[j * size_t(R.kp) + size_t(i)] = float(P(i, Eigen::Index(j)));
      R.Yt[size_t(i) * R.np + j] = float(Y(Eigen::Index(j), i));
    }
    R.w[j] = float(grid.weights[j]);
    double d = 1.0 - R.hat_diag[j];
    if (std::abs(d) < 1e-6)
      R.loo_defined = false;
    else
      R.loo[j] = float(1.0 / d);
  }
  return R;
}

// ---- the fit of a tile store ----------------------------------------------------------------

namespace {

// The fit's method: as given, else lsq, or ridge on an ill-conditioned grid (the conditioning
// of the plain weighted Gram matrix decides). Returns whether the grid is ill-conditioned.
bool choose_method(const LightGrid& grid, FitOptions& opt,
                   const std::function<void(const std::string&)>& warn) {
  FitOptions probe = opt;
  probe.method = FitMethod::Quadrature;
  probe.window = ShWindow::None;
  ShProjection q = make_projection(grid, probe);
  bool ill = !(q.condition < kIllConditioned) || grid.hemisphere();
  if (ill)
    warn(fmt::format(
        "grid '{}' is ill-conditioned for k = {} (condition number of the weighted "
        "Gram matrix {:.3g}{})",
        grid.spec(), opt.k, q.condition, grid.hemisphere() ? ", upper hemisphere only" : ""));
  if (!opt.method_given) {
    if (ill) {
      opt.method = FitMethod::Ridge;
      opt.lambda = kDefaultHemiLambda;
      warn(fmt::format("using --method ridge:{:g} (the default on ill-conditioned grids)",
                       kDefaultHemiLambda));
    } else {
      opt.method = FitMethod::LeastSquares;
    }
  }
  if (opt.method == FitMethod::Quadrature && grid.hemisphere())
    warn(
        "quadrature on an upper-hemisphere grid projects the tile times the hemisphere's "
        "indicator: expect large errors; ridge is advised");
  return ill;
}

// The projection of every tile: the maps, and the diagnostics reduced in tile order (the same
// at any thread count): per coefficient its RMS; [0] Σ w T², [1] Σ w r², [2] Σ w r_LOO².
struct Projected {
  Image maps;
  std::vector<double> coef_rms;
  double sums[3] = {0, 0, 0};
};

Projected project_store(const TileStoreReader& reader, const ShProjection& P, Progress* progress) {
  const TileLayout& L = reader.layout();
  const int k = P.k;
  const size_t ntiles = L.tile_count();
  Projected r;
  Image& maps = r.maps;
  maps = Image(L.width, L.height, {});
  maps.channels.clear();
  for (int i = 0; i < k; ++i)
    for (int c = 0; c < 3; ++c) maps.channels.push_back(shmap_channel(i, c));
  maps.data.assign(maps.npixels() * size_t(3 * k), 0.0f);

  std::vector<double> coef_sq(ntiles * size_t(k), 0.0), res(ntiles * 3, 0.0);
  if (progress) progress->set_total(ntiles, "fit");
  parallel_blocks(ntiles, 1, [&](size_t lo, size_t hi) {
    thread_local FitScratch scratch;
    thread_local std::vector<uint16_t> raw;
    thread_local std::vector<float> coeffs;
    for (size_t t = lo; t < hi; ++t) {
      reader.read_tile_raw(t, raw);
      int x0, y0, tw, th;
      L.tile_rect(t, x0, y0, tw, th);
      size_t npix = size_t(tw) * size_t(th);
      coeffs.resize(npix * size_t(k) * 3);
      project_pixels(P, raw.data(), npix, coeffs.data(), scratch);
      residual_sums(P, raw.data(), npix, coeffs.data(), scratch, &res[t * 3]);
      for (size_t p = 0; p < npix; ++p) {
        int x = x0 + int(p % size_t(tw)), y = y0 + int(p / size_t(tw));
        const float* src = &coeffs[p * size_t(k) * 3];
        float* dst = maps.px(x, y);
        for (int q2 = 0; q2 < 3 * k; ++q2) dst[q2] = src[q2];
        for (int i = 0; i < k; ++i)
          for (int c = 0; c < 3; ++c) {
            double v = src[i * 3 + c];
            coef_sq[t * size_t(k) + size_t(i)] += v * v;
          }
      }
      if (progress) progress->advance();
    }
  });
  if (progress) progress->finish();

  r.coef_rms.assign(size_t(k), 0.0);
  for (size_t t = 0; t < ntiles; ++t) {
    for (int i = 0; i < k; ++i) r.coef_rms[size_t(i)] += coef_sq[t * size_t(k) + size_t(i)];
    for (int s = 0; s < 3; ++s) r.sums[s] += res[t * 3 + size_t(s)];
  }
  const double npx3 = double(maps.npixels()) * 3.0;
  for (double& v : r.coef_rms) v = std::sqrt(v / npx3);
  return r;
}

// fit.json's figures for the projection P with `opt` (weighted RMS over pixels, channels and
// grid lights: sqrt(Σ w r² / (pixels·3·Σ w))).
ShFitStats sh_stats(const ShProjection& P, const FitOptions& opt, const Projected& r, bool ill,
                    double wsum) {
  ShFitStats st;
  st.band = P.band;
  st.method = opt.method == FitMethod::Quadrature     ? "quadrature"
              : opt.method == FitMethod::LeastSquares ? "lsq"
                                                      : "ridge";
  st.lambda = opt.method == FitMethod::Ridge ? opt.lambda : 0.0;
  st.window = window_name(opt);
  for (int l = 0; l <= P.band; ++l)
    st.band_weights.push_back(window_weight(opt.window, opt.window_lambda, l, P.band));
  st.condition_number = P.condition;
  st.gram_min = P.gram_min_eig;
  st.gram_max = P.gram_max_eig;
  st.fit_condition_number = P.fit_condition;
  st.ill_conditioned = ill;
  st.coefficient_rms = r.coef_rms;
  const double denom = double(r.maps.npixels()) * 3.0 * wsum;
  const double t_rms = std::sqrt(r.sums[0] / denom), r_rms = std::sqrt(r.sums[1] / denom),
               loo_rms = std::sqrt(r.sums[2] / denom);
  st.tile_rms = t_rms;
  st.residual_rms = r_rms;
  st.residual_rms_relative = t_rms > 0 ? r_rms / t_rms : 0.0;
  if (P.loo_defined) st.loo_rms = loo_rms;
  if (P.loo_defined && t_rms > 0) st.loo_rms_relative = loo_rms / t_rms;
  return st;
}

// OUT/fit: emissive.exr, points.exr (and the point-light maps) from the bake, shmaps.exr,
// then fit.json last (it marks the fit as complete).
void write_sh_fit(const std::string& out_dir, const TileStoreReader& reader,
                  const std::string& tiles_json, Image& maps, const FitInfo& fi,
                  const FitOptions& opt) {
  make_dirs(out_dir);
  std::string bake_dir = reader.bake_dir();
  if (bake_dir.empty()) throw_input(tiles_json, "no bake_dir recorded (needed for emissive.exr)");
  for (const char* name : {"emissive.exr", "points.exr"})
    copy_file_atomic(path_join(bake_dir, name), path_join(out_dir, name),
                     "needed to make the fit self-contained");
  carry_pointlight(bake_dir, out_dir);
  maps.meta["bake_hash"] = fi.bake_hash;
  maps.meta["tiles_hash"] = fi.tiles_hash;
  maps.meta["k"] = fi.k;
  maps.meta["method"] = fit_method_name(opt);
  maps.meta["window"] = window_name(opt);
  maps.meta["provenance"] = provenance_json(fi.tool);
  maps.meta["params"] = fi.params;
  maps.meta["conventions"] = conventions_json();
  // An empty DateTime keeps OIIO from stamping the wall-clock time (same inputs, same bytes).
  // PIZ (lossless): on the attic's k = 16 maps 39.6 MB in 0.3 s against zip's 42.3 MB in 1.0 s
  // (deflate of float32 was half of pano-shfit's time).
  write_image((fs::path(out_dir) / "shmaps.exr").string(), maps,
              WriteOptions{PixelType::Float, "piz", {{"DateTime", ""}}});
  write_fit_info(out_dir, fi);
}

}  // namespace

uint64_t fit_memory_estimate(int width, int height, int k, int tile_w, int tile_h, size_t lights,
                             int threads) {
  const uint64_t px = uint64_t(width) * uint64_t(height);
  const uint64_t tpx = uint64_t(tile_w) * uint64_t(tile_h);
  const uint64_t t = uint64_t(std::max(threads, 1));
  const uint64_t maps = px * uint64_t(k) * 3 * 4;
  return 2 * maps + t * (tpx * lights * 3 * (2 + 4) + tpx * uint64_t(k) * 3 * 4);
}

FitInfo fit_tile_store(const std::string& tiles_dir, const std::string& out_dir, FitOptions opt,
                       const std::string& tool, const std::function<void(const std::string&)>& warn,
                       Progress* progress) {
  auto t0 = std::chrono::steady_clock::now();
  if (sh_band_for_count(opt.k) < 0) throw_usage("k must be a square 1..64 (got {})", opt.k);
  TileStoreReader reader(tiles_dir);
  const TileLayout& L = reader.layout();
  const BakeManifest& bake = reader.bake();
  const LightGrid& grid = bake.grid;
  const std::string tiles_json = (fs::path(tiles_dir) / "tiles.json").string();

  const bool ill = choose_method(grid, opt, warn);
  ShProjection P;
  try {
    P = make_projection(grid, opt);
  } catch (const Error& e) {
    throw Error(e.code(), tiles_json, e.what());
  }
  const int k = P.k;
  check_max_memory(
      tiles_json,
      fit_memory_estimate(L.width, L.height, k, L.tile_w, L.tile_h, L.lights, thread_count()),
      opt.max_memory,
      fmt::format("{}x{} pixels, k = {}, {} lights, {} threads", L.width, L.height, k, L.lights,
                  thread_count()));
  Projected r = project_store(reader, P, progress);

  double wsum = 0;
  for (double v : grid.weights) wsum += v;
  FitInfo fi;
  fi.basis = Basis::Sh;
  fi.tool = tool;
  fi.k = k;
  fi.sh = sh_stats(P, opt, r, ill, wsum);
  fi.grid = FitGridInfo{grid.spec(), grid.size(), grid.hemisphere(), grid.exact_band(), wsum};
  fi.bake_hash = bake.bake_hash;
  fi.scene_hash = bake.scene_hash;
  fi.tiles_hash = hash_file(tiles_json);
  fi.mapping = bake.pano.mapping;
  fi.width = L.width;
  fi.height = L.height;
  fi.eye = bake.eye;
  fi.params = {{"k", k},
               {"method", fit_method_name(opt)},
               {"method_given", opt.method_given},
               {"window", window_name(opt)},
               {"tiles", tiles_dir}};
  fi.files = {{"shmaps", "shmaps.exr"}, {"emissive", "emissive.exr"}, {"points", "points.exr"}};
  write_sh_fit(out_dir, reader, tiles_json, r.maps, fi, opt);
  fi.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return fi;
}

}  // namespace pano
