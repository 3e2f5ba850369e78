// The streamed CPCA fit of a bake (cpca.hpp fit_cpca_stream, pano-fit BAKE --basis cpca):
// the tile-store fit's bytes when the cluster grid is the bake's grid, the Lambertian closed
// form on a denser grid than the one it clusters on (as good as the in-memory fit of that
// grid's tile store), the same bytes at any thread count, and bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "lambert.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/relight/model.hpp"
#include "testutil.hpp"

using namespace pano;
using pano::test::mean_srgb_psnr;
using pano::test::tool_ok;
namespace fs = std::filesystem;

namespace {

// A Lambertian sphere seen from outside (direct light only) on `grid`, with its tile store.
std::string sphere_bake(const std::string& name, const std::string& grid) {
  std::string dir = test::temp_dir(name);
  EXPECT_TRUE(tool_ok("pano-scenegen", {"sphere", "-o", dir + "/sphere.gltf", "--lambert",
                                        "--albedo", "0.8,0.5,0.25"}));
  EXPECT_TRUE(tool_ok("pano-bake", {dir + "/sphere.gltf", "-o", dir + "/bake", "--mapping",
                                    "equirect", "--size", "96x48", "--grid", grid, "--eye",
                                    "0,0,1.8", "--no-ref", "--tiles", dir + "/tiles", "-q"}));
  return dir;
}

void expect_same_pixels(const std::string& a, const std::string& b) {
  Image ia = read_image(a), ib = read_image(b);
  EXPECT_EQ(ia.channels, ib.channels) << a;
  EXPECT_EQ(ia.data, ib.data) << a << " and " << b << " differ";
}

}  // namespace

// On the bake's own grid the stream holds every light in memory: the tile-store fit exactly.
TEST(CpcaStream, OnItsOwnGridIsTheTileStoreFit) {
  const std::string d = sphere_bake("cpca-stream-same", "latlong:16x32");
  ASSERT_TRUE(tool_ok("pano-fit", {d + "/tiles", "-o", d + "/fit-tiles", "--basis", "cpca",
                                   "--clusters", "12", "--terms", "3", "-q"}));
  ASSERT_TRUE(tool_ok("pano-fit", {d + "/bake", "-o", d + "/fit-stream", "--basis", "cpca",
                                   "--clusters", "12", "--terms", "3", "-q"}));
  expect_same_pixels(d + "/fit-tiles/cpca.exr", d + "/fit-stream/cpca.exr");
  expect_same_pixels(d + "/fit-tiles/bases.exr", d + "/fit-stream/bases.exr");
  json fj = read_json_file(d + "/fit-stream/fit.json");
  EXPECT_EQ(fj["source"], "stream");
  EXPECT_EQ(fj["stream"]["cluster_grid"], "latlong:16x32");
  // The energy sums run in another order (pixel blocks, not tiles): equal to rounding.
  EXPECT_NEAR(fj["residual_rms_relative"].get<double>(),
              read_json_file(d + "/fit-tiles/fit.json")["residual_rms_relative"].get<double>(),
              1e-12);
}

