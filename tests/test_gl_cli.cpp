// pano-glview as a subprocess on synthetic OUT/fit data written here: --verify against CPU
// references (exit 0), a perturbed reference (exit 4 with the worst pixel), both paths,
// --ycube from write_ycube(), --screenshot, --bench, and bad inputs (exit 1, 2, 3).
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "gl_nearfield_room.hpp"
#include "gl_synthetic.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/fit/shmap.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/cubemap.hpp"
#include "panorelight/math/lights.hpp"
#include "panorelight/pack/pack.hpp"
#include "panorelight/pack/ycube.hpp"
#include "panorelight/relight/pointlight.hpp"
#include "testutil.hpp"

using namespace pano;
namespace fs = std::filesystem;

namespace {

struct Data {
  std::string root, fit, lights, ref;
  gltest::Synthetic syn;
  std::vector<Light> ls;
};

void write_fit(const gltest::Synthetic& s, const std::string& dir, bool with_points = true) {
  fs::create_directories(dir);
  const ShMaps& m = s.maps;
  std::vector<std::string> ch;
  for (int i = 0; i < m.k; ++i)
    for (int c = 0; c < 3; ++c) ch.push_back(shmap_channel(i, c));
  Image img(m.width, m.height, ch);
  img.data = m.coeffs;
  img.meta["bake_hash"] = m.bake_hash;
  write_image(dir + "/shmaps.exr", img, WriteOptions{PixelType::Float});
  Image e(m.width, m.height, {"R", "G", "B"});
  e.data = m.emissive;
  write_image(dir + "/emissive.exr", e, WriteOptions{PixelType::Float});
  if (with_points) write_image(dir + "/points.exr", s.points, WriteOptions{PixelType::Float});
  write_json_file(dir + "/fit.json", json{{"k", m.k},
                                          {"bake_hash", m.bake_hash},
                                          {"mapping", "cylindrical"},
                                          {"size", {m.width, m.height}}});
}

Data make_data(const std::string& name) {
  Data d;
  d.root = test::temp_dir(name);
  d.fit = d.root + "/fit";
  d.lights = d.root + "/lights.json";
  d.ref = d.root + "/relight";
  d.syn = gltest::make_synthetic(64, 32, 16);
  write_fit(d.syn, d.fit);
  d.ls.resize(3);
  d.ls[0].direction = glm::normalize(glm::dvec3(0.2, 0.6, 0.7));
  d.ls[1].type = LightType::Point;
  d.ls[1].position = {-0.8, 0.3, 0.4};
  d.ls[2].direction = glm::normalize(glm::dvec3(-0.5, 0.1, -0.3));
  d.ls[2].color = {0.5, 1.0, 0.25};
  write_json_file(d.lights, lights_to_json(d.ls));
  fs::create_directories(d.ref);
  // References as pano-relight writes them: half-float R G B EXRs NNNN.exr.
  for (size_t i = 0; i < d.ls.size(); ++i)
    write_image(fmt::format("{}/{:04d}.exr", d.ref, i), gltest::cpu_relight(d.syn, d.ls[i]));
  return d;
}

}  // namespace

TEST(GlCli, VerifyAgreesBothPaths) {
  Data d = make_data("gl-verify");
  for (const char* path : {"modern", "seed"}) {
    auto r = test::run_tool("pano-glview",
                            {d.fit, "--lights", d.lights, "--verify", d.ref, "--path", path});
    EXPECT_EQ(r.exit_code, 0) << path << "\n" << r.err << r.out;
    // One JSON line per light, each with "ok": true.
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 3) << r.out;
    EXPECT_EQ(r.out.find("\"ok\":false"), std::string::npos) << r.out;
  }
}

