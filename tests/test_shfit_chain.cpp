// The whole chain pano-scenegen sphere --lambert -> pano-bake -> pano-rebin -> pano-shfit on a
// Lambertian sphere against Funk–Hecke: the tile of a pixel seeing the sphere at normal N with
// albedo a is T(L) = a·max(0, N·L), so C_lm = a·Λ_l·Y_lm(N) with Λ = π, 2π/3, π/4, 0, ...
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "panorelight/core/metadata.hpp"
#include "panorelight/fit/shmap.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/sh.hpp"
#include "testutil.hpp"

using namespace pano;

// Error relative to C00: RMS over the hit pixels (A = 1; misses excluded), the 16
// coefficients and 3 channels of (C_fit − C_FunkHecke), divided by the mean true C00.
// Tolerance 5e-3 (issue 3). Sources of error: the clamped cosine's bands above 12 aliasing on
// latlong:16x32 (Λ_14 ≈ 1e-3), half-float tiles (5e-4 relative), the facet-vs-smooth-normal
// terminator of a 64-segment UV sphere; the value seen is printed.
TEST(ShFitChain, LambertianSphereMatchesFunkHecke) {
  std::string d = test::temp_dir("shfit-chain");
  ASSERT_TRUE(test::exited_ok(test::run_tool("pano-scenegen", {"sphere", "-o", d + "/sphere.gltf",
                                                               "--lambert", "--albedo", "0.8"}),
                              "scenegen"));
  ASSERT_TRUE(test::exited_ok(
      test::run_tool("pano-bake",
                     {d + "/sphere.gltf", "-o", d + "/bake", "--mapping", "equirect", "--size",
                      "96x48", "--grid", "latlong:16x32", "--eye", "0,0,1.8", "-q"}),
      "bake"));
  ASSERT_TRUE(test::exited_ok(test::run_tool("pano-rebin", {d + "/bake", "-o", d + "/tiles", "-q"}),
                              "rebin"));
  ASSERT_TRUE(test::exited_ok(
      test::run_tool("pano-shfit", {d + "/tiles", "-o", d + "/fit", "-k", "16", "-q"}), "shfit"));
  ShMaps s = load_shmaps(d + "/fit");
  ASSERT_EQ(s.k, 16);
  Image pts = read_image(d + "/bake/points.exr");
  Image nrm = read_image(d + "/bake/normals.exr");
  Image alb = read_image(d + "/bake/albedo.exr");
  const int ia = pts.channel_index("A");
  const int in[3] = {nrm.channel_index("N.X"), nrm.channel_index("N.Y"), nrm.channel_index("N.Z")};
  const int ic[3] = {alb.channel_index("R"), alb.channel_index("G"), alb.channel_index("B")};
  ASSERT_GE(ia, 0);
  double lambda[4];
  for (int l = 0; l < 4; ++l) lambda[l] = clamped_cosine_band(l);
  double err2 = 0, c00 = 0;
  size_t hits = 0;
  double y[16];
  for (int py = 0; py < s.height; ++py)
    for (int px = 0; px < s.width; ++px) {
      if (pts.px(px, py)[ia] != 1.0f) continue;
      ++hits;
      glm::dvec3 n(nrm.px(px, py)[in[0]], nrm.px(px, py)[in[1]], nrm.px(px, py)[in[2]]);
      sh_eval(n, 16, y);
      const float* c = s.pixel(size_t(py) * size_t(s.width) + size_t(px));
      for (int l = 0; l < 4; ++l)
        for (int m = -l; m <= l; ++m) {
          int i = sh_index(l, m);
          for (int ch = 0; ch < 3; ++ch) {
            double expect = alb.px(px, py)[ic[ch]] * lambda[l] * y[i];
            err2 += (c[i * 3 + ch] - expect) * (c[i * 3 + ch] - expect);
            if (i == 0) c00 += expect;
          }
        }
    }
  ASSERT_GT(hits, 100u) << "the sphere should fill part of the panorama";
  c00 /= double(hits) * 3;
  double rel = std::sqrt(err2 / (double(hits) * 16 * 3)) / c00;
  std::printf("Funk-Hecke chain: %zu hit pixels, mean C00 %.4f, RMS error / C00 = %.3g\n", hits,
              c00, rel);
  EXPECT_LT(rel, 5e-3);
  json fj = read_json_file(d + "/fit/fit.json");
  EXPECT_NEAR(fj["condition_number"].get<double>(), 1.0, 1e-9);
}
