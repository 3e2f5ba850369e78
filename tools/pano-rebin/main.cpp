// pano-rebin: per-light reference panoramas -> pixel-major tile store (lib: rebin.hpp).
#include <fmt/format.h>

#include "cli.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/progress.hpp"
#include "panorelight/tiles/rebin.hpp"

namespace {
struct Options {
  std::string input, out;
  std::string tile = "16x16";
  std::string max_memory = "1G";
  std::string mosaic;
};
}  // namespace

int main(int argc, char** argv) {
  pano::Cli cli("pano-rebin",
                "Rebin a bake's reference panoramas into a pixel-major tile store "
                "(OUT/bake -> OUT/tiles), or write one pixel's tile as a mosaic");
  Options o;
  cli.app
      .add_option("input", o.input,
                  "Bake folder (manifest.json, ref/); with --mosaic also a tile folder")
      ->required();
  cli.add_output(o.out, "Tile store folder; with --mosaic a .exr file or a folder");
  cli.app.add_option("--tile", o.tile, "Tile size WxH in pixels");
  cli.deprecated_alias(
      cli.app.add_option("--max-memory", o.max_memory,
                         "Working-set cap (bytes or K/M/G suffixes, binary); an estimate above "
                         "it is refused up front with exit 1"),
      "--memory", o.max_memory);
  cli.app.add_option("--mosaic", o.mosaic,
                     "X,Y: write pixel (X, Y)'s tile as an image over light directions instead");
  return cli.run(argc, argv, [&] {
    if (!o.mosaic.empty()) {
      int x = -1, y = -1;
      char extra = 0;
      if (std::sscanf(o.mosaic.c_str(), "%d,%d%c", &x, &y, &extra) != 2)
        pano::throw_usage("bad --mosaic '{}': expected X,Y", o.mosaic);
      std::string path = pano::write_mosaic(o.input, x, y, o.out, cli.tool());
      cli.info("wrote " + path);
      return;
    }
    pano::RebinOptions ro;
    pano::parse_tile_size(o.tile, ro.tile_w, ro.tile_h);
    ro.memory = pano::parse_memory_size(o.max_memory);
    pano::Progress bar("rebin", 0, cli.progress());
    pano::RebinStats st = pano::rebin(o.input, o.out, ro, cli.tool(), &bar);
    cli.info(fmt::format(
        "{} lights, {} bands, {:.1f} MiB written in {:.2f} s ({:.1f} MiB/s); "
        "band {:.1f} MiB, working set {:.1f} MiB, peak RSS {:.1f} MiB",
        st.lights, st.bands, st.bytes_written / 1048576.0, st.seconds,
        st.bytes_written / 1048576.0 / std::max(st.seconds, 1e-9), st.band_bytes / 1048576.0,
        st.working_set / 1048576.0, st.peak_rss / 1048576.0));
  });
}
