// pano-pack: quantise a fit (OUT/fit) into engine formats (OUT/pack): SH maps with per-map
// scale and bias (pack.hpp; reports the quantisation error in coefficient space and after
// relighting), or a CPCA model (cpca.hpp).
#include <fmt/format.h>

#include "cli.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/fit/cpca.hpp"
#include "panorelight/pack/pack.hpp"
#include "panorelight/pack/vis_pack.hpp"
#include "panorelight/relight/model.hpp"

namespace {

struct Options {
  std::string fit_dir, out_dir;
  std::string format = "u8", scale_bias = "per-map", layout = "rgb";
  int png_level = 9, relight_dirs = 64;
};

}  // namespace

int main(int argc, char** argv) {
  pano::Cli cli(
      "pano-pack",
      "Pack a fit (OUT/fit: SH maps or CPCA) into 8-bit, 16-bit or half maps for engines");
  Options o;
  cli.app.add_option("fit", o.fit_dir, "Fit folder (shmaps.exr, fit.json)")->required();
  cli.app.add_option("-o,--output", o.out_dir, "Output pack folder")->required();
  cli.app.add_option("--format", o.format, "u8 (PNG), u16 (PNG) or half (EXR)");
  auto* sb_opt = cli.app.add_option("--scale-bias", o.scale_bias,
                                    "per-map (min/max per coefficient and channel), global, or "
                                    "seed ([-1,1] -> [0,1], clamps); u8/u16 only");
  cli.app.add_option("--layout", o.layout,
                     "rgb (cNN.png per coefficient) or rgba (scalar maps packed 4 per pNN.png)");
  cli.app.add_option("--png-level", o.png_level, "PNG zlib compression level")
      ->check(CLI::Range(0, 9));
  cli.app
      .add_option("--relight-dirs", o.relight_dirs,
                  "Off-grid directions of the relight error check")
      ->check(CLI::Range(1, 4096));
  return cli.run(argc, argv, [&] {
    if (pano::surface_basis(pano::model_basis(o.fit_dir))) {
      if (sb_opt->count() > 0)
        throw pano::Error(pano::Exit::Usage, "", "--scale-bias applies to SH maps only");
      const pano::PackInfo p =
          pano::pack_vis(o.fit_dir, o.out_dir, pano::parse_pack_format(o.format, "--format"),
                         o.png_level, cli.tool());
      const std::string direct = p.basis == pano::Basis::Traced ? "traced" : "vis " + p.grid_spec();
      cli.info(fmt::format("{} + cpca {} clusters x {} terms, {}: {} bytes on disk", direct,
                           p.clusters, p.terms, pano::pack_format_name(p.format), p.size_on_disk));
      return;
    }
    if (pano::model_basis(o.fit_dir) == pano::Basis::Cpca) {
      if (sb_opt->count() > 0)
        throw pano::Error(pano::Exit::Usage, "", "--scale-bias applies to SH maps only");
      const pano::PackInfo p =
          pano::pack_cpca(o.fit_dir, o.out_dir, pano::parse_pack_format(o.format, "--format"),
                          o.png_level, cli.tool());
      cli.info(fmt::format("cpca {} clusters x {} terms, {}: {} bytes on disk", p.clusters, p.terms,
                           pano::pack_format_name(p.format), p.size_on_disk));
      return;
    }
    pano::PackOptions po;
    po.format = pano::parse_pack_format(o.format, "--format");
    po.scale_bias = pano::parse_pack_scale_bias(o.scale_bias);
    po.layout = pano::parse_pack_layout(o.layout);
    po.png_level = o.png_level;
    po.relight_dirs = o.relight_dirs;
    if (po.format == pano::PackFormat::Half && sb_opt->count() > 0 &&
        po.scale_bias != pano::PackScaleBias::PerMap)
      throw pano::Error(pano::Exit::Usage, "", "--scale-bias applies to u8/u16 only");
    const pano::PackInfo p = pano::pack_shmaps(o.fit_dir, o.out_dir, po, cli.tool());
    cli.info(fmt::format("{} k={} {}x{} {} {}: {} map bytes on disk",
                         pano::pack_format_name(p.format), p.k, p.width, p.height, p.layout,
                         p.scale_bias, p.size_on_disk));
    if (p.quantisation)
      cli.info(fmt::format("coefficient error: rms {:.3g}, max {:.3g}, clamped {}",
                           p.quantisation->rms_error, p.quantisation->max_error,
                           p.quantisation->clamped));
    for (const pano::PackMap& m : p.maps)
      cli.info(fmt::format("  c{:02d}.{}: scale {:.6g} bias {:.6g} rms {:.3g} max {:.3g}", m.i, m.c,
                           m.scale, m.bias, m.rms_error, m.max_error));
    if (p.relight)
      cli.info(fmt::format(
          "relit over {} off-grid directions: RMSE {:.3g}, max {:.3g}, PSNR {} dB "
          "(peak {:.4g})",
          p.relight->directions, p.relight->rmse, p.relight->max_abs_error,
          p.relight->psnr_db ? fmt::format("{:.2f}", *p.relight->psnr_db) : std::string("inf"),
          p.relight->peak));
  });
}
