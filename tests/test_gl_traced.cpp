// pano-glview on a traced model (gl/traced_gl.hpp: direct light with shadow maps of the occluder
// proxy) verified against pano-relight's Embree shadow rays (gl/verify.hpp traced_frame_check):
// the exact sun passes, the same sun turned by 0.5° fails — its shadow moves over more pixels
// than the shadow-map edge allowance (kTracedEdgeFraction of the frame) lets disagree; point
// and spot lights (the cube map, the near-field bounces without their direct term) agree.
//
// The scene: a black Lambertian sphere (radius 1, centre 0,2,0) over a white-ish Lambertian plane
// (pano-scenegen sphere-plane), the eye at 0,0.5,5 inside the shadow of a low sun (elevation
// 12°, from −Z). Turning the sun by 0.5° about +Y leaves the plane's N·L, and so every lit
// plane pixel's value, unchanged, and the sphere is black: only the shadow differs. Measured
// here (256x128): the exact sun 42 of 32768 pixels over the tolerance (0.13%), the turned one
// 415 (1.27%), the allowance 197 (0.6%).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "panorelight/gl/verify.hpp"
#include "testutil.hpp"

namespace fs = std::filesystem;

namespace {

// A lights file with one white sun at elevation `el`, azimuth `az` (degrees; az 0 = +Z, 90 = +X).
void write_sun(const std::string& path, double el, double az) {
  const double e = el * std::numbers::pi / 180, a = az * std::numbers::pi / 180;
  nlohmann::json j = {
      {"lights",
       {{{"type", "directional"},
         {"direction", {std::cos(e) * std::sin(a), std::sin(e), std::cos(e) * std::cos(a)}},
         {"color", {1, 1, 1}},
         {"intensity", 1}}}}};
  std::ofstream(path) << j.dump();
}

// The verify object of pano-glview's first output line.
nlohmann::json first_verify(const std::string& out) {
  std::istringstream in(out);
  std::string line;
  std::getline(in, line);
  return nlohmann::json::parse(line).at("verify");
}

}  // namespace

TEST(GlTraced, ExactSunPassesAndTheSunTurnedHalfADegreeFails) {
  const std::string d = pano::test::temp_dir("gl-traced-turn");
  ASSERT_TRUE(
      pano::test::tool_ok("pano-scenegen", {"-q", "sphere-plane", "-o", d + "/scene.gltf",
                                            "--albedo", "0", "--lambert", "--plane-lambert"}));
  ASSERT_TRUE(pano::test::tool_ok(
      "pano-bake", {d + "/scene.gltf", "-o", d + "/bake", "--mapping", "equirect", "--size",
                    "256x128", "--grid", "latlong:4x8", "--eye", "0,0.5,5", "--no-ref", "-q"}));
  ASSERT_TRUE(
      pano::test::tool_ok("pano-fit", {d + "/bake", "-o", d + "/fit", "--basis", "traced", "-q"}));
  write_sun(d + "/exact.json", 12, 180);
  write_sun(d + "/turned.json", 12, 180.5);
  ASSERT_TRUE(pano::test::tool_ok(
      "pano-relight", {d + "/fit", "-o", d + "/ref", "--lights", d + "/exact.json", "-q"}));
  const size_t pixels = 256 * 128;
  const size_t allowed = size_t(std::ceil(pano::gl::kTracedEdgeFraction * double(pixels)));

  auto r = pano::test::run_tool(
      "pano-glview", {d + "/fit", "--lights", d + "/exact.json", "--verify", d + "/ref"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json v = first_verify(r.out);
  EXPECT_TRUE(v.at("ok").get<bool>());
  EXPECT_EQ(v.at("pixels_allowed").get<size_t>(), allowed);
  EXPECT_EQ(v.at("edge_fraction").get<double>(), pano::gl::kTracedEdgeFraction);
  // Well inside the allowance (measured 42 of 197): shadow maps that agree with the rays.
  EXPECT_LE(v.at("pixels_over").get<size_t>(), allowed / 2) << v.dump();

  r = pano::test::run_tool("pano-glview",
                           {d + "/fit", "--lights", d + "/turned.json", "--verify", d + "/ref"});
  EXPECT_EQ(r.exit_code, 4) << r.err;
  EXPECT_NE(r.err.find("shadow-map edges"), std::string::npos) << r.err;
  v = first_verify(r.out);
  EXPECT_FALSE(v.at("ok").get<bool>());
  // The moved shadow, well past the allowance (measured 415 of 197).
  EXPECT_GE(v.at("pixels_over").get<size_t>(), allowed * 3 / 2) << v.dump();
}

// Point and spot lights of a traced model with bounces: the near-field model's bounces with its
// direct term off (NearFieldPass::draw(..., direct = false), as pano-relight's
// PointLightRelighter::add(..., direct = false)) plus the traced direct light from the cube
// map. A direct term counted twice, or missing, fails every lit pixel. Measured: 0 pixels over
// the per-pixel bound (1e-3 of the peak), max error 6e-7.
TEST(GlTraced, PointAndSpotLightsAgreeWithPanoRelight) {
  const std::string d = pano::test::temp_dir("gl-traced-point");
  ASSERT_TRUE(
      pano::test::tool_ok("pano-scenegen", {"-q", "sphere-plane", "-o", d + "/scene.gltf"}));
  ASSERT_TRUE(pano::test::tool_ok(
      "pano-bake",
      {d + "/scene.gltf", "-o", d + "/bake", "--mapping", "equirect", "--size", "256x128", "--grid",
       "latlong:4x8", "--eye", "0,0.5,5", "--bounces", "1", "--no-ref", "-q"}));
  ASSERT_TRUE(
      pano::test::tool_ok("pano-fit", {d + "/bake", "-o", d + "/fit", "--basis", "traced", "-q"}));
  std::ofstream(d + "/lights.json") << R"({"lights": [
    {"type": "point", "position": [0.5, 4.5, 0.5], "color": [1, 1, 1], "intensity": 10},
    {"type": "spot", "position": [0.0, 5.0, 1.0], "spot_direction": [0.0, -1.0, -0.2],
     "inner_cone_angle": 0.3, "outer_cone_angle": 0.7, "color": [1, 1, 1], "intensity": 20}]})";
  ASSERT_TRUE(pano::test::tool_ok(
      "pano-relight", {d + "/fit", "-o", d + "/ref", "--lights", d + "/lights.json", "-q"}));
  const auto r = pano::test::run_tool(
      "pano-glview", {d + "/fit", "--lights", d + "/lights.json", "--verify", d + "/ref"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream in(r.out);
  std::string line;
  int frames = 0;
  while (std::getline(in, line)) {
    const nlohmann::json v = nlohmann::json::parse(line).at("verify");
    EXPECT_TRUE(v.at("ok").get<bool>()) << line;
    EXPECT_LE(v.at("pixels_over").get<size_t>(), 20u) << line;
    ++frames;
  }
  EXPECT_EQ(frames, 2);
}
