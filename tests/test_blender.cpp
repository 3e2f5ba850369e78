// A scene exported by Blender's own glTF exporter bakes (issue 10 item 4). Blender builds a room
// from nothing (tests/blender/export_room.py: floor with a checker image texture, walls, no
// roof, a box, a camera, a sun and a point lamp) and exports it as a user would: the exporter
// lists KHR_lights_punctual in extensionsRequired. pano-bake must take the file and its own
// lights (`--lights scene`) as held-out lights. Skipped where blender is not on PATH.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "panorelight/bake/manifest.hpp"
#include "panorelight/io/image.hpp"
#include "testutil.hpp"

extern char** environ;

using namespace pano;
using namespace pano::test;
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

constexpr double kPi = 3.14159265358979323846;
// Blender's glTF exporter: watts to lumens (io_scene_gltf2 PBR_WATTS_TO_LUMENS).
constexpr double kWattsToLumens = 683.0;

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string script_path() {
  return std::string(PANO_SOURCE_DIR) + "/tests/blender/export_room.py";
}

// Exports the room to DIR/room.gltf with the given lighting mode; returns Blender's output.
RunResult export_room(const std::string& blender, const std::string& dir,
                      const std::string& mode = "SPEC") {
  return run_program({blender, "-b", "--factory-startup", "--python-exit-code", "1", "--python",
                      script_path(), "--", dir + "/room.gltf", "--lighting-mode", mode},
                     dir + "/blender.log");
}

std::string export_failure(const RunResult& r) {
  std::string hint;
  if (r.out.find("No module named 'numpy'") != std::string::npos)
    hint =
        "\nBlender's glTF exporter needs numpy, which Debian's blender package does not pull in: "
        "apt-get install python3-numpy";
  return fmt::format("blender exited {}{}\n{}", r.exit_code, hint, r.out);
}

json read_json(const std::string& p) {
  return json::parse(slurp(p));
}

glm::dvec3 vec3(const json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}

