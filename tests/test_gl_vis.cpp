// pano-glview and the vis basis (direct_vis.hpp): it relights on the CPU only, so the GL
// relighter refuses a vis pack with exit 2 naming its pack.json (a GL test file: built only with
// the GL relighter, as pano-glview is).
#include <gtest/gtest.h>

#include <fstream>

#include "testutil.hpp"

using namespace pano;

TEST(GlVis, RefusesTheVisBasis) {
  const std::string d = test::temp_dir("gl-vis");
  auto ok = [](const std::string& tool, const std::vector<std::string>& args) {
    return test::exited_ok(test::run_tool(tool, args), tool);
  };
  ASSERT_TRUE(ok("pano-scenegen", {"sphere", "-o", d + "/sphere.gltf", "--lambert"}));
  ASSERT_TRUE(
      ok("pano-bake", {d + "/sphere.gltf", "-o", d + "/bake", "--mapping", "equirect", "--size",
                       "32x16", "--grid", "latlong:4x8", "--eye", "0,0,1.8", "--no-ref", "-q"}));
  ASSERT_TRUE(ok("pano-fit", {d + "/bake", "-o", d + "/fit", "--basis", "vis", "-q"}));
  ASSERT_TRUE(ok("pano-pack", {d + "/fit", "-o", d + "/pack", "--format", "u8", "-q"}));
  {
    std::ofstream f(d + "/one.json");
    f << R"({"lights": [{"type": "directional", "direction": [0, 0, 1]}]})";
  }
  for (const char* m : {"pack", "fit"}) {
    const test::RunResult r =
        test::run_tool("pano-glview", {d + "/" + m, "--lights", d + "/one.json"});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("CPU only"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(std::string(m) + ".json"), std::string::npos) << r.err;
  }
}
