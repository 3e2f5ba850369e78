// Golden images (golden.hpp): the default attic baked at 128x32 under three held-out lights
// (tests/data/golden/lights.json: two directional lights through the openings, one point
// light in the room), its depth and albedo maps, and the same three lights relit from a k = 9
// fit of the latlong:6x12 bake: the whole bake → rebin → shfit → relight chain as a user runs
// it. The references were written by this test in update mode and looked at before commit.
// Tolerances (golden.hpp): ray-traced images may differ by more than 2e-3 in at most 0.5% of
// their pixels (another CPU can make Embree take another code path and move a shadow or
// silhouette edge by a pixel), mean absolute error at most 2e-4; depth likewise in metres.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "golden.hpp"
#include "testutil.hpp"

using namespace pano::test;
namespace fs = std::filesystem;

namespace {

class Golden : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(temp_dir("golden"));
    const std::string d = *dir_, lights = data_path("golden/lights.json");
    auto run = [](const std::string& tool, const std::vector<std::string>& args) {
      return exited_ok(run_tool(tool, args), tool);
    };
    ASSERT_TRUE(run("pano-bake",
                    {std::string(PANO_SOURCE_DIR) + "/scenes/attic/attic.gltf", "-o", d + "/bake",
                     "--size", "128x32", "--grid", "latlong:6x12", "--lights", lights, "-q"}));
    ASSERT_TRUE(run("pano-rebin", {d + "/bake", "-o", d + "/tiles", "-q"}));
    ASSERT_TRUE(run("pano-shfit", {d + "/tiles", "-o", d + "/fit", "-k", "9", "-q"}));
    // The seed's point-light model (the tile at L = S − P) and the near-field one (default).
    ASSERT_TRUE(run("pano-relight", {d + "/fit", "--lights", lights, "-o", d + "/relight",
                                     "--point-model", "seed", "-q"}));
    ASSERT_TRUE(run("pano-relight",
                    {d + "/fit", "--lights", lights, "-o", d + "/relight-nearfield", "-q"}));
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string path(const std::string& rel) { return *dir_ + "/" + rel; }
  static std::string* dir_;
};
std::string* Golden::dir_ = nullptr;

}  // namespace

TEST_F(Golden, BakeHeldOutLights) {
  for (const char* n : {"0000", "0001", "0002"})
    EXPECT_EQ(check_golden(path(std::string("bake/heldout/") + n + ".exr"),
                           std::string("attic-heldout-") + n + ".exr"),
              "");
}

TEST_F(Golden, BakeDepthAndAlbedo) {
  EXPECT_EQ(check_golden(path("bake/depth.exr"), "attic-depth.exr"), "");
  EXPECT_EQ(check_golden(path("bake/albedo.exr"), "attic-albedo.exr"), "");
}

TEST_F(Golden, RelitFromTheFit) {
  for (const char* n : {"0000", "0001", "0002"})
    EXPECT_EQ(check_golden(path(std::string("relight/") + n + ".exr"),
                           std::string("attic-relit-k9-") + n + ".exr"),
              "");
}

// Light 2 is a point light: the near-field model (pointlight.hpp) relights it.
TEST_F(Golden, RelitPointLightNearField) {
  EXPECT_EQ(check_golden(path("relight-nearfield/0002.exr"), "attic-relit-nearfield-0002.exr"), "");
}

// The check itself can fail: light 1's render against light 0's reference.
TEST_F(Golden, CheckFailsOnADifferentImageAndWritesTheDifference) {
  if (const char* u = std::getenv("PANO_UPDATE_GOLDEN"); u && std::string(u) == "1")
    GTEST_SKIP() << "update mode writes references; the negative check needs them fixed";
  std::string msg = check_golden(path("bake/heldout/0001.exr"), "attic-heldout-0000.exr");
  EXPECT_NE(msg.find("of pixels differ by more than"), std::string::npos) << msg;
  EXPECT_TRUE(fs::exists(std::string(PANO_BUILD_DIR) + "/golden-diff/attic-heldout-0000.exr"));
}
