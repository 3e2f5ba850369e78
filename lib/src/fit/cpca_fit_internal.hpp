// The steps of the clustered-PCA fit (cpca.hpp) shared by the tile-store fit (cpca_fit.cpp)
// and the streamed fit of a bake (cpca_stream.cpp). Internal to the library.
#pragma once
#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "panorelight/bake/manifest.hpp"
#include "panorelight/fit/cpca.hpp"
#include "panorelight/math/lightgrid.hpp"

namespace pano {
class Progress;
namespace cpca_detail {

using MatF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using MatD = Eigen::MatrixXd;
constexpr size_t kBlock = 4096;  // pixels per fixed block (reductions in block order)

// Step 1: per pixel colour a(p) and weighted scalar response x̃_p(l) = √w_l · a·T_p(L_l).
struct Responses {
  size_t P = 0, N = 0;
  MatF X;                                  // P × N
  std::vector<float> colour;               // P·3
  std::vector<float> norm;                 // |x̃_p|
  double energy = 0, colour_residual = 0;  // Σ_p Σ_l w_l |T|², and what the colour loses
  void resize(size_t pixels, size_t lights);
};

// Fills pixel p of r from its RGB values under every grid light (T[l·3 + c]); adds the
// pixel's quadrature energy and what its colour factor loses to energy / colour_residual.
void pixel_response(const float* T, const LightGrid& grid, const std::vector<double>& sqrt_w,
                    size_t p, Responses& r, double& energy, double& colour_residual);

// Steps 3a–3c: global reduction, spherical k-means, CPCA rounds.
struct Clustering {
  std::vector<uint8_t> active;  // pixel not black under every light
  size_t nactive = 0;
  int C = 0;                 // clusters (≤ opt.clusters, ≤ active pixels)
  MatF Xn;                   // rows of X at unit length
  MatF V;                    // N × R reduction
  MatF Z;                    // P × R reduced coordinates
  std::vector<uint32_t> cl;  // cluster per pixel
  std::vector<MatF> U;       // per cluster R × t
};
// Throws BadInput naming `file` when every pixel is black.
Clustering cluster_pixels(const Responses& r, const CpcaOptions& opt, const std::string& file,
                          Progress* bar);

// Top-r eigenvectors (columns, descending eigenvalue) of a symmetric matrix.
MatD top_eigenvectors(const MatD& G, int r);
// Pixels of each cluster, in index order.
std::vector<std::vector<uint32_t>> members(const std::vector<uint32_t>& cl,
                                           const std::vector<uint8_t>& active, int C);
MatF gather_rows(const MatF& A, const std::vector<uint32_t>& rows);
// Step 4: full-space functions of rows Xc (N × Q0.cols(), orthonormal, descending energy,
// each column's largest-magnitude entry positive) by block power iterations from Q0.
MatF full_functions(const MatF& Xc, const MatF& Q0, int iterations);

void check_options(const CpcaOptions& o, size_t lights, const std::string& file);

// The fit folder (cpca.hpp "Fit folder") from a finished fit; fit.json last. `source` holds
// the fields that say where the data came from (tiles_hash or the stream's bake and coarse
// grid); `params` is fit.json's params. Returns fit.json (with "seconds" not written).
struct FitResult {
  int width = 0, height = 0;
  int C = 0, t = 0;
  const LightGrid* grid = nullptr;
  const BakeManifest* bake = nullptr;
  std::string bake_dir;
  const std::vector<uint8_t>* active = nullptr;
  size_t nactive = 0;
  const std::vector<uint32_t>* cl = nullptr;
  const std::vector<float>* colour = nullptr;  // P·3
  std::vector<float> coeffs;                   // P·t
  std::vector<MatF> F;                         // per cluster N × t, quadrature-weighted
  std::vector<size_t> sizes;                   // pixels per cluster
  double energy = 0, colour_residual = 0, basis_residual = 0;
};
// Step 4 for every cluster from the responses in memory: functions and coefficients (width,
// height, grid, bake and bake_dir left for the caller).
FitResult fit_functions(const Responses& r, const Clustering& k, const CpcaOptions& opt);
// fit.json's params common to both fits (basis, clusters, terms, reduce, iterations, seed).
nlohmann::ordered_json fit_params(const CpcaOptions& opt);
// Writes cpca.exr, bases.exr and fit.json (last) from `f` and what the caller set in `fi`
// (params; tiles_hash, or the stream's cluster grid and rule); returns the whole FitInfo.
FitInfo write_fit(const FitResult& f, const std::string& out_dir, FitInfo fi,
                  const std::string& tool);

}  // namespace cpca_detail
}  // namespace pano
