// A day of sun end to end (math/sun_path.hpp, report/wrong_side.hpp, report_day.cpp):
//   - the wrong-side classifier on synthetic frames: 0 for the truth itself and for a frame
//     whose indirect light is off by 20 %, the shifted columns' share for a frame whose shadow
//     is shifted (so a shifted shadow fails the 0.5 % goal), one-level grounds (all lit, all
//     shadowed) classed by the stated rule;
//   - a sphere over a plane baked (one bounce) under a sun and a sun path of 25 frames, fitted with
//   the
//     traced basis and packed u8: pano-relight writes the frames in order with their names and
//     times, and pano-report's day of sun (report.json) has every frame ≥ 36 dB sRGB PSNR and
//     at most 0.5 % of the ground's pixels on the wrong side, a strip and an animation.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "panorelight/core/metadata.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/lights.hpp"
#include "panorelight/report/wrong_side.hpp"
#include "testutil.hpp"

using namespace pano;
using pano::test::tool_ok;
namespace fs = std::filesystem;

namespace {

// A W x H flat ground (normal +Y, height 0, albedo 0.5 grey) and a frame of it under a sun at
// elevation 30° (N·L = 0.5, D = 0.25): lit where x ≥ edge, level q = 1 + ind there, ind in shadow.
struct Flat {
  int W = 100, H = 50;
  Image points{W, H, {"P.X", "P.Y", "P.Z", "A"}}, normals{W, H, {"N.X", "N.Y", "N.Z"}},
      albedo{W, H, {"R", "G", "B"}};
  Light sun;
  Flat() {
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        float* p = points.px(x, y);
        p[0] = float(x), p[1] = 0, p[2] = float(y), p[3] = 1;
        normals.px(x, y)[1] = 1;
        for (int c = 0; c < 3; ++c) albedo.px(x, y)[c] = 0.5f;
      }
    sun.direction = glm::dvec3(std::cos(M_PI / 6), std::sin(M_PI / 6), 0);
  }
  Image frame(int edge, double ind) const {
    Image im(W, H, {"R", "G", "B"});
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x)
        for (int c = 0; c < 3; ++c) im.px(x, y)[c] = float(0.25 * ((x >= edge ? 1 : 0) + ind));
    return im;
  }
};

}  // namespace

TEST(WrongSide, CountsPixelsAcrossTheShadowEdge) {
  const Flat f;
  const GroundPixels g = ground_pixels(f.points, f.normals, f.albedo, "flat");
  ASSERT_EQ(g.index.size(), size_t(f.W * f.H));
  const Image truth = f.frame(40, 0.3);
  WrongSide w = wrong_side(truth, truth, g, f.sun);
  EXPECT_TRUE(w.two_levels);
  EXPECT_NEAR(w.shadowed_level, 0.3, 1e-5);
  EXPECT_NEAR(w.lit_level, 1.3, 1e-5);
  EXPECT_EQ(w.wrong, 0u);
  EXPECT_EQ(w.truth_lit, size_t(60 * f.H));
  // Indirect light 20 % off: still on the right side everywhere.
  EXPECT_EQ(wrong_side(truth, f.frame(40, 0.36), g, f.sun).wrong, 0u);
  // The shadow shifted by one column: 1 % of the ground, over the 0.5 % goal.
  w = wrong_side(truth, f.frame(41, 0.3), g, f.sun);
  EXPECT_NEAR(w.fraction, 0.01, 1e-12);
  EXPECT_GT(w.fraction, 0.005);
  EXPECT_NEAR(wrong_side(truth, f.frame(37, 0.3), g, f.sun).fraction, 0.03, 1e-12);
  // All lit (level 1.3) and all shadowed (level 0.3): one level each, classed by the median.
  w = wrong_side(f.frame(0, 0.3), f.frame(0, 0.3), g, f.sun);
  EXPECT_FALSE(w.two_levels);
  EXPECT_EQ(w.truth_lit, g.index.size());
  EXPECT_NEAR(wrong_side(f.frame(0, 0.3), f.frame(f.W, 0.3), g, f.sun).fraction, 1.0, 1e-12);
  w = wrong_side(f.frame(f.W, 0.3), f.frame(f.W, 0.3), g, f.sun);
  EXPECT_EQ(w.truth_lit, 0u);
  // The sun below the ground's plane: nothing to classify.
  Light under = f.sun;
  under.direction.y = -0.5;
  EXPECT_TRUE(std::isnan(wrong_side(truth, truth, g, under).fraction));
  // A table top above the ground is not ground.
  Flat t;
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 10; ++x) t.points.px(x, y)[1] = 0.8f;
  EXPECT_EQ(ground_pixels(t.points, t.normals, t.albedo).index.size(), size_t(t.W * t.H - 100));
}

