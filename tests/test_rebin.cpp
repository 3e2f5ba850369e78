// pano-rebin and pano-shfit as subprocesses on synthetic bakes: exact rebinning, streaming
// limits, mismatched artifacts, determinism across thread counts, mosaics, band-limited fits
// through the tools and load_shmaps.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/fit/shmap.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/sh.hpp"
#include "panorelight/tiles/tiles.hpp"
#include "test_rebin_bake.hpp"
#include "testutil.hpp"

using namespace pano;
namespace fs = std::filesystem;

namespace {

void expect_ok(const test::RunResult& r) {
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

}  // namespace

// 40x20 with 16x16 tiles (edge tiles 8 wide and 4 high), 32 lights, values exact in half:
// every sample must come back bit-exact, in the tile store's order.
TEST(Rebin, ExactTileStore) {
  std::string d = test::temp_dir("rebin-exact");
  BakeManifest m =
      test::write_synthetic_bake(d + "/bake", 40, 20, "latlong:4x8", test::exact_half_value);
  expect_ok(test::run_tool("pano-rebin", {d + "/bake", "-o", d + "/tiles", "-q"}));
  TileStoreReader r(d + "/tiles");
  const TileLayout& L = r.layout();
  EXPECT_EQ(L.tile_count(), 6u);
  EXPECT_EQ(r.bake().bake_hash, m.bake_hash);
  std::vector<float> rgb;
  for (size_t t = 0; t < L.tile_count(); ++t) {
    r.read_tile(t, rgb);
    int x0, y0, w, h;
    L.tile_rect(t, x0, y0, w, h);
    size_t q = 0;
    for (int y = y0; y < y0 + h; ++y)
      for (int x = x0; x < x0 + w; ++x)
        for (size_t j = 0; j < 32; ++j)
          for (int c = 0; c < 3; ++c)
            ASSERT_EQ(rgb[q++], test::exact_half_value(x, y, j, c)) << x << "," << y << " " << j;
  }
  json tj = read_json_file(d + "/tiles/tiles.json");
  EXPECT_EQ(tj["grid"]["spec"], "latlong:4x8");
  EXPECT_EQ(tj["bake_hash"], m.bake_hash);
  EXPECT_EQ(tj["params"]["tile"], "16x16");
}

TEST(Rebin, MemoryCapRefusedUpFront) {
  std::string d = test::temp_dir("rebin-mem");
  test::write_synthetic_bake(d + "/bake", 16, 8, "latlong:2x4", test::exact_half_value);
  auto r = test::run_tool("pano-rebin", {d + "/bake", "-o", d + "/tiles", "--max-memory", "1M"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("--max-memory"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d + "/tiles/tiles.json"));
  EXPECT_FALSE(fs::exists(d + "/tiles/tiles.bin"));
  r = test::run_tool("pano-rebin", {d + "/bake", "-o", d + "/tiles", "--max-memory", "lots"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  // The old name --memory is a hidden, deprecated alias: still the same cap, with a warning.
  r = test::run_tool("pano-rebin", {d + "/bake", "-o", d + "/tiles", "--memory", "1M"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("pano-rebin: warning: --memory is deprecated: use --max-memory"),
            std::string::npos)
      << r.err;
  r = test::run_tool("pano-rebin", {"--help"});
  EXPECT_NE(r.out.find("--max-memory"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("--memory"), std::string::npos) << r.out;
  r = test::run_tool("pano-rebin", {d + "/bake", "-o", d + "/tiles", "--tile", "0x16"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
}

TEST(Rebin, RefFromAnotherBakeRefused) {
  std::string d = test::temp_dir("rebin-hash");
  test::write_synthetic_bake(d + "/bake", 16, 8, "latlong:2x4", test::exact_half_value);
  test::write_synthetic_bake(d + "/other", 16, 8, "latlong:2x4", test::exact_half_value, "other");
  fs::copy_file(d + "/other/ref/0005.exr", d + "/bake/ref/0005.exr",
                fs::copy_options::overwrite_existing);
  auto r = test::run_tool("pano-rebin", {d + "/bake", "-o", d + "/tiles"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("0005.exr"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bake_hash"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d + "/tiles/tiles.json"));
  // Wrong size.
  Image small(8, 8, {"R", "G", "B"});
  small.meta["bake_hash"] = read_json_file(d + "/bake/manifest.json")["bake_hash"];
  write_image(d + "/bake/ref/0005.exr", small);
  r = test::run_tool("pano-rebin", {d + "/bake", "-o", d + "/tiles"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("0005.exr"), std::string::npos) << r.err;
  // A header declaring more pixels than the file holds (the fuzz case): refused from the
  // header, before OpenEXR opens it.
  fs::copy_file(test::data_path("bad/exr_declared_size_beyond_file.exr"), d + "/bake/ref/0005.exr",
                fs::copy_options::overwrite_existing);
  r = test::run_tool("pano-rebin", {d + "/bake", "-o", d + "/tiles"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("0005.exr: declares 3801104x8 pixels"), std::string::npos) << r.err;
  // Missing.
  fs::remove(d + "/bake/ref/0005.exr");
  r = test::run_tool("pano-rebin", {d + "/bake", "-o", d + "/tiles"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("0005.exr"), std::string::npos) << r.err;
}

// tiles.bin from another bake than tiles.json: pano-shfit refuses with exit 2.
TEST(Rebin, MismatchedTileStoreRefusedByFit) {
  std::string d = test::temp_dir("rebin-mm");
  test::write_synthetic_bake(d + "/a", 16, 8, "latlong:4x8", test::exact_half_value, "a");
  test::write_synthetic_bake(d + "/b", 16, 8, "latlong:4x8", test::exact_half_value, "b");
  expect_ok(test::run_tool("pano-rebin", {d + "/a", "-o", d + "/ta", "-q"}));
  expect_ok(test::run_tool("pano-rebin", {d + "/b", "-o", d + "/tb", "-q"}));
  fs::copy_file(d + "/tb/tiles.bin", d + "/ta/tiles.bin", fs::copy_options::overwrite_existing);
  auto r = test::run_tool("pano-shfit", {d + "/ta", "-o", d + "/fit", "-k", "9"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("tiles.bin"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d + "/fit/fit.json"));
  for (const char* k : {"15", "0", "81", "x"}) {
    r = test::run_tool("pano-shfit", {d + "/tb", "-o", d + "/fit", "-k", k});
    EXPECT_EQ(r.exit_code, 1) << k << ": " << r.err;
  }
  r = test::run_tool("pano-shfit", {d + "/tb", "-o", d + "/fit", "-k", "15"});
  EXPECT_NE(r.err.find("k must be a square 1..64"), std::string::npos) << r.err;
  r = test::run_tool("pano-shfit", {d + "/tb", "-o", d + "/fit", "--method", "ridge:-2"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
}

// Same bytes at --threads 1 and 2: tiles.bin, tiles.json, shmaps.exr, fit.json.
TEST(Rebin, DeterministicAcrossThreads) {
  std::string d = test::temp_dir("rebin-det");
  test::write_synthetic_bake(d + "/bake", 40, 20, "latlong:4x8", [](int x, int y, size_t j, int c) {
    return 0.3f + 0.01f * float((x * 3 + y * 7 + int(j) * 11 + c) % 97);
  });
  for (const char* t : {"1", "2"}) {
    expect_ok(test::run_tool(
        "pano-rebin", {d + "/bake", "-o", d + "/t" + t, "--threads", t, "--tile", "8x4", "-q"}));
  }
  EXPECT_TRUE(read_file(d + "/t1/tiles.bin") == read_file(d + "/t2/tiles.bin"));
  EXPECT_EQ(read_file(d + "/t1/tiles.json"), read_file(d + "/t2/tiles.json"));
  for (const char* t : {"1", "2"})
    expect_ok(test::run_tool("pano-shfit", {d + "/t1", "-o", d + "/f" + std::string(t), "-k", "16",
                                            "--threads", t, "-q"}));
  EXPECT_TRUE(read_file(d + "/f1/shmaps.exr") == read_file(d + "/f2/shmaps.exr"));
  EXPECT_EQ(read_file(d + "/f1/fit.json"), read_file(d + "/f2/fit.json"));
}

TEST(Rebin, Mosaic) {
  std::string d = test::temp_dir("rebin-mosaic");
  test::write_synthetic_bake(d + "/bake", 16, 8, "latlong:4x8", test::exact_half_value);
  expect_ok(test::run_tool("pano-rebin", {d + "/bake", "-o", d + "/tiles", "-q"}));
  for (const std::string& src : std::vector<std::string>{d + "/tiles", d + "/bake"}) {
    std::string out = d + "/m.exr";
    expect_ok(test::run_tool("pano-rebin", {src, "--mosaic", "5,3", "-o", out, "-q"}));
    Image img = read_image(out);
    ASSERT_EQ(img.width, 8);   // n_phi columns
    ASSERT_EQ(img.height, 4);  // n_theta rows
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 8; ++i)
        for (int c = 0; c < 3; ++c)
          EXPECT_EQ(img.px(i, j)[c], test::exact_half_value(5, 3, size_t(j * 8 + i), c));
    fs::remove(out);
  }
  expect_ok(
      test::run_tool("pano-rebin", {d + "/tiles", "--mosaic", "1,2", "-o", d + "/mdir", "-q"}));
  EXPECT_TRUE(fs::exists(d + "/mdir/mosaic_1_2.exr"));
  auto r = test::run_tool("pano-rebin", {d + "/tiles", "--mosaic", "16,0", "-o", d + "/x.exr"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = test::run_tool("pano-rebin", {d + "/tiles", "--mosaic", "3", "-o", d + "/x.exr"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
}

// A band-limited bake T_p(L) = Σ_i c_i(p) Y_i(L) (k = 9) through pano-rebin, pano-shfit and
// load_shmaps: the coefficients come back to within the half rounding of the tiles.
// Tolerance 4e-3 absolute: half rounding is 2^-11 relative on |T| <= 1.5 (7e-4), summed with
// Σ_j |P_ij| ≈ 4π·max|Y_i| ≈ 8 in the worst case (6e-3), and random-signed so ~sqrt(N) smaller
// in practice (worst seen 2.6e-4). emissive.exr and points.exr are copied; cond = 1.
TEST(Rebin, BandLimitedFitThroughTools) {
  std::string d = test::temp_dir("rebin-fit");
  const int W = 24, H = 12, k = 9;
  auto coeff = [](int x, int y, int i, int c) {
    if (i == 0) return 2.0 + 0.05 * c;
    return 0.15 * std::sin(0.7 * x + 1.3 * y + 2.1 * i + 0.5 * c);
  };
  LightGrid g = make_grid("latlong:6x12");
  std::vector<double> ys(g.size() * k);
  for (size_t j = 0; j < g.size(); ++j) sh_eval(g.dirs[j], k, &ys[j * k]);
  BakeManifest m = test::write_synthetic_bake(d + "/bake", W, H, "latlong:6x12",
                                              [&](int x, int y, size_t j, int c) {
                                                double v = 0;
                                                for (int i = 0; i < k; ++i)
                                                  v += coeff(x, y, i, c) * ys[j * k + size_t(i)];
                                                return float(v);
                                              });
  expect_ok(test::run_tool("pano-rebin", {d + "/bake", "-o", d + "/tiles", "-q"}));
  auto r = test::run_tool("pano-shfit", {d + "/tiles", "-o", d + "/fit", "-k", "9"});
  expect_ok(r);
  ShMaps s = load_shmaps(d + "/fit");
  ASSERT_EQ(s.k, 9);
  ASSERT_EQ(s.width, W);
  EXPECT_EQ(s.bake_hash, m.bake_hash);
  EXPECT_EQ(s.source, "fit");
  double worst = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (int i = 0; i < k; ++i)
        for (int c = 0; c < 3; ++c)
          worst =
              std::max(worst, std::abs(s.pixel(size_t(y) * W + x)[i * 3 + c] - coeff(x, y, i, c)));
  std::printf("band-limited fit through the tools: worst |dC| = %.3g\n", worst);
  EXPECT_LT(worst, 4e-3);
  Image em = read_image(d + "/bake/emissive.exr");
  for (size_t q = 0; q < em.data.size(); ++q) ASSERT_EQ(s.emissive[q], em.data[q]);
  EXPECT_TRUE(read_file(d + "/fit/points.exr") == read_file(d + "/bake/points.exr"));
  json fj = read_json_file(d + "/fit/fit.json");
  EXPECT_EQ(fj["method"], "lsq");
  EXPECT_NEAR(fj["condition_number"].get<double>(), 1.0, 1e-9);
  EXPECT_LT(fj["residual_rms_relative"].get<double>(), 1e-3);  // half rounding only
  EXPECT_EQ(fj["coefficient_rms"].size(), 9u);
  EXPECT_EQ(fj["bake_hash"], m.bake_hash);
  EXPECT_TRUE(fj["loo_rms"].is_number());
}

// Readers refuse SH maps with the wrong channel set, a k that disagrees, another bake.
TEST(Rebin, LoadShmapsRefusesMismatches) {
  std::string d = test::temp_dir("rebin-load");
  test::write_synthetic_bake(d + "/bake", 16, 8, "latlong:4x8", test::exact_half_value);
  expect_ok(test::run_tool("pano-rebin", {d + "/bake", "-o", d + "/tiles", "-q"}));
  expect_ok(test::run_tool("pano-shfit", {d + "/tiles", "-o", d + "/fit", "-k", "4", "-q"}));
  EXPECT_NO_THROW(load_shmaps(d + "/fit"));
  auto expect_bad = [&](const char* what) {
    try {
      load_shmaps(d + "/fit");
      ADD_FAILURE() << what << " accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), Exit::BadInput) << what << ": " << e.what();
    }
  };
  json fj = read_json_file(d + "/fit/fit.json");
  json bad = fj;
  bad["k"] = 9;
  write_json_file(d + "/fit/fit.json", bad);
  expect_bad("k = 9 against 4 maps");
  bad = fj;
  bad["bake_hash"] = "ffffffffffffffff";
  write_json_file(d + "/fit/fit.json", bad);
  expect_bad("fit.json of another bake");
  write_json_file(d + "/fit/fit.json", fj);
  Image img = read_image(d + "/fit/shmaps.exr");
  img.channels[5] = "c01.A";
  write_image(d + "/fit/shmaps.exr", img, WriteOptions{PixelType::Float});
  expect_bad("wrong channel set");
}

// A hemisphere grid: pano-shfit warns and defaults to ridge:kDefaultHemiLambda.
TEST(Rebin, HemisphereDefaultsToRidge) {
  std::string d = test::temp_dir("rebin-hemi");
  test::write_synthetic_bake(d + "/bake", 8, 4, "hemi-latlong:8x32", test::exact_half_value);
  expect_ok(test::run_tool("pano-rebin", {d + "/bake", "-o", d + "/tiles", "-q"}));
  auto r = test::run_tool("pano-shfit", {d + "/tiles", "-o", d + "/fit", "-k", "16"});
  expect_ok(r);
  EXPECT_NE(r.err.find("ill-conditioned"), std::string::npos) << r.err;
  json fj = read_json_file(d + "/fit/fit.json");
  EXPECT_EQ(fj["method"], "ridge");
  EXPECT_EQ(fj["lambda"].get<double>(), 0.01);
  EXPECT_TRUE(fj["ill_conditioned"].get<bool>());
  EXPECT_GT(fj["condition_number"].get<double>(), 1e3);
  r = test::run_tool("pano-shfit",
                     {d + "/tiles", "-o", d + "/fitq", "-k", "16", "--method", "quadrature"});
  expect_ok(r);
  EXPECT_NE(r.err.find("hemisphere"), std::string::npos) << r.err;
}
