// The occluder proxy of the default scenes (bake/occluders.hpp) against the full scene
// (bake/occluders_check.hpp proxy_agreement, which pano-report shows too): per hit pixel of a
// 256x64 bake and per held-out light (the scene's pipeline/<scene>.lights.json), the shadow ray
// from the pixel's shadow-ray origin toward the light (to infinity for directional lights, to
// the light for point and spot lights) traced against the scene and against the proxy
// (occluder_scene + RayTracer, Embree), on the pixels that face the light (N_g·L > 0).
// Goal (issue "occluder proxy shadows"): at most 0.5% of hit pixels on the other side of
// lit/shadow; the proxy at most 1 MB. Measured at the default --proxy-error (1 mm, simplified in
// 2 m cells; PE=metres in the environment bakes with another), printed:
//              bound   triangles           bytes      differ: mean   worst light
//   attic      1 mm    4,620 of 5,896      20,278        0.034%      0.260%
//   courtyard  1 mm    435,420 of 504,264  932,662       0.005%      0.015%
// (before the cells, simplified whole: courtyard 5 mm 1,000,353 B 0.616% / 0.879%, unsimplified
// 0.290% / 0.421%: meshopt's float quadrics over 60 m moved the curved roofs by millimetres,
// docs/NOTES.md). Both meet the goal.
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <filesystem>

#include "panorelight/bake/heldout_info.hpp"
#include "panorelight/bake/occluders.hpp"
#include "panorelight/bake/occluders_check.hpp"
#include "panorelight/bake/pointlight_file.hpp"
#include "panorelight/scene/scene.hpp"
#include "testutil.hpp"

using namespace pano;
namespace fs = std::filesystem;

namespace {

void check_scene(const std::string& name, const std::string& file, double max_differ) {
  const std::string d = test::temp_dir("occluders-" + name);
  const std::string scene = d + "/" + file;
  ASSERT_TRUE(test::tool_ok("pano-scenegen", {"-q", name, "-o", scene}));
  std::vector<std::string> bake = {
      scene,
      "-o",
      d + "/bake",
      "--size",
      "256x64",
      "--grid",
      "latlong:2x4",
      "--camera",
      "viewpoint",
      "--mapping",
      "cylindrical",
      "--lights",
      std::string(PANO_SOURCE_DIR) + "/pipeline/" + name + ".lights.json",
      "--no-ref",
      "-q"};
  if (getenv("PE")) bake.insert(bake.end(), {"--proxy-error", getenv("PE")});
  ASSERT_TRUE(test::tool_ok("pano-bake", bake));
  const uint64_t bytes = fs::file_size(d + "/bake/" + kOccludersFile);
  const Scene full = load_scene(scene);
  const OccluderProxy proxy = read_occluders(d + "/bake/" + kOccludersFile);
  const HeldoutInfo held = read_heldout_info(d + "/bake/heldout");
  ASSERT_FALSE(held.lights.empty());
  const ProxyAgreement a =
      proxy_agreement(full, proxy, read_pointlight(d + "/bake/" + kPointLightFile), held.lights);
  ASSERT_EQ(a.lights.size(), held.lights.size());
  for (size_t i = 0; i < held.lights.size(); ++i) {
    const Light& L = held.lights[i];
    EXPECT_LE(a.fraction(i), max_differ)
        << name << ": light " << i << " at " << L.direction.x << "," << L.direction.y << ","
        << L.direction.z << " (" << a.lights[i].shadowed << " pixels in shadow)";
    EXPECT_GT(a.lights[i].facing, 0u) << "light " << i;
  }
  std::printf(
      "%s: proxy %zu of %llu triangles, %llu bytes, error %.4f m; shadows differ on %.3f%% of "
      "%zu hit pixels on average over %zu held-out lights, at most %.3f%%\n",
      name.c_str(), proxy.triangles() + proxy.masked_triangles(),
      (unsigned long long)proxy.source_triangles, (unsigned long long)bytes, proxy.error_m,
      100.0 * a.mean_fraction(), a.hits, held.lights.size(), 100.0 * a.worst_fraction());
  EXPECT_LE(bytes, uint64_t(1) << 20);  // 1 MiB
}

}  // namespace

TEST(OccludersScenes, AtticProxyCastsTheScenesShadows) {
  check_scene("attic", "attic.gltf", 0.005);
}

TEST(OccludersScenes, CourtyardProxyCastsTheScenesShadows) {
  check_scene("courtyard", "courtyard.glb", 0.005);
}