double srgb_to_linear(double c) {
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

// Where the segment from p along d (unit) first enters the axis-aligned box [lo, hi], if at all.
bool ray_hits_box(glm::dvec3 p, glm::dvec3 d, glm::dvec3 lo, glm::dvec3 hi) {
  double t0 = 0, t1 = 1e30;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (p[a] < lo[a] || p[a] > hi[a]) return false;
      continue;
    }
    double ta = (lo[a] - p[a]) / d[a], tb = (hi[a] - p[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1;
}

// The glTF's KHR_lights_punctual light of the given type.
const json* gltf_light(const json& gltf, const std::string& type) {
  for (const json& l : gltf["extensions"]["KHR_lights_punctual"]["lights"])
    if (l.value("type", "") == type) return &l;
  return nullptr;
}

}  // namespace

// The exporter's unit conversion, for each lighting mode, as export_room.py's header states it:
// a sun of strength S W/m² and a point lamp of power P W land in the glTF as
// SPEC: 683·S lux, 683·P/(4π) cd;  COMPAT: S, P/(4π);  RAW: S, P.
TEST(Blender, ExporterLightUnits) {
  std::optional<std::string> blender = find_on_path("blender");
  if (!blender) GTEST_SKIP() << "blender not installed: apt-get install blender";
  const double S = 3.0, P = 200.0;  // export_room.py's SUN_STRENGTH and POINT_POWER
  struct Mode {
    const char* name;
    double sun, point;
  };
  const Mode modes[] = {{"SPEC", kWattsToLumens * S, kWattsToLumens * P / (4 * kPi)},
                        {"COMPAT", S, P / (4 * kPi)},
                        {"RAW", S, P}};
  for (const Mode& m : modes) {
    SCOPED_TRACE(m.name);
    std::string dir = temp_dir(std::string("blender-units-") + m.name);
    RunResult r = export_room(*blender, dir, m.name);
    ASSERT_EQ(r.exit_code, 0) << export_failure(r);
    json g = read_json(dir + "/room.gltf");
    const json* sun = gltf_light(g, "directional");
    const json* point = gltf_light(g, "point");
    ASSERT_TRUE(sun && point) << g["extensions"].dump();
    EXPECT_NEAR(sun->at("intensity").get<double>(), m.sun, 1e-9 * m.sun);
    EXPECT_NEAR(point->at("intensity").get<double>(), m.point, 1e-9 * m.point);
    json e = read_json(dir + "/room.expect.json");
    EXPECT_NEAR(e["sun"]["gltf_intensity"].get<double>(), m.sun, 1e-9 * m.sun);
    EXPECT_NEAR(e["point"]["gltf_intensity"].get<double>(), m.point, 1e-9 * m.point);
  }
}

TEST(Blender, ExportedRoomBakesWithItsOwnLights) {
  std::optional<std::string> blender = find_on_path("blender");
  if (!blender) GTEST_SKIP() << "blender not installed: apt-get install blender";
  const std::string dir = temp_dir("blender-room");
  const std::string gltf_path = dir + "/room.gltf", out = dir + "/bake";

  // 1. Export: the default (standard, SPEC) lighting mode, as a user would.
  RunResult ex = export_room(*blender, dir);
  ASSERT_EQ(ex.exit_code, 0) << export_failure(ex);
  ASSERT_TRUE(fs::exists(gltf_path)) << ex.out;
  const json e = read_json(dir + "/room.expect.json");
  const std::string camera = e["camera"]["name"];

  // 2. The file as Blender wrote it.
  const json g = read_json(gltf_path);
  EXPECT_NE(g["asset"].value("generator", "").find("Khronos glTF Blender I/O"), std::string::npos)
      << g["asset"].dump();
  const json req = g.value("extensionsRequired", json::array());
  EXPECT_NE(std::find(req.begin(), req.end(), "KHR_lights_punctual"), req.end()) << req.dump();
  ASSERT_TRUE(g.contains("cameras") && !g["cameras"].empty());
  bool camera_node = false;
  for (const json& n : g["nodes"])
    camera_node |= n.contains("camera") && n.value("name", "") == camera;
  EXPECT_TRUE(camera_node) << "no node named " << camera << " with a camera";
  bool textured = false;
  for (const json& m : g["materials"]) {
    if (!m.contains("pbrMetallicRoughness") ||
        !m["pbrMetallicRoughness"].contains("baseColorTexture"))
      continue;
    int t = m["pbrMetallicRoughness"]["baseColorTexture"]["index"];
    int src = g["textures"].at(t)["source"];
    std::string uri = g["images"].at(src).value("uri", "");
    EXPECT_TRUE(fs::exists(dir + "/" + uri)) << uri;
    textured = true;
  }
  EXPECT_TRUE(textured) << "no material with a base colour texture";
  const json* gsun = gltf_light(g, "directional");
  const json* gpoint = gltf_light(g, "point");
  ASSERT_TRUE(gsun && gpoint) << g["extensions"].dump();
  EXPECT_NEAR(gsun->at("intensity").get<double>(), e["sun"]["gltf_intensity"].get<double>(), 1e-6);
  EXPECT_NEAR(gpoint->at("intensity").get<double>(), e["point"]["gltf_intensity"].get<double>(),
              1e-6);

  // 3. The bake, with the file's own lights held out.
  RunResult r = run_tool("pano-bake", {gltf_path, "-o", out, "--size", "128x32", "--grid",
                                       "latlong:4x8", "--lights", "scene", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  BakeManifest m = read_manifest(out);
  EXPECT_EQ(m.camera, camera);
  glm::dvec3 cam_pos = vec3(e["camera"]["position"]);
  EXPECT_LT(glm::length(m.eye - cam_pos), 1e-5) << m.eye.x << "," << m.eye.y << "," << m.eye.z;
  EXPECT_EQ(m.heldout_count, 2);

  // Both lamps are held-out lights, in glTF's frame, their intensities converted from the
  // extension's units: lux/π (directional), candela/π (point).
  const json hj = read_json(out + "/heldout/heldout.json");
  ASSERT_EQ(hj["lights"].size(), 2u) << hj.dump(1);
  ASSERT_EQ(hj["files"].size(), 2u) << hj.dump(1);
  int sun_i = -1, point_i = -1;
  for (int i = 0; i < 2; ++i) {
    const json& l = hj["lights"][i];
    if (l.value("type", "") == "directional") sun_i = i;
    if (l.value("type", "") == "point") point_i = i;
  }
  ASSERT_GE(sun_i, 0) << hj.dump(1);
  ASSERT_GE(point_i, 0) << hj.dump(1);
  const json& hsun = hj["lights"][sun_i];
  const json& hpoint = hj["lights"][point_i];
  const glm::dvec3 L = glm::normalize(vec3(e["sun"]["toward_light"]));
  EXPECT_LT(glm::length(vec3(hsun["direction"]) - L), 1e-5) << hsun.dump();
  EXPECT_LT(glm::length(vec3(hpoint["position"]) - vec3(e["point"]["position"])), 1e-5)
      << hpoint.dump();
  // pano-bake's default photometric units: 683 lm/W (scene.hpp SceneLight).
  const double sun_int = e["sun"]["gltf_intensity"].get<double>() / (683 * kPi);
  const double point_int = e["point"]["gltf_intensity"].get<double>() / (683 * kPi);
  EXPECT_NEAR(hsun["intensity"].get<double>(), sun_int, 1e-6 * sun_int) << hsun.dump();
  EXPECT_NEAR(hpoint["intensity"].get<double>(), point_int, 1e-6 * point_int) << hpoint.dump();
  EXPECT_EQ(hpoint.value("falloff", ""), "inverse-square") << hpoint.dump();
  // Named after the lamps (pano-bake writes "scene:<name>").
  EXPECT_NE(hsun.value("name", "").find(e["sun"]["name"].get<std::string>()), std::string::npos)
      << hsun.dump();
  EXPECT_NE(hpoint.value("name", "").find(e["point"]["name"].get<std::string>()), std::string::npos)
      << hpoint.dump();
  for (const json& c : {hsun["color"], hpoint["color"]})
    EXPECT_LT(glm::length(vec3(c) - glm::dvec3(1.0)), 1e-6) << c.dump();

  // 4. The renders. Floor pixels: hit, P.y = 0, normal +Y.
  Image pts = read_image(out + "/points.exr");
  Image nrm = read_image(out + "/normals.exr");
  Image alb = read_image(out + "/albedo.exr");
  Image sun_img = read_image(out + "/" + hj["files"][sun_i].get<std::string>());
  Image point_img = read_image(out + "/" + hj["files"][point_i].get<std::string>());
  ASSERT_EQ(pts.npixels(), size_t(128 * 32));
  ASSERT_EQ(sun_img.npixels(), pts.npixels());
  const int cpx = pts.channel_index("P.X"), ca = pts.channel_index("A"),
            cny = nrm.channel_index("N.Y");
  ASSERT_TRUE(cpx >= 0 && ca >= 0 && cny >= 0);

  const double half = e["room_half"], top = e["wall_height"], box_half = e["box_half"];
  const glm::dvec3 box_c = vec3(e["box_centre"]);
  const double margin = 0.15;  // stay clear of shadow edges (pixel footprint, offsets)
  const glm::dvec3 grow(box_half + margin);
  const std::vector<double> lin[2] = {
      {srgb_to_linear(e["checker"]["srgb8"][0][0].get<double>() / 255),
       srgb_to_linear(e["checker"]["srgb8"][0][1].get<double>() / 255),
       srgb_to_linear(e["checker"]["srgb8"][0][2].get<double>() / 255)},
      {srgb_to_linear(e["checker"]["srgb8"][1][0].get<double>() / 255),
       srgb_to_linear(e["checker"]["srgb8"][1][1].get<double>() / 255),
       srgb_to_linear(e["checker"]["srgb8"][1][2].get<double>() / 255)}};

  size_t hits = 0, floor = 0, lit = 0, shadowed = 0, lit_ok = 0, near_colour[2] = {0, 0};
  size_t point_lit = 0;
  double lit_sum = 0, shadow_sum = 0, worst_ratio = 1;
  for (size_t i = 0; i < pts.npixels(); ++i) {
    const float* p = &pts.data[i * pts.nch()];
    if (p[ca] <= 0) continue;
    ++hits;
    const float* pv = &point_img.data[i * 3];
    point_lit += (pv[0] + pv[1] + pv[2]) > 0;
    glm::dvec3 P(p[cpx], p[cpx + 1], p[cpx + 2]);
    if (std::abs(P.y) > 1e-3 || nrm.data[i * nrm.nch() + cny] < 0.99) continue;
    ++floor;
    const float* a = &alb.data[i * 3];
    for (int c = 0; c < 2; ++c)
      near_colour[c] += std::abs(a[0] - lin[c][0]) < 0.02 && std::abs(a[1] - lin[c][1]) < 0.02 &&
                        std::abs(a[2] - lin[c][2]) < 0.02;
    // Open roof: the sun reaches P when the ray toward it leaves through the top inside the
    // walls and misses the box.
    glm::dvec3 at_top = P + L * (top / L.y);
    bool through_top = std::abs(at_top.x) < half - margin && std::abs(at_top.z) < half - margin;
    bool blocked_by_wall = std::abs(at_top.x) > half + margin || std::abs(at_top.z) > half + margin;
    bool near_box = ray_hits_box(P, L, box_c - grow, box_c + grow);
    const float* s = &sun_img.data[i * 3];
    double value = double(s[0]) + s[1] + s[2];
    if (through_top && !near_box) {
      ++lit;
      lit_sum += value;
      // Lambertian: value = albedo · intensity · cos θ (DESIGN.md), plus a little
      // dielectric specular.
      double ratio = value / ((double(a[0]) + a[1] + a[2]) * sun_int * L.y);
      worst_ratio = std::abs(ratio - 1) > std::abs(worst_ratio - 1) ? ratio : worst_ratio;
      lit_ok += ratio > 0.85 && ratio < 1.2;
    } else if (blocked_by_wall) {
      ++shadowed;
      shadow_sum += value;
    }
  }
  // Most of what the camera sees is the room (only the sky above the walls is missed).
  EXPECT_GT(hits, pts.npixels() * 3 / 4);
  EXPECT_GT(floor, 200u);
  // The sun: lit floor where it comes in over the walls, at the expected value.
  EXPECT_GT(lit, 100u) << "floor " << floor;
  EXPECT_EQ(lit_ok, lit) << "worst value / (albedo * intensity * cos) = " << worst_ratio;
  EXPECT_GT(shadowed, 20u);
  if (lit > 0 && shadowed > 0) {
    EXPECT_LT(shadow_sum / shadowed, 0.2 * lit_sum / lit) << "the walls' shadow is not dark";
  }
  // The point lamp lights most of the room.
  EXPECT_GT(point_lit, hits / 2);
  // The checker texture was used: the floor's albedo shows both of its colours.
  EXPECT_GT(near_colour[0], floor / 5) << "checker colour A";
  EXPECT_GT(near_colour[1], floor / 5) << "checker colour B";
  EXPECT_GT(near_colour[0] + near_colour[1], floor * 8 / 10);
}