TEST(SunDay, TracedModelMeetsTheDayGoalsOnASpherePlane) {
  const std::string dir = test::temp_dir("sun-day");
  {
    std::ofstream f(dir + "/lights.json");
    // A plain sun first: the report's directional means (and so its recommendation) leave a
    // sun path's frames out.
    f << R"({"lights": [{"type": "directional", "direction": [0.3, 0.8, 0.5]},
      {"type": "sun-path", "name": "day", "latitude": 35.01,
      "longitude": 135.77, "utc_offset": 9, "date": "2026-06-21", "hours": [6, 18, 0.5],
      "min_elevation": 10, "color": "preetham"}]})";
  }
  ASSERT_TRUE(tool_ok("pano-scenegen", {"sphere-plane", "-o", dir + "/scene.gltf", "--plane-size",
                                        "8", "--center", "0,1.2,0", "--albedo", "0.8,0.7,0.6"}));
  const std::string out = dir + "/out";
  ASSERT_TRUE(
      tool_ok("pano-bake", {dir + "/scene.gltf", "-o", out + "/bake", "--mapping", "equirect",
                            "--size", "256x128", "--grid", "latlong:8x16", "--eye", "0,3.2,2.5",
                            "--lights", dir + "/lights.json", "--bounces", "1", "--no-ref", "-q"}));
  ASSERT_TRUE(tool_ok("pano-fit", {out + "/bake", "-o", out + "/fit", "--basis", "traced", "-q"}));
  ASSERT_TRUE(tool_ok("pano-pack", {out + "/fit", "-o", out + "/pack", "--format", "u8", "-q"}));

  // pano-relight: the frames in order, with their names and local times.
  ASSERT_TRUE(tool_ok("pano-relight", {out + "/pack", "-o", out + "/relight", "--compare",
                                       out + "/bake/heldout", "--preview", "-q"}));
  const json rj = read_json_file(out + "/relight/relight.json");
  const json& outs = rj["outputs"];
  ASSERT_EQ(outs.size(), 26u);  // 06:00 .. 18:00 every 30 minutes, all above 10° in June
  EXPECT_FALSE(outs[0]["relight"].contains("time"));
  for (size_t i = 1; i < outs.size(); ++i) {
    const int minutes = 360 + 30 * int(i - 1);
    const std::string clock = fmt::format("{:02}:{:02}", minutes / 60, minutes % 60);
    EXPECT_EQ(outs[i]["relight"]["name"], "day-" + clock) << outs[i].dump();
    EXPECT_EQ(outs[i]["relight"]["time"], "2026-06-21T" + clock + ":00+09:00");
    EXPECT_TRUE(fs::exists(out + "/relight/" + fmt::format("{:04d}.png", i)));
  }

  ASSERT_TRUE(tool_ok("pano-report", {out, "-o", out + "/report", "--lights", dir + "/lights.json",
                                      "--fps-seconds", "0.01", "-q"}));
  const json rep = read_json_file(out + "/report/report.json");
  const json& days = rep["scenes"][0]["day_of_sun"];
  ASSERT_TRUE(days.is_array()) << rep["scenes"][0].dump().substr(0, 2000);
  ASSERT_EQ(days.size(), 1u);
  const json& day = days[0];
  EXPECT_EQ(day["frames"].size(), 25u);
  const std::string rec = day["recommended"].get<std::string>();
  double worst_db = 1e9, worst_wrong = 0;
  for (const json& f : day["frames"]) {
    const json& m = f["models"][rec];
    const double db = m["srgb_psnr_db"].is_number() ? m["srgb_psnr_db"].get<double>() : INFINITY;
    const double w = m["wrong_side_fraction"].get<double>();
    EXPECT_GE(db, 36.0) << f["name"];
    EXPECT_LE(w, 0.005) << f["name"];
    worst_db = std::min(worst_db, db), worst_wrong = std::max(worst_wrong, w);
    EXPECT_TRUE(fs::exists(out + "/report/" + f["truth_png"].get<std::string>()));
    // The sphere's shadow falls on the ground the eye sees at every frame.
    EXPECT_GT(f["truth_shadowed_pixels"].get<double>(), 50.0) << f["name"];
    EXPECT_GT(f["truth_lit_pixels"].get<double>(), 5000.0) << f["name"];
  }
  std::printf(
      "sun day on a sphere-plane (%s): 25 frames, sRGB PSNR min %.2f dB, wrong side max "
      "%.4f %%\n",
      rec.c_str(), worst_db, 100 * worst_wrong);
  EXPECT_TRUE(day["meets_goal"].get<bool>());
  ASSERT_TRUE(day["animation"].is_string()) << day.dump().substr(0, 500);
  EXPECT_GT(fs::file_size(out + "/report/" + day["animation"].get<std::string>()), 1000u);
  // The day's frames are not repeated in the stability section's per-case images.
  EXPECT_TRUE(fs::exists(out + "/report/img/s0-light00-truth.png"));
  EXPECT_FALSE(fs::exists(out + "/report/img/s0-light01-truth.png"));
}
