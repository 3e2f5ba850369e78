// panorelight — fitting SH maps to the tile store (pano-shfit).
//
// Per pixel p and channel c, the tile T_p(L_j) over the N grid lights (directions L_j,
// quadrature weights w_j, lightgrid.hpp) is turned into k = (L+1)² coefficients
// C_i = Σ_j P_ij T_p(L_j) with one k×N projection matrix P, computed in double (Eigen) and
// applied in float. With Y_ji = Y_i(L_j) (sh.hpp conventions), W = diag(w) and the weighted
// Gram matrix G = Yᵀ W Y:
//   quadrature   P = Yᵀ W                 C_i = Σ_j w_j T(L_j) Y_i(L_j)
//   lsq          P = G⁻¹ Yᵀ W             min Σ_j w_j (T_j − Σ_i C_i Y_i(L_j))²
//   ridge:λ      P = (G + λ I)⁻¹ Yᵀ W     the same + λ |C|² (Tikhonov)
// On a grid that integrates band ≤ L exactly (Fejér lat-long n_θ, n_φ ≥ 2L+1; Gauss N ≥ L+1)
// G = I and the three agree for λ = 0. Windows then scale every coefficient of band l by σ_l
// (P ← diag(σ_l(i)) P), for ringing:
//   none         σ_l = 1
//   hanning      σ_l = (1 + cos(π l/(L+1)))/2
//   lanczos      σ_l = sinc(l/(L+1)) = sin(π x)/(π x), x = l/(L+1)  (σ_0 = 1)
//   sloan:Λ      σ_l = 1/(1 + Λ l²(l+1)²)   (Sloan, "Stupid Spherical Harmonics Tricks")
//
// Conditioning: cond(G) = λ_max/λ_min (eigenvalues of G). Upper-hemisphere grids make G
// nearly singular; there the default method is ridge with λ = kDefaultHemiLambda, and
// quadrature (which then projects T·1_{z≥0}) is allowed with a warning.
//
// Diagnostics (fit.json): the hat matrix H = Y P (N×N) gives the fitted tile at the grid
// lights T̂ = H T; residual r_j = T_j − T̂_j; its leave-one-out counterpart r_j/(1 − H_jj)
// (exact for linear smoothers with a fixed P: the error at a grid light the fit did not
// see). Both are reported as weighted RMS over all pixels, channels and lights:
// sqrt(Σ w_j r_j² / (n_pixels·3·Σ w_j)), and relative to the same RMS of T.
#pragma once
#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "panorelight/fit/fit_info.hpp"
#include "panorelight/math/lightgrid.hpp"

namespace pano {

class Progress;

enum class FitMethod { Quadrature, LeastSquares, Ridge };
enum class ShWindow { None, Hanning, Lanczos, Sloan };

// Ridge λ used on hemisphere grids when no --method is given. G's eigenvalues lie in (0, 1]
// there (Slepian concentration); λ = 1e-2 damps the directions the hemisphere barely sees.
constexpr double kDefaultHemiLambda = 1e-2;

struct FitOptions {
  int k = 16;
  FitMethod method = FitMethod::LeastSquares;
  double lambda = 0.0;        // ridge λ
  bool method_given = false;  // false: lsq, or ridge:kDefaultHemiLambda on hemisphere grids
  ShWindow window = ShWindow::None;
  double window_lambda = 0.0;  // sloan Λ
  uint64_t max_memory = 0;     // --max-memory: refuse up front above it (0 = no cap)
};

// "quadrature", "lsq", "ridge:0.01" (λ ≥ 0 finite); throws Error Usage.
void parse_fit_method(const std::string& s, FitOptions& o);
// "none", "hanning", "lanczos", "sloan:0.001"; throws Error Usage.
void parse_window(const std::string& s, FitOptions& o);
std::string fit_method_name(const FitOptions& o);  // "lsq", "ridge:0.01"
std::string window_name(const FitOptions& o);
// The options that reproduce an SH fit's projection from its fit.json (k, method, λ, window).
// Throws Error BadInput naming fit.json for a method or window this fit does not know.
FitOptions sh_fit_options(const FitInfo& fit);
double window_weight(ShWindow w, double lambda, int l, int band);

// The projection for one grid and set of options.
struct ShProjection {
  int k = 0, band = 0;
  size_t lights = 0;
  FitOptions opt;
  std::vector<double> P;                                     // k×N row-major, window applied
  std::vector<double> Y;                                     // N×k row-major, Y_i(L_j)
  std::vector<double> hat_diag;                              // H_jj, N
  double gram_min_eig = 0, gram_max_eig = 0, condition = 0;  // of G (before λ)
  double fit_condition = 0;                                  // of G + λI (ridge) or G
  // Float copies laid out for the kernels (shfit_kernel.cpp): kp = k rounded up to 8,
  // np = N rounded up to 8.
  int kp = 0;
  size_t np = 0;
  std::vector<float> Pt;    // N×kp: Pt[j·kp + i] = P_ij (zero padded)
  std::vector<float> Yt;    // k×np: Yt[i·np + j] = Y_i(L_j) (zero padded)
  std::vector<float> w;     // np: w_j (zero padded)
  std::vector<float> loo;   // np: 1/(1 − H_jj) (0 where H_jj ≈ 1)
  bool loo_defined = true;  // false if some H_jj ≈ 1 (as many coefficients as lights)
};

// Throws Error Usage for a bad k, BadInput if the grid has fewer lights than coefficients
// for lsq (singular G).
ShProjection make_projection(const LightGrid& grid, const FitOptions& opt);

// Per-thread scratch for the kernels (no per-pixel allocation).
struct FitScratch {
  std::vector<float> planar;  // samples as float (2 pixels), or 3×np deinterleaved
  std::vector<float> acc;     // 3×kp
};

// Projects npix pixels: `tile` is npix×N×3 (pixel-major, lights, RGB) as in tiles.bin, IEEE
// half (`half`) or float; `coeffs` receives npix×k×3 (coeffs[(p·k + i)·3 + c]). Each pixel's
// sums run over j in order with FMA, so results do not depend on threads or batching.
void project_pixels(const ShProjection& P, const uint16_t* half, size_t npix, float* coeffs,
                    FitScratch& s);
void project_pixels(const ShProjection& P, const float* tile, size_t npix, float* coeffs,
                    FitScratch& s);

// Weighted sums for the residual diagnostics of npix pixels (added to `sums`):
// [0] Σ w T², [1] Σ w r², [2] Σ w (r/(1−H_jj))².
void residual_sums(const ShProjection& P, const uint16_t* half, size_t npix, const float* coeffs,
                   FitScratch& s, double sums[3]);

// The whole fit: reads OUT/tiles, writes OUT/fit (shmaps.exr, emissive.exr and points.exr
// copied from the bake recorded in tiles.json, fit.json). `warn` receives warnings
// (ill-conditioned grid, quadrature on a hemisphere). Returns fit.json's contents, with the
// run time.
FitInfo fit_tile_store(const std::string& tiles_dir, const std::string& out_dir, FitOptions opt,
                       const std::string& tool, const std::function<void(const std::string&)>& warn,
                       Progress* progress = nullptr);

// --max-memory's estimate of pano-shfit (memlimit.hpp): the SH maps (W·H·3k floats) and the
// EXR writer's copy, + per thread a raw half tile (tile pixels × N × 3), its float samples and
// its coefficients.
uint64_t fit_memory_estimate(int width, int height, int k, int tile_w, int tile_h, size_t lights,
                             int threads);

// Condition number above which a grid is reported as ill-conditioned (warning).
constexpr double kIllConditioned = 1e3;

}  // namespace pano
