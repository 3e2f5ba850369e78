// pano-fit: fits a basis to a tile store (OUT/tiles -> OUT/fit): SH (shfit.hpp) or clustered
// PCA (cpca.hpp), or to a bake folder: cpca streamed, vis (direct_vis.hpp). pano-shfit is the
// SH-only name of the same fit.
#include <cmath>
#include <filesystem>
#include <optional>

#include "cli.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/memlimit.hpp"
#include "panorelight/core/progress.hpp"
#include "panorelight/fit/cpca.hpp"
#include "panorelight/fit/direct_vis.hpp"
#include "panorelight/fit/shfit.hpp"
#include "panorelight/math/sh.hpp"

#ifndef PANO_FIT_TOOL
#define PANO_FIT_TOOL "pano-fit"
#endif

namespace {
struct Options {
  std::string tiles, out;
  std::string basis = "sh";
  int k = 16;
  std::string method = "auto";  // lsq, or ridge on ill-conditioned grids
  std::string window = "none";
  std::string max_memory = "none";
  pano::CpcaOptions cpca;
  bool cpca_counts_given = false;  // --clusters or --terms on the command line
  std::string indirect_grid = pano::VisOptions().indirect_grid;
  std::string vis_grid;
};

std::string num(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? fmt::format("{:.4g}", *v) : std::string("undefined");
}

// A bake folder (manifest.json, no tiles.json) is fitted by replaying the bake (cpca only).
bool is_bake(const std::string& dir) {
  return !std::filesystem::exists(std::filesystem::path(dir) / "tiles.json") &&
         std::filesystem::exists(std::filesystem::path(dir) / "manifest.json");
}

void fit_sh(const pano::Cli& cli, const Options& o) {
  if (is_bake(o.tiles))
    pano::throw_input(o.tiles,
                      "a bake folder, not a tile store: --basis sh fits a tile store (pano-rebin, "
                      "or pano-bake --tiles); only --basis cpca streams a bake");
  pano::FitOptions fo;
  fo.k = o.k;
  fo.max_memory = pano::parse_max_memory(o.max_memory);
  if (pano::sh_band_for_count(o.k) < 0) pano::throw_usage("k must be a square 1..64 (got {})", o.k);
  if (o.method != "auto") pano::parse_fit_method(o.method, fo);
  pano::parse_window(o.window, fo);
  pano::Progress bar("fit", 0, cli.progress() && pano::Progress::stderr_is_tty());
  const pano::FitInfo f = pano::fit_tile_store(
      o.tiles, o.out, fo, cli.tool(), [&](const std::string& m) { cli.warn(m); }, &bar);
  cli.info(fmt::format(
      "sh k = {} ({}), condition {}, residual RMS {} (relative {}), LOO RMS {} (relative {}), "
      "{:.2f} s",
      f.k, f.method_spec(), num(f.sh.condition_number), num(f.sh.residual_rms),
      num(f.sh.residual_rms_relative), num(f.sh.loo_rms), num(f.sh.loo_rms_relative), f.seconds));
}

void fit_cpca(const pano::Cli& cli, const Options& o) {
  pano::CpcaOptions co = o.cpca;
  co.max_memory = pano::parse_max_memory(o.max_memory);
  pano::Progress bar("fit", 0, cli.progress() && pano::Progress::stderr_is_tty());
  const bool stream = is_bake(o.tiles);
  const pano::FitInfo f = stream ? pano::fit_cpca_stream(o.tiles, o.out, co, cli.tool(), &bar)
                                 : pano::fit_cpca(o.tiles, o.out, co, cli.tool(), &bar);
  cli.info(fmt::format(
      "cpca {} clusters x {} terms, residual relative {} (colour {}, basis {}), {:.2f} s",
      f.clusters, f.terms, num(f.cpca.residual_rms_relative), num(f.cpca.colour_residual_relative),
      num(f.cpca.basis_residual_relative), f.seconds));
  if (stream)
    cli.info(fmt::format("stream: cluster grid {:.2f} s, dense pass {:.2f} s (rendering {:.2f} s)",
                         f.seconds_cluster, f.seconds_dense, f.seconds_dense_render));
}
void fit_vis(const pano::Cli& cli, const Options& o, bool traced) {
  const std::string name = traced ? "traced" : "vis";
  if (!is_bake(o.tiles))
    pano::throw_input(o.tiles,
                      "not a bake folder: --basis {} replays the bake (give pano-bake's output "
                      "folder, with or without tiles)",
                      name);
  pano::VisOptions vo;
  vo.traced = traced;
  vo.indirect_grid = o.indirect_grid;
  vo.vis_grid = o.vis_grid;
  pano::CpcaOptions co = o.cpca;
  if (!o.cpca_counts_given) co.clusters = vo.indirect.clusters, co.terms = vo.indirect.terms;
  co.max_memory = pano::parse_max_memory(o.max_memory);
  vo.indirect = co;
  pano::Progress bar("fit", 0, cli.progress() && pano::Progress::stderr_is_tty());
  const pano::FitInfo f = pano::fit_vis(o.tiles, o.out, vo, cli.tool(), &bar);
  const std::string direct = traced ? std::string("traced against the occluder proxy")
                                    : fmt::format("direct visibility on {}", f.grid->spec);
  if (f.clusters == 0)
    cli.info(fmt::format("{}: {}, no indirect light (the bake has no bounces), {:.2f} s", name,
                         direct, f.seconds));
  else
    cli.info(fmt::format(
        "{}: {}, indirect cpca {} clusters x {} terms on {}, {:.2f} s (indirect {:.2f} s)", name,
        direct, f.clusters, f.terms, f.vis_indirect_grid, f.seconds, f.seconds_cluster));
}
}  // namespace

