// pano-glview --sum (Relighter::render_sum): several lights and an environment in one frame, for
// every basis and both paths, agree with pano-relight --sum's sum.exr; the emissive is counted
// once (a GL test file: built only with the GL relighter, as pano-glview is).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "panorelight/io/image.hpp"
#include "testutil.hpp"

using namespace pano;
constexpr auto ok = pano::test::tool_ok;

TEST(GlSum, EveryBasisAgreesWithPanoRelightSum) {
  const std::string d = test::temp_dir("gl-sum");
  // The attic at 128x64, one bounce.
  ASSERT_TRUE(ok("pano-scenegen", {"-q", "attic", "-o", d + "/attic.gltf"}));
  ASSERT_TRUE(ok("pano-bake",
                 {d + "/attic.gltf", "-o", d + "/bake", "--size", "128x64", "--grid", "latlong:4x8",
                  "--bounces", "1", "--no-ref", "--tiles", d + "/tiles", "-q"}));
  ASSERT_TRUE(ok("pano-fit", {d + "/tiles", "-o", d + "/sh", "--basis", "sh", "-k", "9", "-q"}));
  ASSERT_TRUE(ok("pano-fit", {d + "/bake", "-o", d + "/cpca", "--basis", "cpca", "--clusters", "8",
                              "--terms", "2", "-q"}));
  ASSERT_TRUE(ok("pano-fit", {d + "/bake", "-o", d + "/vis", "--basis", "vis", "-q"}));
  // The attic's lamp is out of this view: a glowing band in every fit's emissive.exr instead, so
  // that an emissive added with every light would show.
  for (const char* f : {"sh", "cpca", "vis"}) {
    const std::string e = d + "/" + f + "/emissive.exr";
    Image img = read_image(e);
    for (int y = 20; y < 30; ++y)
      for (int x = 0; x < img.width; ++x)
        for (int c = 0; c < 3; ++c) img.px(x, y)[c] = 0.5f + 0.1f * float(c);
    write_image(e, img, WriteOptions{PixelType::Float});
  }
  ASSERT_TRUE(ok("pano-pack", {d + "/sh", "-o", d + "/sh-u8", "--format", "u8", "-q"}));
  {
    std::ofstream f(d + "/lights.json");
    f << R"({"lights": [
      {"type": "directional", "direction": [0.3, 0.8, 0.5], "color": [1, 0.9, 0.8], "intensity": 2},
      {"type": "directional", "direction": [-0.5, 0.6, -0.2]},
      {"type": "point", "position": [0.2, 1.2, 0.3], "intensity": 3}
    ]})";
  }
  const std::string lights = d + "/lights.json", env = d + "/env.exr";
  {
    Image e(32, 16, {"R", "G", "B"});
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 32; ++x) {
        float* p = e.px(x, y);
        p[0] = 1.0f + 0.05f * float(x % 4), p[1] = 1.0f - 0.05f * float(y), p[2] = 0.5f;
      }
    write_image(env, e, WriteOptions{PixelType::Float});
  }
  struct Case {
    std::string dir, path, point_model;
    bool env;
  };
  const std::vector<Case> cases{
      {"sh", "modern", "nearfield", true},  {"sh", "modern", "seed", true},
      {"sh-u8", "seed", "seed", false},     {"cpca", "modern", "seed", true},
      {"vis", "modern", "nearfield", true}, {"vis", "modern", "seed", false}};
  for (const Case& c : cases) {
    const std::string model = d + "/" + c.dir, ref = model + "-sum-" + c.path + "-" + c.point_model;
    std::vector<std::string> args{"--lights", lights, "--point-model", c.point_model};
    if (c.env) args.insert(args.end(), {"--env", env});
    std::vector<std::string> cpu{model, "--sum", "-o", ref, "-q"};
    cpu.insert(cpu.end(), args.begin(), args.end());
    ASSERT_TRUE(ok("pano-relight", cpu)) << c.dir;
    std::vector<std::string> gl{model, "--sum", "--path", c.path, "--verify", ref};
    gl.insert(gl.end(), args.begin(), args.end());
    const test::RunResult r = test::run_tool("pano-glview", gl);
    EXPECT_EQ(r.exit_code, 0) << c.dir << " " << c.path << " " << c.point_model << "\n"
                              << r.err << r.out;
    EXPECT_NE(r.out.find("\"light\":\"sum\",\"lights\":3"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("\"ok\":false"), std::string::npos) << r.out;
  }
  // The sum of one light is that light's frame: --sum against the --each image.
  {
    std::ofstream f(d + "/one.json");
    f << R"({"lights": [{"type": "directional", "direction": [0.3, 0.8, 0.5]}]})";
  }
  ASSERT_TRUE(
      ok("pano-relight", {d + "/vis", "--lights", d + "/one.json", "-o", d + "/one", "-q"}));
  std::filesystem::copy_file(d + "/one/0000.exr", d + "/one/sum.exr");
  const test::RunResult r = test::run_tool(
      "pano-glview", {d + "/vis", "--lights", d + "/one.json", "--sum", "--verify", d + "/one"});
  EXPECT_EQ(r.exit_code, 0) << r.err << r.out;
}