// latlong:32x64 clustered on latlong:8x16: relative RMS against a·max(0, N·L) at 5 off-grid
// lights within 10% (+ 0.002) of the in-memory fit of the 32x64 tile store, and below 0.02
// (measured here: tile-store fit 0.0085, stream 0.0087, its u8 pack 0.0097).
TEST(CpcaStream, DenseGridMatchesClosedFormAsTheInMemoryFit) {
  const std::string d = sphere_bake("cpca-stream-dense", "latlong:32x64");
  ASSERT_TRUE(tool_ok("pano-fit", {d + "/tiles", "-o", d + "/fit-tiles", "--basis", "cpca",
                                   "--clusters", "16", "--terms", "3", "-q"}));
  ASSERT_TRUE(
      tool_ok("pano-fit", {d + "/bake", "-o", d + "/fit-stream", "--basis", "cpca", "--clusters",
                           "16", "--terms", "3", "--cluster-grid", "latlong:8x16", "-q"}));
  ASSERT_TRUE(
      tool_ok("pano-pack", {d + "/fit-stream", "-o", d + "/pack-stream", "--format", "u8", "-q"}));
  const double tiles =
      test::lambert_error(*load_model(d + "/fit-tiles"), d + "/bake", test::off_grid_lights());
  const double stream =
      test::lambert_error(*load_model(d + "/fit-stream"), d + "/bake", test::off_grid_lights());
  const double pack =
      test::lambert_error(*load_model(d + "/pack-stream"), d + "/bake", test::off_grid_lights());
  std::printf(
      "latlong:32x64 sphere, relative RMS vs a max(0, N.L): tile-store fit %.4f, "
      "stream %.4f, its u8 pack %.4f\n",
      tiles, stream, pack);
  EXPECT_LT(stream, 0.02);
  EXPECT_LT(pack, 0.02);
  EXPECT_LE(stream, tiles * 1.1 + 0.002);
  json fj = read_json_file(d + "/fit-stream/fit.json");
  EXPECT_EQ(fj["grid"]["spec"], "latlong:32x64");
  EXPECT_EQ(fj["stream"]["cluster_grid"], "latlong:8x16");
  // By default a grid of up to 2048 lights is clustered on itself: the tile-store fit exactly.
  ASSERT_TRUE(tool_ok("pano-fit", {d + "/bake", "-o", d + "/fit-own", "--basis", "cpca",
                                   "--clusters", "16", "--terms", "3", "-q"}));
  EXPECT_EQ(read_json_file(d + "/fit-own/fit.json")["stream"]["cluster_grid"], "latlong:32x64");
  expect_same_pixels(d + "/fit-tiles/cpca.exr", d + "/fit-own/cpca.exr");
  expect_same_pixels(d + "/fit-tiles/bases.exr", d + "/fit-own/bases.exr");
}

TEST(CpcaStream, SameBytesAtAnyThreadCount) {
  const std::string d = sphere_bake("cpca-stream-threads", "latlong:16x32");
  for (const char* t : {"1", "2"})
    ASSERT_TRUE(tool_ok("pano-fit", {d + "/bake", "-o", d + "/fit-t" + std::string(t), "--basis",
                                     "cpca", "--clusters", "8", "--terms", "2", "--cluster-grid",
                                     "latlong:8x16", "--threads", t, "-q"}));
  for (const char* f : {"fit.json", "cpca.exr", "bases.exr"})
    EXPECT_EQ(read_file(d + "/fit-t1/" + f), read_file(d + "/fit-t2/" + f)) << f;
}

// Bad input: exit 2 naming the file (usage: exit 1), nothing written.
TEST(CpcaStream, BadInputIsRefused) {
  const std::string d = sphere_bake("cpca-stream-bad", "latlong:8x16");
  auto refused = [&](const std::vector<std::string>& args, int code, const std::string& names,
                     const std::string& out) {
    test::RunResult r = test::run_tool("pano-fit", args);
    EXPECT_EQ(r.exit_code, code) << r.err;
    EXPECT_NE(r.err.find(names), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out + "/fit.json")) << out << " was written";
  };
  const std::string b = d + "/bake";
  refused({b, "-o", d + "/x1", "--basis", "sh"}, 2, "a bake folder", d + "/x1");
  refused({b, "-o", d + "/x2", "--basis", "cpca", "--cluster-grid", "fibonacci:64"}, 1,
          "--cluster-grid", d + "/x2");
  refused({b, "-o", d + "/x3", "--basis", "cpca", "--cluster-grid", "latlong:0x4"}, 1,
          "--cluster-grid", d + "/x3");
  refused({b, "-o", d + "/x4", "--basis", "cpca", "--oversample", "-1"}, 1, "--oversample",
          d + "/x4");
  // The scene changed since the bake: its hash is not the bake's.
  {
    std::ofstream f(d + "/sphere.gltf", std::ios::app);
    f << "\n";
  }
  refused({b, "-o", d + "/x5", "--basis", "cpca", "--clusters", "4"}, 2, "manifest.json",
          d + "/x5");
  // The scene is gone.
  fs::remove(d + "/sphere.gltf");
  refused({b, "-o", d + "/x6", "--basis", "cpca", "--clusters", "4"}, 2, "not found", d + "/x6");
}