TEST(GlCli, VerifyPerturbedExits4) {
  Data d = make_data("gl-perturb");
  // Frame 2 (directional): one pixel raised by half the frame's peak — far above either
  // path's tolerance (modern 1e-3·peak, seed under 10%·peak).
  const std::string f = fmt::format("{}/{:04d}.exr", d.ref, 2);
  Image ref = read_image(f);
  float peak = 0;
  for (float v : ref.data) peak = std::max(peak, v);
  ref.px(10, 7)[1] += 0.5f * peak;
  write_image(f, ref);
  for (const char* path : {"modern", "seed"}) {
    auto r = test::run_tool("pano-glview",
                            {d.fit, "--lights", d.lights, "--verify", d.ref, "--path", path});
    EXPECT_EQ(r.exit_code, 4) << path << "\n" << r.err;
    EXPECT_NE(r.err.find("worst pixel (10, 7) channel G"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("0002.exr"), std::string::npos) << r.err;
  }
  // A tiny perturbation passes the seed bound but fails the tight modern one.
  ref.px(10, 7)[1] -= 0.5f * peak;
  ref.px(10, 7)[1] += 0.01f * peak;
  write_image(f, ref);
  auto rm = test::run_tool("pano-glview", {d.fit, "--lights", d.lights, "--verify", d.ref});
  EXPECT_EQ(rm.exit_code, 4) << rm.err;
  auto rs = test::run_tool("pano-glview",
                           {d.fit, "--lights", d.lights, "--verify", d.ref, "--path", "seed"});
  EXPECT_EQ(rs.exit_code, 0) << rs.err;
  // --tolerance 0.05 (of the peak) lets the modern path accept it too.
  auto rt = test::run_tool("pano-glview",
                           {d.fit, "--lights", d.lights, "--verify", d.ref, "--tolerance", "0.05"});
  EXPECT_EQ(rt.exit_code, 0) << rt.err;
}

TEST(GlCli, SeedWithYcubeFolders) {
  Data d = make_data("gl-ycube");
  for (YcubeFormat fmt_ : {YcubeFormat::U8, YcubeFormat::Float}) {
    const std::string yc = d.root + (fmt_ == YcubeFormat::U8 ? "/ycube8" : "/ycubef");
    YcubeOptions yo;
    yo.k = 16;
    yo.size = 32;
    yo.format = fmt_;
    write_ycube(yc, yo, "test");
    auto r = test::run_tool("pano-glview", {d.fit, "--lights", d.lights, "--verify", d.ref,
                                            "--path", "seed", "--ycube", yc});
    EXPECT_EQ(r.exit_code, 0) << r.err << r.out;
  }
  // A ycube folder with fewer maps than k is refused.
  const std::string small = d.root + "/ycube-small";
  YcubeOptions yo;
  yo.k = 4;
  yo.size = 8;
  write_ycube(small, yo, "test");
  auto r = test::run_tool("pano-glview", {d.fit, "--lights", d.lights, "--path", "seed", "--ycube",
                                          small, "--verify", d.ref});
  EXPECT_EQ(r.exit_code, 2) << r.err;
}

TEST(GlCli, ScreenshotAndBench) {
  Data d = make_data("gl-shot");
  const std::string exr = d.root + "/shot.exr", png = d.root + "/shot.png";
  auto r = test::run_tool("pano-glview", {d.fit, "--lights", d.lights, "--screenshot", exr});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  Image shot = read_image(exr);
  Image ref = gltest::cpu_relight(d.syn, d.ls[0]);
  ASSERT_EQ(shot.width, 64);
  ASSERT_EQ(shot.height, 32);
  double worst = 0;
  for (size_t i = 0; i < ref.data.size(); ++i)
    worst = std::max(worst, double(std::abs(shot.data[i] - ref.data[i])));
  EXPECT_LT(worst, 1e-3);  // float EXR of the modern frame; peak ~1, so 1e-3·peak
  EXPECT_TRUE(shot.meta.contains("provenance"));
  r = test::run_tool("pano-glview", {d.fit, "--lights", d.lights, "--screenshot", png});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(png));
  r = test::run_tool("pano-glview",
                     {d.fit, "--lights", d.lights, "--screenshot", d.root + "/x.tif"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  r = test::run_tool("pano-glview",
                     {d.fit, "--lights", d.lights, "--bench", "--bench-frames", "3"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // modern and seed × directional and point.
  for (const char* s :
       {"\"path\":\"modern\",\"light\":\"directional\"", "\"path\":\"modern\",\"light\":\"point\"",
        "\"path\":\"seed\",\"light\":\"directional\"", "\"path\":\"seed\",\"light\":\"point\""})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << "\n" << r.out;
  EXPECT_NE(r.out.find("\"fps\""), std::string::npos);
}

TEST(GlCli, BadInputs) {
  Data d = make_data("gl-bad");
  auto r = test::run_tool("pano-glview", {d.fit, "--lights", d.lights, "--path", "bogus"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  r = test::run_tool("pano-glview", {d.root + "/nope", "--lights", d.lights, "--verify", d.ref});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("pano-glview: error: "), std::string::npos) << r.err;
  // A folder without fit.json / pack.json.
  fs::create_directories(d.root + "/empty");
  r = test::run_tool("pano-glview", {d.root + "/empty", "--lights", d.lights, "--verify", d.ref});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  // Missing SH map file.
  fs::remove(d.fit + "/shmaps.exr");
  r = test::run_tool("pano-glview", {d.fit, "--lights", d.lights, "--verify", d.ref});
  EXPECT_TRUE(r.exit_code == 2 || r.exit_code == 3) << r.exit_code << r.err;
  // Point lights without points.exr.
  const std::string nop = d.root + "/fit-nopoints";
  write_fit(d.syn, nop, false);
  r = test::run_tool("pano-glview", {nop, "--lights", d.lights, "--verify", d.ref});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("points.exr"), std::string::npos) << r.err;
  // Missing reference frame, and a reference of the wrong size.
  write_fit(d.syn, d.fit);
  fs::remove(d.ref + "/0001.exr");
  r = test::run_tool("pano-glview", {d.fit, "--lights", d.lights, "--verify", d.ref});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  write_image(d.ref + "/0001.exr", Image(8, 8, {"R", "G", "B"}));
  r = test::run_tool("pano-glview", {d.fit, "--lights", d.lights, "--verify", d.ref});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  // Missing lights file; unknown option.
  r = test::run_tool("pano-glview", {d.fit, "--lights", d.root + "/none.json", "--verify", d.ref});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  r = test::run_tool("pano-glview", {d.fit, "--lights", d.lights, "--frobnicate"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
}

TEST(GlCli, PackedU8Maps) {
  Data d = make_data("gl-pack");
  for (PackLayout layout : {PackLayout::RGB, PackLayout::RGBA}) {
    const std::string pack = d.root + "/pack-" + pack_layout_name(layout);
    PackOptions po;
    po.format = PackFormat::U8;
    po.layout = layout;
    pack_shmaps(d.fit, pack, po, "test");
    // References from the dequantised maps, as pano-relight OUT/pack computes them.
    gltest::Synthetic deq = d.syn;
    deq.maps = load_shmaps(pack);
    const std::string ref = pack + "-relight";
    fs::create_directories(ref);
    for (size_t i = 0; i < d.ls.size(); ++i)
      write_image(fmt::format("{}/{:04d}.exr", ref, i), gltest::cpu_relight(deq, d.ls[i]));
    for (const char* path : {"modern", "seed"}) {
      auto r = test::run_tool("pano-glview",
                              {pack, "--lights", d.lights, "--verify", ref, "--path", path});
      EXPECT_EQ(r.exit_code, 0) << pack << " " << path << "\n" << r.err << r.out;
    }
    // The seed path against the float maps' references: within its quantisation bound.
    auto r = test::run_tool("pano-glview",
                            {pack, "--lights", d.lights, "--verify", d.ref, "--path", "seed"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
  }
  // Half packs have no 8-bit maps: the seed path quantises them itself (still within bound).
  const std::string half = d.root + "/pack-half";
  PackOptions ph;
  ph.format = PackFormat::Half;
  pack_shmaps(d.fit, half, ph, "test");
  auto r = test::run_tool("pano-glview",
                          {half, "--lights", d.lights, "--verify", d.ref, "--path", "seed"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

// End to end with the CPU relighter itself: pano-relight writes the references.
TEST(GlCli, VerifyAgainstPanoRelight) {
  Data d = make_data("gl-relight");
  const std::string out = d.root + "/cpu";
  auto c = test::run_tool("pano-relight", {d.fit, "--lights", d.lights, "-o", out, "--points",
                                           d.fit + "/points.exr", "-q"});
  ASSERT_EQ(c.exit_code, 0) << c.err;
  for (const char* path : {"modern", "seed"}) {
    auto r = test::run_tool("pano-glview",
                            {d.fit, "--lights", d.lights, "--verify", out, "--path", path});
    EXPECT_EQ(r.exit_code, 0) << path << "\n" << r.err << r.out;
  }
}

// --env: the environment frame (modern path) agrees with pano-relight --env's env.exr; a
// perturbed env.exr exits 4 naming it; the seed path refuses an environment (exit 1).
TEST(GlCli, EnvironmentAgreesWithPanoRelight) {
  Data d = make_data("gl-env");
  const std::string env = gltest::write_test_env(d.root), out = d.root + "/cpu";
  auto c = test::run_tool("pano-relight", {d.fit, "--lights", d.lights, "-o", out, "--points",
                                           d.fit + "/points.exr", "--env", env, "-q"});
  ASSERT_EQ(c.exit_code, 0) << c.err;
  auto r =
      test::run_tool("pano-glview", {d.fit, "--lights", d.lights, "--env", env, "--verify", out});
  EXPECT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("\"light\":\"environment\""), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("\"ok\":false"), std::string::npos) << r.out;
  r = test::run_tool("pano-glview",
                     {d.fit, "--lights", d.lights, "--env", env, "--bench", "--bench-frames", "2"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(
      r.out.find(
          "\"bench\":\"glview\",\"basis\":\"sh\",\"path\":\"modern\",\"light\":\"environment\""),
      std::string::npos)
      << r.out;
  r = test::run_tool("pano-glview", {d.fit, "--lights", d.lights, "--env", env, "--path", "seed"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("--env"), std::string::npos) << r.err;
  Image img = read_image(out + "/env.exr");
  img.px(5, 3)[0] += 0.5f;
  write_image(out + "/env.exr", img);
  r = test::run_tool("pano-glview", {d.fit, "--lights", d.lights, "--env", env, "--verify", out});
  EXPECT_EQ(r.exit_code, 4) << r.err;
  EXPECT_NE(r.err.find("env.exr"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("worst pixel (5, 3) channel R"), std::string::npos) << r.err;
}

// No GL: libglvnd given no EGL vendor library finds no driver; a clear error, exit 3.
TEST(GlCli, NoGlExits3) {
  Data d = make_data("gl-nogl");
  ASSERT_EQ(setenv("__EGL_VENDOR_LIBRARY_FILENAMES", "/nonexistent/egl_vendor.json", 1), 0);
  auto r = test::run_tool("pano-glview", {d.fit, "--lights", d.lights, "--verify", d.ref});
  unsetenv("__EGL_VENDOR_LIBRARY_FILENAMES");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("pano-glview: error: OpenGL: no OpenGL 4.5 core context"), std::string::npos)
      << r.err;
}

// Point lights with the near-field model (gl/nearfield_gl.hpp): a model folder holding the
// room bake's pointlight.bin. pano-glview's default (auto) verifies against pano-relight's
// default; a reference of the other model is refused naming relight.json (exit 2) either way;
// a reference 2% brighter fails (exit 4) naming the pixel count; --point-model nearfield on the
// seed path is a usage error.
TEST(GlCli, NearFieldPointLightsAgreeWithPanoRelight) {
  const std::string out = gltest::nearfield_room();
  const std::string root = test::temp_dir("gl-nearfield-cli");
  const std::string fit = root + "/fit";
  fs::create_directories(fit);
  const PointLightMaps pm = read_pointlight(out + "/bake/pointlight.bin");
  const int W = pm.width, H = pm.height;
  Image sh(W, H, {shmap_channel(0, 0), shmap_channel(0, 1), shmap_channel(0, 2)});
  sh.meta["bake_hash"] = pm.bake_hash;
  write_image(fit + "/shmaps.exr", sh, WriteOptions{PixelType::Float});
  write_image(fit + "/emissive.exr", Image(W, H, {"R", "G", "B"}), WriteOptions{PixelType::Float});
  write_json_file(
      fit + "/fit.json",
      json{{"k", 1}, {"bake_hash", pm.bake_hash}, {"mapping", "equirect"}, {"size", {W, H}}});
  fs::copy_file(out + "/bake/points.exr", fit + "/points.exr");
  fs::copy_file(out + "/bake/pointlight.bin", fit + "/pointlight.bin");
  std::vector<Light> ls(2);
  ls[0].type = ls[1].type = LightType::Point;
  ls[0].position = {0.1, 1.6, -0.1};
  ls[0].intensity = 6;
  ls[1].position = {-1.2, 0.6, -0.9};
  ls[1].color = {0.3, 1.0, 0.6};
  const std::string lights = root + "/lights.json";
  write_json_file(lights, lights_to_json(ls));
  auto relight = [&](const std::string& dir, const std::string& model) {
    auto r = test::run_tool("pano-relight",
                            {fit, "--lights", lights, "-o", dir, "--point-model", model, "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  };
  relight(root + "/nf", "auto");
  relight(root + "/seed", "seed");
  auto r = test::run_tool("pano-glview", {fit, "--lights", lights, "--verify", root + "/nf"});
  EXPECT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 2) << r.out;
  EXPECT_NE(r.out.find("\"pixels_over\":"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("\"ok\":false"), std::string::npos) << r.out;
  // The other model's reference, either way round.
  r = test::run_tool("pano-glview", {fit, "--lights", lights, "--verify", root + "/seed"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(root + "/seed/relight.json: relights point lights with the seed model"),
            std::string::npos)
      << r.err;
  r = test::run_tool("pano-glview",
                     {fit, "--lights", lights, "--verify", root + "/nf", "--point-model", "seed"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("with the nearfield model, these GL frames with the seed model"),
            std::string::npos)
      << r.err;
  r = test::run_tool("pano-glview", {fit, "--lights", lights, "--verify", root + "/seed",
                                     "--point-model", "seed"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  // Frame 1's reference 2% brighter: every lit pixel over 1e-3·peak.
  const std::string bright = root + "/bright";
  fs::copy(root + "/nf", bright, fs::copy_options::recursive);
  Image f1 = read_image(bright + "/0001.exr");
  for (float& v : f1.data) v *= 1.02f;
  write_image(bright + "/0001.exr", f1, WriteOptions{PixelType::Float});
  r = test::run_tool("pano-glview", {fit, "--lights", lights, "--verify", bright});
  EXPECT_EQ(r.exit_code, 4) << r.err;
  EXPECT_NE(r.err.find("0001.exr: frame 1"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("pixels over the tolerance"), std::string::npos) << r.err;
  r = test::run_tool("pano-glview",
                     {fit, "--lights", lights, "--path", "seed", "--point-model", "nearfield"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  // --bench names the point model.
  r = test::run_tool("pano-glview", {fit, "--lights", lights, "--bench", "--bench-frames", "2"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"point_model\":\"nearfield\""), std::string::npos) << r.out;
  // A truncated pointlight.bin: bad input naming it (exit 2); --point-model seed ignores it.
  const std::string bytes = read_file(fit + "/pointlight.bin");
  std::ofstream(fit + "/pointlight.bin", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  r = test::run_tool("pano-glview", {fit, "--lights", lights, "--verify", root + "/nf"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(fit + "/pointlight.bin"), std::string::npos) << r.err;
  r = test::run_tool("pano-glview", {fit, "--lights", lights, "--verify", root + "/seed",
                                     "--point-model", "seed"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

// A traced model is relit (gl/traced_gl.hpp: shadow maps of its occluder proxy; its accuracy is
// test_gl_traced's); an environment is refused (exit 2, naming the reason), not drawn without
// its shadows.
TEST(GlCli, TracedModelIsRelitAndItsEnvironmentsAreRefused) {
  const std::string d = test::temp_dir("gl-traced");
  ASSERT_TRUE(test::tool_ok("pano-scenegen", {"sphere-plane", "-o", d + "/scene.gltf"}));
  ASSERT_TRUE(test::tool_ok(
      "pano-bake", {d + "/scene.gltf", "-o", d + "/bake", "--mapping", "equirect", "--size",
                    "32x16", "--grid", "latlong:4x8", "--eye", "0,3,2.5", "--no-ref", "-q"}));
  ASSERT_TRUE(
      test::tool_ok("pano-fit", {d + "/bake", "-o", d + "/fit", "--basis", "traced", "-q"}));
  {
    std::ofstream f(d + "/lights.json");
    f << R"({"lights": [{"type": "directional", "direction": [0.3, 0.9, 0.2]}]})";
  }
  auto r = test::run_tool(
      "pano-glview", {d + "/fit", "--lights", d + "/lights.json", "--screenshot", d + "/shot.exr"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(d + "/shot.exr"));
  {
    Image env(8, 4, {"R", "G", "B"});
    std::fill(env.data.begin(), env.data.end(), 1.0f);
    write_image(d + "/env.exr", env);
  }
  r = test::run_tool("pano-glview", {d + "/fit", "--lights", d + "/lights.json", "--env",
                                     d + "/env.exr", "--screenshot", d + "/env-shot.exr"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("traced model's environments"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d + "/env-shot.exr"));
}
