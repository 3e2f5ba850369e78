// panorelight — clustered PCA (CPCA), a data-adaptive basis next to SH (DESIGN.md "Bases").
//
// Model (Sloan et al. 2003, "Clustered Principal Components for Precomputed Radiance
// Transfer", with the colour factored out): each pixel p has a cluster c(p), an RGB colour
// a(p) and t coefficients w_j(p); each cluster c has t + 1 functions B_{c,j} over light
// directions, sampled at the N grid lights:
//     T_p(L) ≈ a(p) · ( Σ_{j<t} w_j(p) B_{c(p),j}(L) + B_{c(p),t}(L) )
// B_{c,t} is the cluster's offset function (zero in a float fit; the pack folds the
// coefficients' biases into it, see below). B(L) between grid lights is interpolated with
// GridInterpolator (grid_interp.hpp) exactly as the floor is: bilinear in (φ, θ) on lat-long
// grids, so the GL relighter's GL_LINEAR lookups of the functions stored as n_φ × n_θ
// light-direction images give the same values; planar barycentric on Fibonacci and Gauss
// grids (see "Grids" below).
//
// Fit (pano-fit --basis cpca, fit_cpca):
//   1. colour: per pixel, a(p) = the unit RGB vector maximising Σ_l w_l |T_l|^½ (a·T̂_l)²,
//      T̂_l = T_p(L_l)/|T_p(L_l)| (top eigenvector of that 3×3 Gram matrix, sign so that
//      Σ a ≥ 0); the scalar response s_p(l) = a·T_p(L_l). A diffuse pixel's T is its albedo
//      times a scalar, so nothing is lost there; coloured interreflections keep their dominant
//      colour. Each light's chroma counts by the square root of its brightness, not by its
//      energy (|T_l|²): the colour of the many lights that reach a pixel only by bounces, warmer
//      than the few that light it directly, is not outvoted by those few. Measured on the attic
//      (1024x256, 7 held-out suns, u8 packs): +0.40 / +0.32 / +0.38 dB mean sRGB PSNR for
//      768x2 / 1024x2 / 256x4 against the energy weighting (|T_l|^0: +0.26..0.30 dB; the
//      intensity-40 sun +1.4..1.6 dB).
//   2. every inner product over lights is the grid's quadrature Σ_l w_l f(L_l) g(L_l)
//      (lightgrid.hpp weights), so the model approximates ∫ over the sphere, not the grid's
//      sample density.
//   3. global PCA of the pixels' responses to `reduce` dimensions (for clustering only),
//      spherical k-means (k-means++ seeding from a fixed seed, then Lloyd iterations) into C
//      clusters, then `iterations` CPCA rounds: each cluster's top-t uncentred principal
//      directions, each pixel reassigned to the cluster that reconstructs it best.
//   4. final functions in the full N-dimensional space: per cluster, block power iterations
//      started from the reduced solution, then Rayleigh–Ritz (orthonormal under the quadrature
//      inner product); w_j(p) = <s_p, B_{c(p),j}>.
//   Every sum runs over fixed blocks of pixels reduced in order: the same bytes at any thread
//   count.
//
// Fit folder (OUT/fit): cpca.exr, float32, channels cluster (the id as a float), a.R a.G a.B,
//   w00 .. w{t−1}; bases.exr, float32, one channel Y: function (c, j) is the np × nt image at
//   rows [(c·(t+1) + j)·nt, +nt) (cpca_function_image: on ring grids row = ring, column = light
//   in the ring; elsewhere one row of N; grid order);
//   fit.json (basis "cpca", clusters, terms, grid, residuals); emissive.exr and points.exr
//   copied from the bake.
//
// Pack (pano-pack on a cpca fit): per pixel n(p) = |w(p)| (0 for black pixels) and the unit
//   coefficients u_j = w_j / n are quantised per cluster and term to [0, Q] with scale/bias
//   (min and max of u_j over the cluster); the colour stored is a(p)·n(p). Scales and biases
//   are folded into the functions: B'_{c,j} = scale_{c,j} B_{c,j}, B'_{c,t} = B_{c,t} +
//   Σ_j bias_{c,j} B_{c,j}, so a relighter computes a' · (Σ_j (q_j/Q) B'_j + B'_t) with no
//   per-cluster tables. Files:
//     u8/u16: cluster.png (8-bit if C ≤ 256 else 16-bit, one channel), colour.png (RGB; u8:
//       sRGB-encoded a'/colour_scale, decoded by the sRGB transfer as an sRGB texture does;
//       u16: linear a'/colour_scale), wNN.png (RGBA: terms 4·NN .. 4·NN+3, unused channels
//       0), bases.png (one channel, signed square-root companding per function:
//       B' = sign(y)·y²·M, y = (q − h)/h, h = 2^(bits−1) − 1, M = max |B'| in pack.json's
//       function_codes; linear codes left per-cluster blotches), pack.json.
//     half: cpca.exr (half: cluster, a.R a.G a.B, w00 ..) and bases.exr (half), unquantised.
//   A model's size is every byte of these files (size_on_disk in pack.json).
//
// Grids: every kind. On ring grids (latlong, hemi-latlong) the functions are lat-long light
// images, interpolated bilinearly, as GL_LINEAR does in the GL relighter. On Fibonacci and
// Gauss grids they are interpolated by the floor's planar barycentric rule (grid_interp.hpp)
// and stored one row of N values per function (cpca_function_image); the CPU relighter takes
// them, the GL relighter refuses them (its lookups are texture filtering, which has no
// barycentric equivalent).
#pragma once
#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "panorelight/fit/fit_info.hpp"
#include "panorelight/math/envmap.hpp"
#include "panorelight/math/lightgrid.hpp"
#include "panorelight/math/panorama.hpp"
#include "panorelight/pack/pack_info.hpp"

