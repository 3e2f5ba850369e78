// pano-bake as a subprocess: options, exit codes, a real third-party model, determinism.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "panorelight/bake/manifest.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/scene/scene.hpp"
#include "testutil.hpp"

using namespace pano;
using namespace pano::test;
namespace fs = std::filesystem;

namespace {

const std::string kEngine =
    "/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb";

// Tests that bake the engine skip with this message where assimp-testmodels is absent (CI
// installs it: scripts/install-deps.sh).
#define SKIP_WITHOUT_ENGINE() \
  if (!fs::exists(kEngine))   \
  GTEST_SKIP() << kEngine << " missing: apt-get install assimp-testmodels (CI installs it)"

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// An eye outside the engine: the bounds' centre moved 1.5 half-extents along +Z.
std::string engine_eye() {
  Scene s = load_scene(kEngine);
  glm::dvec3 c = 0.5 * (s.bounds_min + s.bounds_max), h = 0.5 * (s.bounds_max - s.bounds_min);
  return fmt::format("{},{},{}", c.x, c.y, c.z + 1.5 * std::max({h.x, h.y, h.z}));
}

}  // namespace

TEST(BakeCli, HelpShowsDefaultsAndVersion) {
  RunResult r = run_tool("pano-bake", {"--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const char* s : {"1024x256", "latlong:16x32", "cylindrical", "--camera", "--eye", "--lights",
                        "--no-ref", "--threads", "zip"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
  RunResult v = run_tool("pano-bake", {"--version"});
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_NE(v.out.find("pano-bake"), std::string::npos);
}

// -o,--output is every tool's output flag; pano-bake's and pano-relight's old --out is a
// hidden, deprecated alias (old Makefiles), refused together with -o.
TEST(BakeCli, OutIsADeprecatedAliasOfOutput) {
  for (const char* tool : {"pano-bake", "pano-relight"}) {
    RunResult h = run_tool(tool, {"--help"});
    EXPECT_NE(h.out.find("-o,--output"), std::string::npos) << tool << h.out;
    EXPECT_EQ(h.out.find("--out "), std::string::npos) << tool << h.out;
  }
  const std::string dir = temp_dir("bake-cli-out"), scene = data_path("good/triangle.gltf");
  const std::vector<std::string> args = {scene,         "--size", "16x4",     "--grid",
                                         "latlong:2x2", "--eye",  "0.2,0.2,1"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = args;
    a.insert(a.end(), extra.begin(), extra.end());
    return run_tool("pano-bake", a);
  };
  RunResult r = with({"--output", dir + "/new", "-q"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = with({"--out", dir + "/old"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("pano-bake: warning: --out is deprecated: use -o,--output"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(slurp(dir + "/old/depth.exr"), slurp(dir + "/new/depth.exr"));
  r = with({"-o", dir + "/a", "--out", dir + "/b"});  // both: refused
  EXPECT_EQ(r.exit_code, 1) << r.err;
  r = with({});  // neither: refused, naming the flag
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("-o,--output is required"), std::string::npos) << r.err;
}

TEST(BakeCli, BadUsageExitsOne) {
  SKIP_WITHOUT_ENGINE();
  std::string out = temp_dir("bake-cli-usage");
  const std::vector<std::vector<std::string>> cases = {
      {kEngine, "-o", out, "--bogus"},
      {kEngine, "-o", out, "--grid", "latlong:0x4"},
      {kEngine, "-o", out, "--grid", "cubic:5"},
      {kEngine, "-o", out, "--size", "12x"},
      {kEngine, "-o", out, "--size", "0x10"},
      {kEngine, "-o", out, "--eye", "1,2"},
      {kEngine, "-o", out, "--eye", "1,2,nan"},
      {kEngine, "-o", out, "--mapping", "fisheye"},
      {kEngine, "-o", out, "--compression", "dwaa"},  // lossy: refused
      {kEngine},                                      // -o missing
      {kEngine, "-o", out, "extra"},
  };
  for (const auto& args : cases) {
    RunResult r = run_tool("pano-bake", args);
    EXPECT_EQ(r.exit_code, 1) << args.back() << "\n" << r.err;
    EXPECT_NE(r.err.find("pano-bake: error"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(out + "/manifest.json"));
}

TEST(BakeCli, IoAndInputErrors) {
  SKIP_WITHOUT_ENGINE();
  std::string dir = temp_dir("bake-cli-io");
  // Missing scene: I/O error naming the file, nothing written.
  RunResult r = run_tool("pano-bake", {dir + "/nope.glb", "-o", dir + "/out"});
  EXPECT_TRUE(r.exit_code == 3 || r.exit_code == 2) << r.err;
  EXPECT_NE(r.err.find("nope.glb"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/out/manifest.json"));
  // Unwritable output (a path below a regular file): exit 3.
  { std::ofstream(dir + "/file") << "x"; }
  r = run_tool("pano-bake", {kEngine, "-o", dir + "/file/bake", "--size", "16x4", "--grid",
                             "latlong:2x2", "--eye", "0,0,0"});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  // Unknown camera: exit 2, listing the scene's cameras.
  r = run_tool("pano-bake", {kEngine, "-o", dir + "/cam", "--camera", "nosuch"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("nosuch"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("camera0"), std::string::npos) << r.err;
  // A bad light list: exit 2, no manifest.
  { std::ofstream(dir + "/lights.json") << "{\"lights\": [{\"type\": \"spot\"}]}"; }
  r = run_tool("pano-bake", {kEngine, "-o", dir + "/bl", "--size", "16x4", "--grid", "latlong:2x2",
                             "--eye", "0,0,0", "--lights", dir + "/lights.json"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/bl/manifest.json"));
}

TEST(BakeCli, RealModelAndThreadDeterminism) {
  SKIP_WITHOUT_ENGINE();
  std::string dir = temp_dir("bake-cli-engine");
  std::string eye = engine_eye();
  std::vector<std::string> args = {kEngine,       "--size", "128x32", "--grid",
                                   "latlong:4x8", "--eye",  eye,      "-q"};
  auto a1 = args, a2 = args;
  a1.insert(a1.end(), {"-o", dir + "/t1", "--threads", "1"});
  a2.insert(a2.end(), {"-o", dir + "/t2", "--threads", "2"});
  RunResult r1 = run_tool("pano-bake", a1);
  ASSERT_EQ(r1.exit_code, 0) << r1.err;
  RunResult r2 = run_tool("pano-bake", a2);
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  BakeManifest m = read_manifest(dir + "/t1");
  EXPECT_EQ(m.grid.size(), 32u);
  EXPECT_EQ(m.pano.width, 128);
  Image pts = read_image(dir + "/t1/points.exr");
  int ca = pts.channel_index("A");
  ASSERT_GE(ca, 0);
  size_t hits = 0;
  for (size_t i = 0; i < pts.npixels(); ++i) hits += pts.data[i * 4 + ca] > 0;
  EXPECT_GT(hits, 200u);  // the engine fills a good part of the view
  double lit = 0;
  for (size_t j = 0; j < 32; ++j) {
    Image ref = read_image(dir + "/t1/" + ref_name(j));
    EXPECT_EQ(ref.meta["bake_hash"], m.bake_hash);
    for (float v : ref.data) {
      ASSERT_TRUE(std::isfinite(v));
      ASSERT_GE(v, 0.0f);
      lit += v;
    }
  }
  EXPECT_GT(lit, 1.0);
  size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir + "/t1")) {
    if (!e.is_regular_file()) continue;
    std::string rel = fs::relative(e.path(), dir + "/t1").string();
    EXPECT_EQ(slurp(e.path().string()), slurp(dir + "/t2/" + rel)) << rel;
    ++files;
  }
  EXPECT_EQ(files, 8u + 32u);  // 6 maps + pointlight.bin + occluders.bin, 32 references
}

TEST(BakeCli, FusedTileStoreEqualsRebin) {
  SKIP_WITHOUT_ENGINE();
  // The tile store written during the bake (tile-major) holds exactly the values pano-rebin
  // gathers from the ref panoramas (same half samples, byte for byte), with edge tiles.
  std::string dir = temp_dir("bake-cli-tiles");
  std::vector<std::string> args = {kEngine, "--size",     "100x36", "--grid", "latlong:4x8",
                                   "--eye", engine_eye(), "--tile", "16x8",   "-q"};
  auto a1 = args, a2 = args;
  a1.insert(a1.end(), {"-o", dir + "/bake", "--tiles", dir + "/fused"});
  a2.insert(a2.end(), {"-o", dir + "/noref", "--tiles", dir + "/fused2", "--no-ref"});
  RunResult r = run_tool("pano-bake", a1);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_tool("pano-rebin", {dir + "/bake", "-o", dir + "/rebinned", "--tile", "16x8", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_tool("pano-bake", a2);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::string fused = slurp(dir + "/fused/tiles.bin");
  EXPECT_GT(fused.size(), 100u * 36 * 32 * 6);
  EXPECT_EQ(fused, slurp(dir + "/rebinned/tiles.bin"));
  EXPECT_EQ(fused, slurp(dir + "/fused2/tiles.bin"));
  // Not all zero: the engine is lit.
  EXPECT_NE(fused.find_first_not_of('\0', 64), std::string::npos);
  BakeManifest m = read_manifest(dir + "/noref");
  EXPECT_FALSE(m.has_ref);
  EXPECT_FALSE(fs::exists(dir + "/noref/" + ref_name(0)));
  EXPECT_EQ(read_manifest(dir + "/bake").bake_hash, m.bake_hash);  // same bake identity
}

// Features the bake does not render as a viewer would are printed as warnings (unless -q) and
// recorded in the manifest (tests/data/good/alpha_mask.gltf: an unsupported extension and a
// BLEND material; its KHR_lights_punctual light is read, not warned about).
TEST(BakeCli, SceneWarningsPrintedAndRecorded) {
  const std::string dir = temp_dir("bake_cli_warnings"), scene = data_path("good/alpha_mask.gltf");
  RunResult r = run_tool("pano-bake", {scene, "-o", dir + "/bake", "--size", "16x4", "--grid",
                                       "latlong:2x2", "--eye", "0.2,0.2,1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("pano-bake: warning: " + scene +
                       ": material 1 ('blend'): alphaMode BLEND is rendered opaque"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("extension KHR_materials_clearcoat is not supported: ignored"),
            std::string::npos);
  BakeManifest m = read_manifest(dir + "/bake");
  ASSERT_TRUE(m.params.contains("scene_warnings"));
  EXPECT_EQ(m.params["scene_warnings"].size(), 2u) << m.params["scene_warnings"].dump();
  EXPECT_EQ(r.err.find("KHR_lights_punctual"), std::string::npos) << r.err;
  r = run_tool("pano-bake", {scene, "-o", dir + "/quiet", "--size", "16x4", "--grid", "latlong:2x2",
                             "--eye", "0.2,0.2,1", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
}
