// Clustered PCA fit of a tile store (cpca.hpp): colour factor, global reduction, spherical
// k-means, CPCA rounds, full-space functions, coefficients.
#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "cpca_fit_internal.hpp"
#include "panorelight/bake/pointlight_file.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/hash.hpp"
#include "panorelight/core/memlimit.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/core/parallel.hpp"
#include "panorelight/core/progress.hpp"
#include "panorelight/fit/cpca.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/tiles/tiles.hpp"

namespace fs = std::filesystem;

namespace pano {
namespace cpca_detail {
namespace {

// splitmix64: a fixed, portable stream for k-means++ seeding.
struct Rng {
  uint64_t s;
  uint64_t next() {
    uint64_t z = (s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double uniform() { return double(next() >> 11) * 0x1.0p-53; }
};

}  // namespace

void Responses::resize(size_t pixels, size_t lights) {
  P = pixels;
  N = lights;
  X.resize(Eigen::Index(P), Eigen::Index(N));
  colour.assign(P * 3, 0.0f);
  norm.assign(P, 0.0f);
}

void pixel_response(const float* T, const LightGrid& grid, const std::vector<double>& sw, size_t p,
                    Responses& r, double& energy, double& colour_residual) {
  // M: the energy Gram Σ w_l v vᵀ; Mc: the colour Gram, each light's v vᵀ / |v|^1.5 (cpca.hpp
  // step 1).
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero(), Mc = Eigen::Matrix3d::Zero();
  for (size_t l = 0; l < r.N; ++l) {
    Eigen::Vector3d v(T[l * 3], T[l * 3 + 1], T[l * 3 + 2]);
    const Eigen::Matrix3d o = grid.weights[l] * (v * v.transpose());
    M += o;
    const double n = v.norm();
    if (n > 0) Mc += o / (n * std::sqrt(n));
  }
  Eigen::Vector3d a = Eigen::Vector3d::Constant(1.0 / std::sqrt(3.0));
  if (Mc.trace() > 0) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(Mc);
    a = es.eigenvectors().col(2);
    if (a.sum() < 0) a = -a;
  }
  energy += M.trace();
  colour_residual += std::max(0.0, M.trace() - a.dot(M * a));
  double n2 = 0;
  for (size_t l = 0; l < r.N; ++l) {
    double s = a(0) * T[l * 3] + a(1) * T[l * 3 + 1] + a(2) * T[l * 3 + 2];
    float x = float(sw[l] * s);
    r.X(Eigen::Index(p), Eigen::Index(l)) = x;
    n2 += double(x) * x;
  }
  for (int c = 0; c < 3; ++c) r.colour[p * 3 + size_t(c)] = float(a(c));
  r.norm[p] = float(std::sqrt(n2));
}

Responses read_responses(const TileStoreReader& reader, const LightGrid& grid, Progress* bar) {
  const TileLayout& L = reader.layout();
  Responses r;
  r.resize(size_t(L.width) * size_t(L.height), L.lights);
  std::vector<double> sw(r.N);
  for (size_t l = 0; l < r.N; ++l) sw[l] = std::sqrt(grid.weights[l]);
  const size_t ntiles = L.tile_count();
  std::vector<double> tile_energy(ntiles * 2, 0.0);
  if (bar) bar->set_total(ntiles, "read tiles");
  parallel_blocks(ntiles, 1, [&](size_t lo, size_t hi) {
    std::vector<float> rgb;
    for (size_t t = lo; t < hi; ++t) {
      reader.read_tile(t, rgb);
      int x0, y0, tw, th;
      L.tile_rect(t, x0, y0, tw, th);
      for (size_t q = 0; q < size_t(tw) * size_t(th); ++q) {
        const size_t p =
            size_t(y0 + int(q / size_t(tw))) * size_t(L.width) + size_t(x0 + int(q % size_t(tw)));
        pixel_response(&rgb[q * r.N * 3], grid, sw, p, r, tile_energy[t * 2],
                       tile_energy[t * 2 + 1]);
      }
      if (bar) bar->advance();
    }
  });
  if (bar) bar->finish();
  for (size_t t = 0; t < ntiles; ++t) {
    r.energy += tile_energy[t * 2];
    r.colour_residual += tile_energy[t * 2 + 1];
  }
  return r;
}

// Rows of X scaled to unit length (zero rows stay zero): every pixel counts once in the
// clustering and the functions, whatever its brightness (errors are judged in sRGB).
MatF normalised_rows(const MatF& X, const std::vector<float>& norm) {
  MatF Y(X.rows(), X.cols());
  parallel_blocks(size_t(X.rows()), kBlock, [&](size_t lo, size_t hi) {
    for (size_t p = lo; p < hi; ++p) {
      float s = norm[p] > 0 ? 1.0f / norm[p] : 0.0f;
      Y.row(Eigen::Index(p)) = X.row(Eigen::Index(p)) * s;
    }
  });
  return Y;
}

// Top-r eigenvectors (columns, descending eigenvalue) of a symmetric matrix.
MatD top_eigenvectors(const MatD& G, int r) {
  Eigen::SelfAdjointEigenSolver<MatD> es(G);
  const Eigen::Index n = G.rows();
  MatD V(n, r);
  for (int j = 0; j < r; ++j) V.col(j) = es.eigenvectors().col(n - 1 - j);
  return V;
}

// Step 3a: Gram matrix of the normalised responses, column block by column block (each
// block's sums run over all pixels in order: no cross-thread reduction).
MatD gram(const MatF& Xn) {
  const size_t N = size_t(Xn.cols());
  MatD G = MatD::Zero(Xn.cols(), Xn.cols());
  parallel_blocks(N, 32, [&](size_t lo, size_t hi) {
    const Eigen::Index n = Eigen::Index(hi - lo);
    MatF part = Xn.transpose() * Xn.middleCols(Eigen::Index(lo), n);
    G.middleCols(Eigen::Index(lo), n) = part.cast<double>();
  });
  return (G + G.transpose()) * 0.5;
}

// Reduced coordinates z_p = V^T x̂_p, P × R.
MatF reduce_rows(const MatF& Xn, const MatF& V) {
  MatF Z(Xn.rows(), V.cols());
  parallel_blocks(size_t(Xn.rows()), kBlock, [&](size_t lo, size_t hi) {
    const Eigen::Index n = Eigen::Index(hi - lo);
    Z.middleRows(Eigen::Index(lo), n) = Xn.middleRows(Eigen::Index(lo), n) * V;
  });
  return Z;
}

// Step 3b: spherical k-means on the unit rows of Z (cosine similarity), k-means++ seeding.
std::vector<uint32_t> spherical_kmeans(const MatF& Z, const std::vector<uint8_t>& active, int C,
                                       int iterations, uint64_t seed) {
  const size_t P = size_t(Z.rows());
  const Eigen::Index R = Z.cols();
  MatF Zu = Z;
  for (size_t p = 0; p < P; ++p) {
    float n = Zu.row(Eigen::Index(p)).norm();
    if (n > 0) Zu.row(Eigen::Index(p)) /= n;
  }
  std::vector<size_t> act;
  for (size_t p = 0; p < P; ++p)
    if (active[p]) act.push_back(p);
  MatF Mu(C, R);
  Rng rng{seed};
  std::vector<double> D(act.size(), 2.0);
  size_t first = act[size_t(rng.next() % act.size())];
  Mu.row(0) = Zu.row(Eigen::Index(first));
  for (int c = 1; c <= C; ++c) {
    parallel_blocks(act.size(), kBlock, [&](size_t lo, size_t hi) {
      for (size_t i = lo; i < hi; ++i) {
        double d = 1.0 - double(Zu.row(Eigen::Index(act[i])).dot(Mu.row(c - 1)));
        D[i] = std::min(D[i], std::max(0.0, d));
      }
    });
    if (c == C) break;
    double total = 0;
    for (double d : D) total += d;
    size_t pick = act[size_t(rng.next() % act.size())];
    if (total > 0) {
      double u = rng.uniform() * total, acc = 0;
      for (size_t i = 0; i < act.size(); ++i) {
        acc += D[i];
        if (acc > u) {
          pick = act[i];
          break;
        }
      }
    }
    Mu.row(c) = Zu.row(Eigen::Index(pick));
  }

  std::vector<uint32_t> cl(P, 0);
  const size_t nblocks = (act.size() + kBlock - 1) / kBlock;
  for (int it = 0; it <= iterations; ++it) {
    std::vector<float> best(act.size());
    parallel_blocks(act.size(), kBlock, [&](size_t lo, size_t hi) {
      MatF A(Eigen::Index(hi - lo), R);
      for (size_t i = lo; i < hi; ++i) A.row(Eigen::Index(i - lo)) = Zu.row(Eigen::Index(act[i]));
      MatF S = A * Mu.transpose();
      for (size_t i = lo; i < hi; ++i) {
        Eigen::Index b;
        best[i] = S.row(Eigen::Index(i - lo)).maxCoeff(&b);
        cl[act[i]] = uint32_t(b);
      }
    });
    if (it == iterations) break;
    // Centroids: per block partial sums, reduced in block order.
    std::vector<MatD> part(nblocks, MatD::Zero(C, R));
    parallel_blocks(act.size(), kBlock, [&](size_t lo, size_t hi) {
      MatD& m = part[lo / kBlock];
      for (size_t i = lo; i < hi; ++i)
        m.row(cl[act[i]]) += Zu.row(Eigen::Index(act[i])).cast<double>();
    });
    MatD sum = MatD::Zero(C, R);
    for (const MatD& m : part) sum += m;
    std::vector<uint8_t> used(size_t(C), 0);
    for (size_t i : act) used[cl[i]] = 1;
    for (int c = 0; c < C; ++c) {
      if (used[size_t(c)] && sum.row(c).norm() > 0) {
        Mu.row(c) = (sum.row(c) / sum.row(c).norm()).cast<float>();
      } else {  // empty: reseed with the worst-served pixel (lowest index on ties)
        size_t w = size_t(std::min_element(best.begin(), best.end()) - best.begin());
        Mu.row(c) = Zu.row(Eigen::Index(act[w]));
        best[w] = 2.0f;
      }
    }
  }
  return cl;
}

// Pixels of each cluster, in index order.
std::vector<std::vector<uint32_t>> members(const std::vector<uint32_t>& cl,
                                           const std::vector<uint8_t>& active, int C) {
  std::vector<std::vector<uint32_t>> m(static_cast<size_t>(C));
  for (size_t p = 0; p < cl.size(); ++p)
    if (active[p]) m[cl[p]].push_back(uint32_t(p));
  return m;
}

MatF gather_rows(const MatF& A, const std::vector<uint32_t>& rows) {
  MatF out(Eigen::Index(rows.size()), A.cols());
  for (size_t i = 0; i < rows.size(); ++i) out.row(Eigen::Index(i)) = A.row(rows[i]);
  return out;
}

// Step 3c: CPCA rounds in the reduced space: per cluster the top-t uncentred principal
// directions U_c (R × t); each pixel moves to the cluster that keeps most of its energy.
void cpca_rounds(const MatF& Z, const std::vector<uint8_t>& active, int C, int t, int rounds,
                 std::vector<uint32_t>& cl, std::vector<MatF>& U, Progress* bar) {
  const size_t P = size_t(Z.rows());
  const Eigen::Index R = Z.cols();
  const int tr = std::min<int>(t, int(R));
  if (bar) bar->set_total(uint64_t(rounds + 1), "cpca");
  for (int round = 0; round <= rounds; ++round) {
    auto m = members(cl, active, C);
    U.assign(size_t(C), MatF::Zero(R, t));
    parallel_blocks(size_t(C), 1, [&](size_t lo, size_t hi) {
      for (size_t c = lo; c < hi; ++c) {
        if (m[c].empty()) continue;
        MatF Zc = gather_rows(Z, m[c]);
        MatD K = (Zc.transpose() * Zc).cast<double>();
        MatD V = top_eigenvectors((K + K.transpose()) * 0.5, tr);
        U[c].leftCols(tr) = V.cast<float>();
      }
    });
    if (bar) bar->advance();
    if (round == rounds) break;
    MatF Uall(R, Eigen::Index(C) * t);
    for (int c = 0; c < C; ++c) Uall.middleCols(Eigen::Index(c) * t, t) = U[size_t(c)];
    std::vector<float> kept(P, 0.0f);
    parallel_blocks(P, kBlock, [&](size_t lo, size_t hi) {
      const Eigen::Index n = Eigen::Index(hi - lo);
      MatF S = Z.middleRows(Eigen::Index(lo), n) * Uall;
      for (size_t p = lo; p < hi; ++p) {
        if (!active[p]) continue;
        const float* s = &S(Eigen::Index(p - lo), 0);
        float best = -1;
        uint32_t bc = cl[p];
        for (int c = 0; c < C; ++c) {
          float e = 0;
          for (int j = 0; j < t; ++j) e += s[c * t + j] * s[c * t + j];
          if (e > best) {
            best = e;
            bc = uint32_t(c);
          }
        }
        cl[p] = bc;
        kept[p] = best;
      }
    });
    // A cluster left empty takes the pixel the model serves worst.
    std::vector<uint8_t> used(size_t(C), 0);
    for (size_t p = 0; p < P; ++p)
      if (active[p]) used[cl[p]] = 1;
    for (int c = 0; c < C; ++c) {
      if (used[size_t(c)]) continue;
      size_t w = 0;
      float worst = 2.0f;
      for (size_t p = 0; p < P; ++p)
        if (active[p] && kept[p] < worst) worst = kept[p], w = p;
      cl[w] = uint32_t(c);
      kept[w] = 2.0f;
    }
  }
  if (bar) bar->finish();
}

// Step 4: full-space functions per cluster (N × t, orthonormal columns): block power
// iterations from V·U_c, then Rayleigh–Ritz so that columns are in descending energy.
MatF full_functions(const MatF& Xc, const MatF& Q0, int iterations) {
  const Eigen::Index t = Q0.cols();
  MatF Q = Q0;
  for (int it = 0; it < iterations; ++it) {
    MatF Y = Xc * Q;
    MatF Qn = Xc.transpose() * Y;
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(Qn.cast<double>());
    MatD Qd = qr.householderQ() * MatD::Identity(Qn.rows(), t);
    Q = Qd.cast<float>();
  }
  MatF Y = Xc * Q;
  MatD S = (Y.transpose() * Y).cast<double>();
  MatD E = top_eigenvectors((S + S.transpose()) * 0.5, int(t));
  // Fix each column's sign (largest-magnitude entry positive): deterministic output.
  MatF F = (Q.cast<double>() * E).cast<float>();
  for (Eigen::Index j = 0; j < t; ++j) {
    Eigen::Index i;
    F.col(j).cwiseAbs().maxCoeff(&i);
    if (F(i, j) < 0) F.col(j) *= -1.0f;
  }
  return F;
}

void check_options(const CpcaOptions& o, size_t lights, const std::string& file) {
  if (o.clusters < 1 || o.clusters > 65535)
    throw_usage("--clusters must be 1..65535 (got {})", o.clusters);
  if (o.terms < 1 || o.terms > 64) throw_usage("--terms must be 1..64 (got {})", o.terms);
  if (o.reduce < 1) throw_usage("--reduce must be ≥ 1 (got {})", o.reduce);
  if (o.iterations < 0 || o.kmeans_iterations < 0 || o.power_iterations < 0)
    throw_usage("iteration counts must be ≥ 0");
  if (size_t(o.terms) > lights)
    throw_input(file, "{} terms but the grid has only {} lights", o.terms, lights);
}

Clustering cluster_pixels(const Responses& r, const CpcaOptions& opt, const std::string& file,
                          Progress* bar) {
  Clustering k;
  const size_t P = r.P;
  k.active.assign(P, 0);
  for (size_t p = 0; p < P; ++p) k.nactive += (k.active[p] = r.norm[p] > 0 ? 1 : 0);
  if (k.nactive == 0) throw_input(file, "every pixel is black under every grid light");
  k.C = int(std::min<size_t>(size_t(opt.clusters), k.nactive));
  const int R = std::min<int>(opt.reduce, int(r.N));
  k.Xn = normalised_rows(r.X, r.norm);
  k.V = top_eigenvectors(gram(k.Xn), R).cast<float>();
  k.Z = reduce_rows(k.Xn, k.V);
  k.cl = spherical_kmeans(k.Z, k.active, k.C, opt.kmeans_iterations, opt.seed);
  cpca_rounds(k.Z, k.active, k.C, opt.terms, opt.iterations, k.cl, k.U, bar);
  return k;
}

FitResult fit_functions(const Responses& r, const Clustering& k, const CpcaOptions& opt) {
  const size_t P = r.P, N = r.N;
  const int C = k.C, t = opt.terms;
  auto m = members(k.cl, k.active, C);
  FitResult f;
  f.F.resize(size_t(C));
  f.coeffs.assign(P * size_t(t), 0.0f);
  std::vector<double> kept_energy(size_t(C), 0.0), cluster_energy(size_t(C), 0.0);
  parallel_blocks(size_t(C), 1, [&](size_t lo, size_t hi) {
    for (size_t c = lo; c < hi; ++c) {
      if (m[c].empty()) {
        f.F[c] = MatF::Zero(Eigen::Index(N), t);
        continue;
      }
      f.F[c] = full_functions(gather_rows(k.Xn, m[c]), k.V * k.U[c], opt.power_iterations);
      MatF Xc = gather_rows(r.X, m[c]);
      MatF W = Xc * f.F[c];
      for (size_t i = 0; i < m[c].size(); ++i) {
        for (int j = 0; j < t; ++j)
          f.coeffs[size_t(m[c][i]) * size_t(t) + size_t(j)] = W(Eigen::Index(i), j);
        kept_energy[c] += double(W.row(Eigen::Index(i)).squaredNorm());
        cluster_energy[c] += double(Xc.row(Eigen::Index(i)).squaredNorm());
      }
    }
  });
  double kept = 0, clus = 0;
  for (int c = 0; c < C; ++c) kept += kept_energy[size_t(c)], clus += cluster_energy[size_t(c)];
  f.C = C;
  f.t = t;
  f.active = &k.active;
  f.nactive = k.nactive;
  f.cl = &k.cl;
  f.colour = &r.colour;
  f.energy = r.energy;
  f.colour_residual = r.colour_residual;
  f.basis_residual = std::max(0.0, clus - kept);
  for (int c = 0; c < C; ++c) f.sizes.push_back(m[size_t(c)].size());
  return f;
}

json fit_params(const CpcaOptions& opt) {
  return {{"basis", basis_name(Basis::Cpca)},
          {"clusters", opt.clusters},
          {"terms", opt.terms},
          {"reduce", opt.reduce},
          {"kmeans_iterations", opt.kmeans_iterations},
          {"iterations", opt.iterations},
          {"power_iterations", opt.power_iterations},
          {"seed", opt.seed},
          {"colour_weight", "sqrt-brightness (each light's chroma by |T|^0.5)"}};
}

FitInfo write_fit(const FitResult& f, const std::string& out_dir, FitInfo fi,
                  const std::string& tool) {
  const LightGrid& grid = *f.grid;
  const BakeManifest& bake = *f.bake;
  const size_t P = size_t(f.width) * size_t(f.height), N = grid.size();
  const int C = f.C, t = f.t;
  Image px(f.width, f.height, cpca_channels(t));
  for (size_t p = 0; p < P; ++p) {
    float* d = &px.data[p * size_t(4 + t)];
    d[0] = float((*f.active)[p] ? (*f.cl)[p] : 0u);
    for (int c = 0; c < 3; ++c) d[1 + c] = (*f.colour)[p * 3 + size_t(c)];
    for (int j = 0; j < t; ++j) d[4 + j] = f.coeffs[p * size_t(t) + size_t(j)];
  }
  const auto [np, nt] = cpca_function_image(grid);
  Image bases(np, nt * C * (t + 1), {"Y"});
  for (int c = 0; c < C; ++c)
    for (int j = 0; j < t; ++j)
      for (size_t l = 0; l < N; ++l) {
        const size_t row = size_t((c * (t + 1) + j) * nt) + l / size_t(np);
        bases.data[row * size_t(np) + l % size_t(np)] =
            float(double(f.F[size_t(c)](Eigen::Index(l), j)) / std::sqrt(grid.weights[l]));
      }

  fi.basis = Basis::Cpca;
  fi.tool = tool;
  fi.clusters = C;
  fi.terms = t;
  fi.grid = FitGridInfo{grid.spec(), N, grid.hemisphere(), 0, 0.0, nt, np};
  CpcaFitStats& st = fi.cpca;
  st.active_pixels = f.nactive;
  st.cluster_min = *std::min_element(f.sizes.begin(), f.sizes.end());
  st.cluster_max = *std::max_element(f.sizes.begin(), f.sizes.end());
  const double e = f.energy;
  st.tile_rms = std::sqrt(e / (double(P) * 3.0 * 4.0 * M_PI));
  st.colour_residual_relative = std::sqrt(f.colour_residual / e);
  st.basis_residual_relative = std::sqrt(f.basis_residual / e);
  st.residual_rms_relative = std::sqrt((f.colour_residual + f.basis_residual) / e);
  fi.bake_hash = bake.bake_hash;
  fi.scene_hash = bake.scene_hash;
  fi.mapping = bake.pano.mapping;
  fi.width = f.width;
  fi.height = f.height;
  fi.eye = bake.eye;
  fi.files = {{"pixels", "cpca.exr"},
              {"bases", "bases.exr"},
              {"emissive", "emissive.exr"},
              {"points", "points.exr"}};
  // The images carry fit.json's identity (its source: tiles_hash, or the stream's).
  const json fj = fit_info_to_json(fi);
  json source = json::object();
  for (const char* key : {"tiles_hash", "source", "stream"})
    if (fj.contains(key)) source[key] = fj[key];

  make_dirs(out_dir);
  fs::remove(fs::path(out_dir) / "fit.json");  // an old fit.json must not outlive a failed run
  for (const char* name : {"emissive.exr", "points.exr"})
    copy_file_atomic(path_join(f.bake_dir, name), path_join(out_dir, name),
                     "needed to make the fit self-contained");
  carry_pointlight(f.bake_dir, out_dir);
  for (Image* img : {&px, &bases}) {
    img->meta["bake_hash"] = bake.bake_hash;
    for (const auto& [key, value] : source.items()) img->meta[key] = value;
    img->meta["basis"] = basis_name(Basis::Cpca);
    img->meta["clusters"] = C;
    img->meta["terms"] = t;
    img->meta["provenance"] = provenance_json(tool);
    img->meta["params"] = fi.params;
    img->meta["conventions"] = fj["conventions"];
  }
  const WriteOptions wo{PixelType::Float, "piz", {{"DateTime", ""}}};
  write_image((fs::path(out_dir) / "cpca.exr").string(), px, wo);
  write_image((fs::path(out_dir) / "bases.exr").string(), bases, wo);
  // fit.json last (fit complete): fj is fit_info_to_json(fi), serialised once.
  write_json_file((fs::path(out_dir) / "fit.json").string(), fj);
  return fi;
}

}  // namespace cpca_detail

using namespace cpca_detail;

std::vector<std::string> cpca_channels(int terms) {
  std::vector<std::string> ch = {"cluster", "a.R", "a.G", "a.B"};
  for (int j = 0; j < terms; ++j) ch.push_back(fmt::format("w{:02d}", j));
  return ch;
}

FitInfo fit_cpca(const std::string& tiles_dir, const std::string& out_dir, const CpcaOptions& opt,
                 const std::string& tool, Progress* bar) {
  auto t0 = std::chrono::steady_clock::now();
  TileStoreReader reader(tiles_dir);
  const TileLayout& TL = reader.layout();
  const BakeManifest& bake = reader.bake();
  const LightGrid& grid = bake.grid;
  const std::string tiles_json = (fs::path(tiles_dir) / "tiles.json").string();
  check_options(opt, TL.lights, tiles_json);
  const size_t P = size_t(TL.width) * size_t(TL.height), N = TL.lights;
  const int R = std::min<int>(opt.reduce, int(N));
  // X (float P×N) twice (raw and normalised) + Z + per-thread tiles and cluster copies.
  uint64_t estimate = uint64_t(P) * N * 4 * 2 + uint64_t(P) * uint64_t(R) * 4 * 2 +
                      uint64_t(P) * 64 + (64ull << 20);
  check_max_memory(tiles_json, estimate, opt.max_memory,
                   fmt::format("{}x{} pixels, {} lights", TL.width, TL.height, N));
  const std::string bake_dir = reader.bake_dir();
  if (bake_dir.empty()) throw_input(tiles_json, "no bake_dir recorded (needed for emissive.exr)");

  Responses r = read_responses(reader, grid, bar);
  Clustering k = cluster_pixels(r, opt, tiles_json, bar);

  FitResult f = fit_functions(r, k, opt);
  f.width = TL.width;
  f.height = TL.height;
  f.grid = &grid;
  f.bake = &bake;
  f.bake_dir = bake_dir;

  FitInfo fi;
  fi.params = fit_params(opt);
  fi.params["tiles"] = tiles_dir;
  fi.tiles_hash = hash_file(tiles_json);
  fi = write_fit(f, out_dir, std::move(fi), tool);
  fi.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return fi;
}

}  // namespace pano