int main(int argc, char** argv) {
  pano::Cli cli(PANO_FIT_TOOL,
                "Fit a basis (SH, clustered PCA, vis or traced) to a tile store or a bake "
                "(OUT/tiles -> OUT/fit)");
  Options o;
  cli.app
      .add_option("tiles", o.tiles,
                  "Tile store folder (pano-rebin's output), or, for --basis cpca, a bake folder "
                  "without tiles (dense grids): the bake is replayed and streamed through the "
                  "fit; --basis vis and traced always take the bake folder")
      ->required();
  cli.app
      .add_option("-o,--output", o.out,
                  "Output folder (fit.json, the basis's files, "
                  "emissive.exr, points.exr)")
      ->required();
  auto* basis = cli.app.add_option("--basis", o.basis,
                                   "sh: k spherical-harmonic maps (the seed's); cpca: clustered "
                                   "PCA (per pixel a cluster, a colour and --terms "
                                   "coefficients; per cluster --terms+1 functions over light "
                                   "directions); vis: the direct light from per-pixel "
                                   "visibility of the grid lights and the BRDF, the bounces "
                                   "as cpca (from a bake folder); traced: vis's surface with "
                                   "its shadows traced at relight time against the bake's "
                                   "occluder proxy (occluders.bin), the bounces as cpca (from "
                                   "a bake folder)");
  basis->check(CLI::IsMember({"sh", "cpca", "vis", "traced"}));
  cli.app.add_option("-k", o.k, "sh: number of SH coefficients, a square (L+1)^2 from 1 to 64");
  cli.app.add_option("--method", o.method,
                     "sh: auto | quadrature | lsq | ridge:LAMBDA (auto: lsq, or ridge:0.01 on "
                     "ill-conditioned/hemisphere grids)");
  cli.app.add_option("--window", o.window, "sh: none | hanning | lanczos | sloan:LAMBDA");
  auto* clusters = cli.app.add_option("--clusters", o.cpca.clusters,
                                      "cpca: pixel clusters (1..65535; vis: of the indirect "
                                      "model, default 256)");
  auto* terms = cli.app.add_option("--terms", o.cpca.terms,
                                   "cpca: coefficients per pixel (1..64; vis: default 2)");
  cli.app.add_option("--indirect-grid", o.indirect_grid,
                     "vis: the grid the indirect (bounce) model is fitted on");
  cli.app.add_option("--vis-grid", o.vis_grid,
                     "vis: the grid whose visibility is traced (default: the bake's; denser "
                     "grids give a finer direct light, at ~N/8 bytes a pixel before zstd)");
  cli.app.add_option("--reduce", o.cpca.reduce,
                     "cpca: dimensions of the global PCA the clustering works in");
  cli.app.add_option("--iterations", o.cpca.iterations, "cpca: reassignment rounds after k-means");
  cli.app.add_option("--kmeans-iterations", o.cpca.kmeans_iterations,
                     "cpca: spherical k-means iterations");
  cli.app.add_option("--seed", o.cpca.seed, "cpca: k-means++ seed");
  cli.app.add_option("--cluster-grid", o.cpca.cluster_grid,
                     "cpca from a bake folder: the grid the pixels are clustered on (default "
                     "the bake's own grid up to 2048 lights, else latlong:16x32 or "
                     "hemi-latlong:8x32)");
  cli.app.add_option("--oversample", o.cpca.oversample,
                     "cpca from a bake folder: extra pixel-space directions per cluster (0..64)");
  cli.app.add_option(
      "--max-memory", o.max_memory,
      "Refuse up front (exit 1, before any output) when the estimated peak memory exceeds this: "
      "none, or bytes with K/M/G suffixes (binary)");
  return cli.run(argc, argv, [&] {
    Options oo = o;
    oo.cpca_counts_given = clusters->count() > 0 || terms->count() > 0;
    const pano::Basis fit_basis = pano::parse_basis(o.basis, "--basis");
    if (fit_basis == pano::Basis::Sh)
      fit_sh(cli, oo);
    else if (pano::surface_basis(fit_basis))
      fit_vis(cli, oo, fit_basis == pano::Basis::Traced);
    else
      fit_cpca(cli, oo);
  });
}
