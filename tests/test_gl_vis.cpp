// pano-glview and the vis basis (gl/vis_gl.hpp): its GL frames — directional, point (the
// near-field model and the seed's model, whose per-pixel taps run in GLSL), environment — agree
// with pano-relight's images of the same fit or pack within verify.hpp's tolerances; a
// perturbed reference fails (exit 4); a point grid's point lights are refused by name (a GL test
// file: built only with the GL relighter, as pano-glview is).
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "panorelight/io/image.hpp"
#include "testutil.hpp"

using namespace pano;
constexpr auto ok = pano::test::tool_ok;

namespace {

// The attic (glossy, metallic, emissive and alpha-masked materials) at 128x64 with one bounce,
// baked on `grid` and fitted as vis into d/fit; returns d.
std::string vis_attic(const std::string& name, const std::string& grid, int bounces) {
  const std::string d = test::temp_dir(name);
  EXPECT_TRUE(ok("pano-scenegen", {"-q", "attic", "-o", d + "/attic.gltf"}));
  EXPECT_TRUE(ok("pano-bake", {d + "/attic.gltf", "-o", d + "/bake", "--size", "128x64", "--grid",
                               grid, "--bounces", std::to_string(bounces), "--no-ref", "-q"}));
  EXPECT_TRUE(ok("pano-fit", {d + "/bake", "-o", d + "/fit", "--basis", "vis", "-q"}));
  std::ofstream f(d + "/lights.json");
  f << R"({"lights": [
    {"type": "directional", "direction": [0.3, 0.8, 0.5], "color": [1, 0.9, 0.8], "intensity": 2},
    {"type": "directional", "direction": [-0.5, 0.6, -0.2]},
    {"type": "point", "position": [0.2, 1.2, 0.3], "intensity": 3},
    {"type": "point", "position": [0.5, 2.0, 0.0], "intensity": 5, "color": [1, 0.5, 0.5]},
    {"type": "rect", "position": [0.5, 2.0, 0.0], "u": [0.5, 0, 0], "v": [0, 0, 0.3],
     "intensity": 5}
  ]})";
  return d;
}

size_t lines(const std::string& s) {
  return size_t(std::count(s.begin(), s.end(), '\n'));
}

}  // namespace

TEST(GlVis, VerifyFitAndPacksEveryLightType) {
  const std::string d = vis_attic("gl-vis", "latlong:4x8", 1);
  const std::string lights = d + "/lights.json";
  const std::string env = d + "/env.exr";
  {
    Image e(32, 16, {"R", "G", "B"});
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 32; ++x) {
        float* p = e.px(x, y);
        const float t = float(y) / 15.0f;
        p[0] = 2.0f * (1 - t) + 0.1f * t + 0.05f * float(x % 4), p[1] = 1.0f - 0.8f * t,
        p[2] = 0.4f + 0.4f * t;
      }
    write_image(env, e, WriteOptions{PixelType::Float});
  }
  std::vector<std::string> dirs{d + "/fit"};
  for (const char* f : {"u8", "u16", "half"}) {
    dirs.push_back(d + "/pack-" + f);
    ASSERT_TRUE(ok("pano-pack", {d + "/fit", "-o", dirs.back(), "--format", f, "-q"}));
  }
  for (const std::string& dir : dirs)
    for (const char* pm : {"nearfield", "seed"}) {
      const std::string ref = dir + "-" + pm;
      ASSERT_TRUE(ok("pano-relight", {dir, "--lights", lights, "--env", env, "--point-model", pm,
                                      "-o", ref, "-q"}));
      const test::RunResult r = test::run_tool(
          "pano-glview",
          {dir, "--lights", lights, "--env", env, "--point-model", pm, "--verify", ref});
      EXPECT_EQ(r.exit_code, 0) << dir << " " << pm << "\n" << r.err << r.out;
      EXPECT_EQ(lines(r.out), 6u) << r.out;  // 5 lights and the environment
      EXPECT_EQ(r.out.find("\"ok\":false"), std::string::npos) << r.out;
      EXPECT_NE(r.out.find("\"light\":\"environment\""), std::string::npos) << r.out;
    }
  // A perturbed reference: exit 4 naming the frame's file and the pixel.
  const std::string ref = dirs[1] + "-seed", f = ref + "/0002.exr";
  Image img = read_image(f);
  img.px(40, 30)[0] += 0.5f;
  write_image(f, img);
  test::RunResult r = test::run_tool(
      "pano-glview", {dirs[1], "--lights", lights, "--point-model", "seed", "--verify", ref});
  EXPECT_EQ(r.exit_code, 4) << r.err;
  EXPECT_NE(r.err.find("worst pixel (40, 30) channel R"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("0002.exr"), std::string::npos) << r.err;
  // The seed path is SH's: a usage error naming the basis.
  r = test::run_tool("pano-glview", {dirs[1], "--lights", lights, "--path", "seed"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("vis"), std::string::npos) << r.err;
  // --bench: a line per light type, naming the basis and the visibility textures.
  r = test::run_tool("pano-glview",
                     {dirs[1], "--lights", lights, "--bench", "--bench-frames", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* k : {"\"basis\":\"vis\"", "\"light\":\"directional\"", "\"light\":\"point\"",
                        "\"grid\":\"latlong:4x8\"", "\"lights\":32"})
    EXPECT_NE(r.out.find(k), std::string::npos) << k << "\n" << r.out;
}

TEST(GlVis, NoBouncesAndPointGrids) {
  // Without bounces there is no indirect model: the direct pass over the emissive alone.
  {
    const std::string d = vis_attic("gl-vis-direct", "latlong:4x8", 0);
    ASSERT_TRUE(ok("pano-relight", {d + "/fit", "--lights", d + "/lights.json", "--point-model",
                                    "seed", "-o", d + "/ref", "-q"}));
    const test::RunResult r =
        test::run_tool("pano-glview", {d + "/fit", "--lights", d + "/lights.json", "--point-model",
                                       "seed", "--verify", d + "/ref"});
    EXPECT_EQ(r.exit_code, 0) << r.err << r.out;
    EXPECT_EQ(lines(r.out), 5u) << r.out;
  }
  // A fibonacci visibility grid: directional frames verify (the taps come from the CPU); point
  // lights under the seed's model (per-pixel taps) are refused, exit 2 naming the model.
  const std::string d = vis_attic("gl-vis-fib", "fibonacci:48", 1);
  {
    std::ofstream f(d + "/dir.json");
    f << R"({"lights": [{"type": "directional", "direction": [0.3, 0.8, 0.5]},
                        {"type": "directional", "direction": [0, 1, 0]}]})";
  }
  ASSERT_TRUE(
      ok("pano-relight", {d + "/fit", "--lights", d + "/dir.json", "-o", d + "/ref", "-q"}));
  test::RunResult r = test::run_tool(
      "pano-glview", {d + "/fit", "--lights", d + "/dir.json", "--verify", d + "/ref"});
  EXPECT_EQ(r.exit_code, 0) << r.err << r.out;
  r = test::run_tool("pano-glview",
                     {d + "/fit", "--lights", d + "/lights.json", "--point-model", "seed"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("lat-long visibility grids only, not fibonacci:48"), std::string::npos)
      << r.err;
}
