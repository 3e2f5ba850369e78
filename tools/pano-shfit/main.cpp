// pano-shfit: fits k SH maps to a tile store (lib: shfit.hpp).
#include "cli.hpp"
#include "panorelight/error.hpp"
#include "panorelight/memlimit.hpp"
#include "panorelight/progress.hpp"
#include "panorelight/sh.hpp"
#include "panorelight/shfit.hpp"

namespace {
struct Options {
  std::string tiles, out;
  int k = 16;
  std::string method = "auto";  // lsq, or ridge on ill-conditioned grids
  std::string window = "none";
  std::string max_memory = "none";
};
}  // namespace

int main(int argc, char** argv) {
  pano::Cli cli("pano-shfit",
                "Fit k spherical-harmonic maps to a tile store (OUT/tiles -> OUT/fit)");
  Options o;
  cli.app.add_option("tiles", o.tiles, "Tile store folder (pano-rebin's output)")->required();
  cli.app
      .add_option("-o,--output", o.out,
                  "Output folder (shmaps.exr, fit.json, emissive.exr, points.exr)")
      ->required();
  cli.app.add_option("-k", o.k, "Number of SH coefficients, a square (L+1)^2 from 1 to 64");
  cli.app.add_option("--method", o.method,
                     "auto | quadrature | lsq | ridge:LAMBDA (auto: lsq, or ridge:0.01 on "
                     "ill-conditioned/hemisphere grids)");
  cli.app.add_option("--window", o.window, "none | hanning | lanczos | sloan:LAMBDA");
  cli.app.add_option(
      "--max-memory", o.max_memory,
      "Refuse up front (exit 1, before any output) when the estimated peak memory exceeds this: "
      "none, or bytes with K/M/G suffixes (binary)");
  return cli.run(argc, argv, [&] {
    pano::FitOptions fo;
    fo.k = o.k;
    fo.max_memory = pano::parse_max_memory(o.max_memory);
    if (pano::sh_band_for_count(o.k) < 0)
      pano::throw_usage("k must be a square 1..64 (got {})", o.k);
    if (o.method != "auto") pano::parse_fit_method(o.method, fo);
    pano::parse_window(o.window, fo);
    pano::Progress bar("fit", 0, cli.progress() && pano::Progress::stderr_is_tty());
    auto fj = pano::fit_tile_store(
        o.tiles, o.out, fo, cli.tool(), [&](const std::string& m) { cli.warn(m); }, &bar);
    auto num = [](const nlohmann::ordered_json& v) {
      return v.is_number() ? fmt::format("{:.4g}", v.get<double>()) : std::string("undefined");
    };
    cli.info(fmt::format(
        "k = {} ({}), condition {}, residual RMS {} (relative {}), LOO RMS {} "
        "(relative {}), {:.2f} s",
        fj["k"].get<int>(), fj["params"]["method"].get<std::string>(), num(fj["condition_number"]),
        num(fj["residual_rms"]), num(fj["residual_rms_relative"]), num(fj["loo_rms"]),
        num(fj["loo_rms_relative"]), fj["seconds"].get<double>()));
  });
}
