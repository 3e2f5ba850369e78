// pano-ycube: the SH basis Y_0..Y_{k-1} as cube-maps in OpenEXR's envmap layout (OUT/ycube), or
// with --model a CPCA fit's or pack's cluster functions (pack/cpca_cube.hpp).
#include <fmt/format.h>

#include "cli.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/math/cubemap.hpp"
#include "panorelight/pack/cpca_cube.hpp"
#include "panorelight/pack/ycube.hpp"

namespace {

struct Options {
  std::string out_dir;
  int k = 16, size = 64;
  std::string format = "float";
  std::string model;
};

}  // namespace

int main(int argc, char** argv) {
  pano::Cli cli("pano-ycube", "Write the SH basis functions Y_i as OpenEXR cube-maps");
  Options o;
  cli.app.add_option("-k", o.k, "Number of SH coefficients, a square 1..64");
  cli.app.add_option("--size", o.size, "Cube face size in texels (image is size x 6*size)");
  cli.add_output(o.out_dir, "Output folder");
  cli.app.add_option("--format", o.format,
                     "float (Y00.exr float32) or u8 (Y00.png with per-map scale/bias)");
  cli.app.add_option("--model", o.model,
                     "A cpca fit or pack folder: write its cluster functions as cube-maps "
                     "(cNNNN.exr, half, channels B0..Bt; --size default 64) instead of the SH "
                     "basis");
  return cli.run(argc, argv, [&] {
    if (!o.model.empty()) {
      if (cli.app.count("-k") || cli.app.count("--format"))
        throw pano::Error(pano::Exit::Usage, "",
                          "-k and --format are the SH basis's; --model writes the model's "
                          "functions as half cube-maps");
      const pano::CpcaCubeInfo c = pano::write_cpca_cubes(o.model, o.out_dir, o.size, cli.tool());
      cli.info(fmt::format("{} clusters x {} functions as cube-maps {}x{} (half) in {}: {} bytes",
                           c.clusters, c.terms + 1, o.size, 6 * o.size, o.out_dir, c.size_on_disk));
      return;
    }
    pano::YcubeOptions yo;
    yo.k = o.k;
    yo.size = o.size;
    yo.format = pano::parse_ycube_format(o.format, "--format");
    const pano::YcubeInfo y = pano::write_ycube(o.out_dir, yo, cli.tool());
    cli.info(fmt::format("{} cube-maps {}x{} ({}) in {}: {} bytes", o.k, o.size, 6 * o.size,
                         o.format, o.out_dir, y.size_on_disk));
  });
}
