// pano-ycube: the SH basis Y_0..Y_{k-1} as cube-maps in OpenEXR's envmap layout (OUT/ycube).
#include <fmt/format.h>

#include "cli.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/math/cubemap.hpp"
#include "panorelight/pack/ycube.hpp"

namespace {

struct Options {
  std::string out_dir;
  int k = 16, size = 64;
  std::string format = "float";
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
  return cli.run(argc, argv, [&] {
    pano::YcubeOptions yo;
    yo.k = o.k;
    yo.size = o.size;
    if (o.format == "float")
      yo.format = pano::YcubeFormat::Float;
    else if (o.format == "u8")
      yo.format = pano::YcubeFormat::U8;
    else
      throw pano::Error(pano::Exit::Usage, "", "--format '" + o.format + "': must be float or u8");
    const pano::YcubeInfo y = pano::write_ycube(o.out_dir, yo, cli.tool());
    cli.info(fmt::format("{} cube-maps {}x{} ({}) in {}: {} bytes", o.k, o.size, 6 * o.size,
                         o.format, o.out_dir, y.size_on_disk));
  });
}
