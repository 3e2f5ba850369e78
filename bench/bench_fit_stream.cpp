// pano-bench group "fit.stream": the dense grid's bake and streamed CPCA fit (cpca.hpp
// fit_cpca_stream) of the attic, as Makefile.assets' `dense` target runs them (pano-bake
// --no-ref --bounces 2, then pano-fit BAKE --basis cpca --clusters 256 --terms 2), against the
// issue's budget, and the fit's light throughput against the bake's own rendering:
//   fit.stream.wall     wall seconds of bake + fit (latlong:64x128 at 1024x256) vs the 300 s goal
//   fit.stream.memory   peak resident bytes of the two (getrusage of the children) vs 4 GiB
//   fit.stream.lights   grid lights per second through the streamed fit vs the rate
//                       Baker::render (the same bake replayed, 2 bounces) renders them alone
// --quick: 256x64, latlong:32x64 clustered on latlong:8x16, 32 clusters.
#include <fmt/format.h>
#include <sys/resource.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>

#include "bench.hpp"
#include "panorelight/bake/bake_replay.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/metadata.hpp"

namespace fs = std::filesystem;

namespace pano::bench {
namespace {

std::vector<Figure> run(const Context& c) {
  const fs::path dir = fs::path(c.work_dir) / "fit-stream";
  fs::create_directories(dir);
  const std::string attic = (dir / "attic.gltf").string();
  if (!fs::exists(attic) &&
      std::system(fmt::format("'{}/pano-scenegen' -q attic -o '{}'", c.bin_dir, attic).c_str()) !=
          0)
    throw_io(attic, "cannot generate the attic scene");
  const std::string grid = c.quick ? "latlong:32x64" : "latlong:64x128";
  const std::string size = c.quick ? "256x64" : "1024x256";
  const std::string fit_args =
      c.quick ? "--clusters 32 --terms 2 --cluster-grid latlong:8x16" : "--clusters 256 --terms 2";
  const std::string thr = c.threads > 0 ? fmt::format(" --threads {}", c.threads) : "";
  const std::string bake = (dir / "bake").string(), fit = (dir / "fit").string();
  // The attic's own camera and its 7 held-out suns are not needed: the grid is the work.
  const double t_bake =
      wall_of(fmt::format("'{}/pano-bake' '{}' -o '{}' -q --no-ref --grid {} "
                          "--size {} --bounces 2{}",
                          c.bin_dir, attic, bake, grid, size, thr));
  const double t_fit = wall_of(fmt::format("'{}/pano-fit' '{}' -o '{}' -q --basis cpca {}{}",
                                           c.bin_dir, bake, fit, fit_args, thr));
  rusage ru{};
  getrusage(RUSAGE_CHILDREN, &ru);
  const double peak = double(ru.ru_maxrss) * 1024.0;  // the largest child so far, in bytes
  const size_t lights = make_grid(grid).size();

  // The limit: the replayed bake renders a sample of its grid lights, nothing else.
  BakeReplay rp = replay_bake(bake);
  std::vector<float> rgb(rp.baker->primary().count * 3);
  const size_t sample = c.quick ? 64 : 128;
  double t_render = time_best(2, [&] {
    for (size_t j = 0; j < sample; ++j) rp.render_grid_light(j * (lights / sample), rgb.data());
  });
  const double render_rate = double(sample) / t_render;

  std::vector<Figure> figs;
  figs.push_back({"fit.stream.wall", t_bake + t_fit, 300.0, "s",
                  fmt::format("wall seconds: pano-bake --no-ref --grid {} --size {} --bounces 2 "
                              "({:.1f} s) + pano-fit BAKE --basis cpca {} ({:.1f} s); limit = the "
                              "5-minute goal, ratio < 1 meets it",
                              grid, size, t_bake, fit_args, t_fit)});
  figs.push_back({"fit.stream.memory", peak, 4.0 * 1024 * 1024 * 1024, "bytes",
                  "peak resident set of the largest of the two (getrusage RUSAGE_CHILDREN); "
                  "limit = the 4 GiB goal, ratio < 1 meets it"});
  figs.push_back({"fit.stream.lights", double(lights) / t_fit, render_rate, "lights/s",
                  fmt::format("{} grid lights through the whole fit (replay, cluster grid, "
                              "dense pass, SVDs, files); limit = Baker::render alone on {} of "
                              "them (2 bounces, replayed), the rate no streamed fit can pass",
                              lights, sample)});
  fs::remove_all(dir);
  return figs;
}

const bool reg = add("fit.stream", run);

}  // namespace
}  // namespace pano::bench
