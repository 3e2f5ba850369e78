// pano-bench group "relight.nearfield": the near-field point-light model (pointlight.hpp) of the
// default attic at the seed's 1024x256 with 2 bounces (pano-bake with a 1x2 grid: the model does
// not depend on the grid), relighting its held-out light "point-mid-2m" hot (the model loaded
// once, the light moved by a millimetre every frame so nothing is cached between frames).
//   relight.nearfield         frames per second vs the 100 fps goal (issue 13)
//   relight.nearfield.direct  the same without the indirect operator (shadow map + BRDF only)
// The figure splits a frame into the shadow cube map, the indirect operator and the pixel pass
// (each part's best over the frames).
#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "bench.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/relight/pointlight.hpp"

namespace fs = std::filesystem;

namespace pano::bench {
namespace {

const bool reg = add("relight.nearfield", [](const Context& c) {
  const std::string attic = (fs::path(c.work_dir) / "attic" / "attic.gltf").string();
  if (!fs::exists(attic)) {
    std::string cmd = fmt::format("'{}/pano-scenegen' -q attic -o '{}'", c.bin_dir, attic);
    if (std::system(cmd.c_str()) != 0) throw_io(attic, "cannot generate the attic scene");
  }
  const std::string out = (fs::path(c.work_dir) / "point-bake").string();
  const std::string size = c.quick ? "512x128" : "1024x256";
  std::string cmd = fmt::format(
      "'{}/pano-bake' '{}' -o '{}' -q --size {} --grid latlong:1x2 --bounces 2 --no-ref", c.bin_dir,
      attic, out, size);
  if (std::system(cmd.c_str()) != 0) throw_io(out, "pano-bake failed: {}", cmd);
  PointLightMaps maps = read_pointlight(out + "/" + kPointLightFile);
  const int W = maps.width, H = maps.height;
  PointLightMaps direct_maps = maps;
  direct_maps.indirect.reset();
  direct_maps.ls_hidden.clear();
  const PointLightRelighter nf(std::move(maps)), direct(std::move(direct_maps));
  Light pl;
  pl.type = LightType::Point;
  pl.position = {0.0, 2.0, -1.2};
  pl.intensity = 4;
  RelightAccum acc(W, H);
  const int reps = c.quick ? 3 : 20;
  int frame = 0;
  auto run = [&](const PointLightRelighter& r) {
    return time_best(reps, [&] {
      pl.position.x = 1e-3 * double(frame++ % 100);
      r.add(pl, acc);
    });
  };
  nf.add(pl, acc);
  const double t = run(nf), td = run(direct);
  // The split: each part's best over as many more frames (one frame's split is noise on a
  // shared VM).
  PointLightTimes split{1e30, 1e30, 1e30}, one;
  for (int i = 0; i < reps; ++i) {
    pl.position.x = 1e-3 * double(frame++ % 100);
    nf.add(pl, acc, &one);
    split.cube = std::min(split.cube, one.cube);
    split.indirect = std::min(split.indirect, one.indirect);
    split.pixels = std::min(split.pixels, one.pixels);
  }
  std::vector<Figure> figs;
  figs.push_back(
      {"relight.nearfield", 1.0 / t, 100.0, "frames/s",
       fmt::format("{}x{} attic, 2 bounces ({} cache points), shadow cube {}^2 x 6, "
                   "hot; best of {} frames: cube {:.1f} ms, indirect {:.1f} ms, pixels {:.1f} "
                   "ms; limit = the 100 fps goal",
                   W, H, nf.maps().indirect ? nf.maps().indirect->org.size() : 0, nf.options().face,
                   reps, split.cube * 1e3, split.indirect * 1e3, split.pixels * 1e3)});
  figs.push_back({"relight.nearfield.direct", 1.0 / td, 100.0, "frames/s",
                  fmt::format("the same without the indirect operator: {:.1f} ms of the {:.1f} ms "
                              "frame are the bounces",
                              (t - td) * 1e3, t * 1e3)});
  return figs;
});

}  // namespace
}  // namespace pano::bench