namespace pano {

class Progress;
struct BakeReplay;

struct CpcaOptions {
  // Defaults: measured on the attic at 1024x256 (latlong:16x32), the u8 pack fits in SH k=16
  // u8's bytes (1.21 MB against 1.29 MB) at 28.7 dB held-out sRGB PSNR (SH: 22.7 dB).
  int clusters = 768;  // C
  int terms = 2;       // t per pixel
  int reduce = 64;     // dimensions of the global PCA used for clustering
  int kmeans_iterations = 8;
  int iterations = 4;  // CPCA reassignment rounds
  int power_iterations = 3;
  uint64_t seed = 1;
  uint64_t max_memory = 0;  // refuse up front above it (0 = no cap)
  // The streamed fit of a bake (fit_cpca_stream) only: the grid the pixels are clustered on
  // ("" = a lat-long bake's own grid up to 2048 lights, else latlong:16x32, hemi-latlong:8x32
  // on hemisphere grids; Fibonacci and Gauss bakes latlong:16x32) and the extra pixel-space
  // directions per cluster kept for the dense pass (its range, t + oversample).
  std::string cluster_grid;
  int oversample = 4;
  // The streamed fit only, for the vis basis (direct_vis.hpp): the grid the functions are
  // fitted on ("" = the bake's) and whether the bounces alone are fitted (Baker RenderPart::
  // Indirect) instead of the whole value.
  std::string fit_grid;
  bool indirect_only = false;
};

// The model in memory (float fit or dequantised pack): what every relighter reads.
struct CpcaModel {
  int width = 0, height = 0;
  int clusters = 0, terms = 0;  // t; each cluster has t + 1 functions (the last: offset)
  LightGrid grid;
  PanoramaSpec pano;
  std::vector<uint32_t> cluster;  // W·H
  std::vector<float> colour;      // W·H·3, a'(p) (colour times the coefficients' norm in a pack)
  std::vector<float> coeffs;      // W·H·t, coefficient j of pixel p at p·t + j
  // Functions sampled at the grid lights: basis[(c·N + l)·(t+1) + j] (cluster, light, function:
  // a relighter's taps read t+1 consecutive floats).
  std::vector<float> basis;
  std::vector<float> emissive;    // W·H·3, zero when absent
  std::string bake_hash, source;  // source: "fit" or "pack:<format>"
  float colour_scale = 1.0f;      // a u8/u16 pack's colour scale (pack.json), 1 otherwise
  size_t npixels() const { return size_t(width) * size_t(height); }
  int functions() const { return terms + 1; }
  const float* function_row(uint32_t c, size_t light) const {
    return &basis[(size_t(c) * grid.size() + light) * size_t(terms + 1)];
  }
};

// The functions' image (bases.exr, bases.png): function (c, j) is the np × nt block of rows
// [(c·(t+1) + j)·nt, +nt), light l at row l / np, column l % np: on ring grids (latlong,
// hemi-latlong) np = n_φ, nt = n_θ (a lat-long light image, the GL relighter's texture); on
// Fibonacci and Gauss grids one row of the N lights in grid order (np = N, nt = 1).
struct CpcaFunctionImage {
  int np = 0, nt = 0;
};
inline CpcaFunctionImage cpca_function_image(const LightGrid& g) {
  if (g.kind == GridKind::LatLong || g.kind == GridKind::HemiLatLong) return {g.n_phi, g.n_theta};
  return {int(g.size()), 1};
}

// Channel names of cpca.exr: "cluster", "a.R" .., "w03".
std::vector<std::string> cpca_channels(int terms);

// The fit: reads OUT/tiles, writes OUT/fit (cpca.exr, bases.exr, fit.json last, emissive.exr
// and points.exr copied from the bake). Throws Error Usage for bad options, BadInput for
// too few pixels. Returns fit.json's contents, with the run time.
FitInfo fit_cpca(const std::string& tiles_dir, const std::string& out_dir, const CpcaOptions& opt,
                 const std::string& tool, Progress* progress = nullptr);

// The streamed fit of a bake folder with no tile store (pano-fit BAKE --basis cpca; dense
// grids, whose tile store would be gigabytes): the bake is replayed (bake_replay.hpp) and
//   1. the grid lights of opt.cluster_grid are rendered and held in memory (half, as a tile
//      store holds them), and steps 1–3 of the fit run on them: the colour a(p), the
//      clusters, and per cluster the top t + oversample principal directions in pixel space
//      (its range U_c, orthonormal, n_c × r);
//   2. every light of the bake's grid is rendered once, in batches, and each cluster keeps
//      only Y_c = U_cᵀ X̂_c (X̂: the normalised responses, rows scaled by the cluster-grid
//      norms): r × N floats per cluster instead of n_c × N;
//   3. per cluster the SVD Y_c = P Σ Qᵀ gives the functions B_j = Q_j (N-dimensional, at every
//      grid light) and the coefficients w(p) = |x_p| (U_c P Σ)_p (randomised range-finder
//      SVD with the range from step 1: X̂_c ≈ U_c Y_c).
// When the cluster grid is the bake's own grid, step 2 is skipped and the fit is the
// tile-store fit's (fit_cpca) on the same data, bit for bit. Peak memory ≈ the cluster grid's
// half and float responses (P·N_c·14 bytes) + C·r·N·4 + the bake's GI operators. fit.json
// records "source": "stream", the bake folder and the cluster grid. Throws like fit_cpca, and
// BadInput naming the manifest when the bake cannot be replayed (bake_replay.hpp).
// `replay`: the bake already replayed (replay_bake(bake_dir)) by a caller that needs it too (the
// vis fit); null: replayed here. Its render part is set for the fit and restored after.
FitInfo fit_cpca_stream(const std::string& bake_dir, const std::string& out_dir,
                        const CpcaOptions& opt, const std::string& tool,
                        Progress* progress = nullptr, BakeReplay* replay = nullptr);

// An environment's weights for a CPCA model: E[(c·(t+1) + j)·3 + ch] = (intensity/π)
// Σ_l e_l,ch B_{c,j}(L_l), e the environment splatted onto the grid lights by the
// interpolation taps (cpca_relight.cpp); a pixel's value is a'(p)·(Σ_j w_j E_{c,j} + E_{c,t}).
// The CPU relighter and the GL one (gl/cpca_gl.hpp) both use it. irradiance (3 values, when
// given): Σ_l e_l per channel.
// The environment splatted onto the grid lights by the interpolation taps (the adjoint of
// grid_interp.hpp's rule): e[l·3 + c] = Σ_pixels E_c ΔΩ weight_l, rows summed in order (the
// same bytes at any thread count). cpca_env_weights and the vis basis's direct part use it.
std::vector<double> env_grid_splat(const LightGrid& grid, const EnvImage& env);
std::vector<float> cpca_env_weights(const CpcaModel& m, const EnvImage& env, double intensity,
                                    double irradiance[3] = nullptr);

// Reads OUT/fit of a cpca fit (checks channels, sizes, hashes, cluster ids). Throws BadInput.
CpcaModel load_cpca_fit(const std::string& fit_dir);
// Reads OUT/pack of a cpca pack, dequantised as a relighter does. Throws BadInput/IO.
CpcaModel load_cpca_pack(const std::string& pack_dir);
// A cpca pack when the folder has pack.json, else a cpca fit.
CpcaModel load_cpca_model(const std::string& dir);

// Packs a cpca fit into OUT/pack (u8, u16 or half; PNG zlib `png_level`).
// Returns what it wrote to pack.json (written last).
PackInfo pack_cpca(const std::string& fit_dir, const std::string& out_dir, PackFormat format,
                   int png_level, const std::string& tool);

}  // namespace pano
