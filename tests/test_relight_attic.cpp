// The attic's held-out accuracy through the whole pipeline (pano-bake → pano-rebin →
// pano-shfit → pano-relight --compare) on a reduced 256x64 cylindrical bake with the
// latlong:16x32 grid, at k = 9, 16, 25. The figures are printed and recorded as test
// properties; the assertions are measured thresholds with margin (see each).
//
// Measured (2026-12-13, this tree): relative RMSE of the directional held-out lights
// k=9: 0.869 0.864, k=16: 0.818 0.839, k=25: 0.762 0.803; the fit's own leave-one-out
// relative RMS over the grid is 0.942, 0.929, 0.921. The attic is lit through openings, so
// hard shadows dominate and low-order SH cannot reach far below that: the error level k can
// reach is the fit's LOO estimate, and a relight must not be worse than it. The point light
// (never seen by the tiles; relit with per-pixel directions) measured 0.959, 0.961, 0.968:
// its relit mean is ~1/30 of the truth's, because the tiles' transfer T_p(L) holds the
// visibility of *distant* lights (blocked by the attic's roof and walls) while the point
// light sits inside the room — DESIGN.md's "point lights near surfaces or behind
// occluders" failure case, reported here rather than hidden.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include "panorelight/core/metadata.hpp"
#include "testutil.hpp"

using namespace pano;
using pano::test::run_tool;

TEST(RelightAttic, HeldOutAccuracyAtK9K16K25) {
  std::string dir = test::temp_dir("relight-attic");
  {
    std::ofstream f(dir + "/lights.json");
    f << R"({"lights": [
 {"type": "directional", "direction": [0.31, 0.83, -0.46], "color": [1, 1, 1], "intensity": 1},
 {"type": "directional", "direction": [-0.52, 0.61, 0.6], "color": [1, 0.9, 0.8]},
 {"type": "point", "position": [0.4, 2.2, -1.5], "intensity": 4, "falloff": "inverse-square"}
]})";
  }
  auto r = run_tool("pano-bake", {std::string(PANO_SOURCE_DIR) + "/scenes/attic/attic.gltf", "-o",
                                  dir + "/bake", "--size", "256x64", "--grid", "latlong:16x32",
                                  "--lights", dir + "/lights.json", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_tool("pano-rebin", {dir + "/bake", "-o", dir + "/tiles", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::map<int, std::vector<double>> rel;
  for (int k : {9, 16, 25}) {
    std::string fit = dir + "/fit" + std::to_string(k), out = dir + "/relight" + std::to_string(k);
    r = run_tool("pano-shfit", {dir + "/tiles", "-o", fit, "-k", std::to_string(k), "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // Point lights by the seed's model here (the tile at L = S − P); the near-field model's
    // figures follow the loop.
    r = run_tool("pano-relight", {fit, "--compare", dir + "/bake/heldout", "-o", out,
                                  "--point-model", "seed", "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    json f = read_json_file(fit + "/fit.json");
    json c = read_json_file(out + "/compare.json");
    ASSERT_EQ(c["lights"].size(), 3u);
    const double loo = f["loo_rms_relative"].get<double>();
    for (const json& l : c["lights"]) {
      int i = l["index"].get<int>();
      double rr = l["rel_rmse"].get<double>();
      rel[k].push_back(rr);
      std::printf(
          "attic k=%2d light %d: rmse %.4g rel %.4f psnr %.2f dB (peak %.3g) "
          "sRGB %.2f dB ssim %.4f min %.4g negative %d/%d (fit LOO rel %.3f)\n",
          k, i, l["rmse"].get<double>(), rr, l["psnr_linear"].get<double>(),
          l["psnr_linear_peak"].get<double>(), l["psnr_srgb"].get<double>(),
          l["ssim"].get<double>(), l["min_value"].get<double>(), l["negative_pixels"].get<int>(),
          l["pixels"].get<int>(), loo);
      RecordProperty("k" + std::to_string(k) + "_light" + std::to_string(i) + "_rel_rmse",
                     std::to_string(rr));
      if (i < 2) {
        // Directional: no worse than the fit's own off-grid (LOO) estimate.
        EXPECT_LE(rr, loo) << "k " << k << " light " << i;
        EXPECT_GT(l["ssim"].get<double>(), 0.4);  // measured 0.50 .. 0.64
      } else {
        // Point light near the attic's surfaces (the known limit: a grid of directional lights
        // cannot hold its per-pixel direction and falloff), yet better than a black image
        // (rel 1.0): measured 0.959 (k 9), 0.961 (k 16), 0.968 (k 25).
        EXPECT_LT(rr, 0.98) << "k " << k;
      }
      // Truncated SH rings below zero at hard shadow edges: reported, not hidden.
      EXPECT_LT(l["min_value"].get<double>(), 0.0);
      EXPECT_TRUE(std::filesystem::exists(out + "/" + l["error_map"].get<std::string>()));
    }
  }
  // More bands fit the directional held-out lights better (measured 0.869 → 0.762 and
  // 0.864 → 0.803 from k = 9 to 25).
  for (int i = 0; i < 2; ++i) EXPECT_LT(rel[25][i], rel[9][i]) << "light " << i;

  // The near-field model (pano-relight's default with the fit's pointlight.bin): the same
  // point light, direct light only in this bake, relit from the pixel's own BRDF and the
  // panorama-surface shadow map. Measured rel. RMSE 0.312 (sRGB 21.0 dB) at this 256x64,
  // direct-only bake (no cache: only surfaces the eye sees cast shadows, pixels 4x coarser than
  // the seed's); the bound keeps a margin and is far below the seed's 0.96.
  const std::string out = dir + "/relight-nearfield";
  r = run_tool("pano-relight",
               {dir + "/fit16", "--compare", dir + "/bake/heldout", "-o", out, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json c = read_json_file(out + "/compare.json");
  const json rj = read_json_file(out + "/relight.json");
  EXPECT_EQ(rj["params"]["point_model"]["model"], "nearfield");
  const json& pl = c["lights"][2];
  std::printf("attic near-field point light: rel %.4f sRGB %.2f dB min %.4g\n",
              pl["rel_rmse"].get<double>(), pl["psnr_srgb"].get<double>(),
              pl["min_value"].get<double>());
  EXPECT_LT(pl["rel_rmse"].get<double>(), 0.4);
  EXPECT_GE(pl["min_value"].get<double>(), 0.0);  // a BRDF sum: no negative lobes
  // The directional lights are the same as the SH fit's (the model only changes point lights).
  for (int i = 0; i < 2; ++i)
    EXPECT_DOUBLE_EQ(c["lights"][i]["rel_rmse"].get<double>(), rel[16][size_t(i)]);
}
