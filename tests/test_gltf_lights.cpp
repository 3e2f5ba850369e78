// KHR_lights_punctual: a file's directional, point and spot lights are read in world space
// and converted to the project's units (scene.hpp SceneLight: intensity = lux/(683π) or cd/(683π);
// value/π when unitless), and
// `--lights scene` renders them as held-out truth that matches the closed form on a white
// Lambertian floor: ρ·cosθ·I/(π d²) for a point light, times the extension's cone for a spot,
// ρ·cosθ·E/π for the sun. Bad light definitions are refused naming the JSON path.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "panorelight/bake/manifest.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/scene/scene.hpp"
#include "testutil.hpp"

using namespace pano;
using namespace pano::test;
namespace fs = std::filesystem;

namespace {

const double kPi = std::numbers::pi;

std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    uint32_t v = uint32_t(uint8_t(in[i])) << 16 | uint32_t(uint8_t(in[i + 1])) << 8 |
                 uint32_t(uint8_t(in[i + 2]));
    for (int s = 18; s >= 0; s -= 6) out += t[(v >> s) & 63];
  }
  if (i + 1 == in.size()) {
    uint32_t v = uint32_t(uint8_t(in[i])) << 16;
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == in.size()) {
    uint32_t v = uint32_t(uint8_t(in[i])) << 16 | uint32_t(uint8_t(in[i + 1])) << 8;
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += t[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

template <class T>
void append(std::string& b, std::initializer_list<T> v) {
  for (T x : v) b.append(reinterpret_cast<const char*>(&x), sizeof(T));
}

// A 20 m x 20 m white Lambertian floor at y = 0 (normal +Y), a camera at (0, 1, 0), and the
// lights given as KHR_lights_punctual light objects on nodes with the given extra node fields.
json floor_scene(const json& lights, const json& light_nodes) {
  std::string b;
  append<float>(b, {-10, 0, -10, -10, 0, 10, 10, 0, 10, 10, 0, -10});  // POSITION
  append<float>(b, {0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0});              // NORMAL
  append<uint16_t>(b, {0, 1, 2, 0, 2, 3});
  json j = json::parse(R"({
    "asset": {"version": "2.0"},
    "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_specular"],
    "extensionsRequired": ["KHR_lights_punctual"],
    "accessors": [
      {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
       "min": [-10, 0, -10], "max": [10, 0, 10]},
      {"bufferView": 0, "byteOffset": 48, "componentType": 5126, "count": 4, "type": "VEC3"},
      {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"}],
    "bufferViews": [{"buffer": 0, "byteLength": 96}, {"buffer": 0, "byteOffset": 96, "byteLength": 12}],
    "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1], "metallicFactor": 0,
                   "roughnessFactor": 1},
                   "extensions": {"KHR_materials_specular": {"specularFactor": 0}}}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2,
                                "material": 0}]}],
    "cameras": [{"type": "perspective", "perspective": {"yfov": 1, "znear": 0.01}}]
  })");
  j["buffers"] = json::array(
      {{{"byteLength", b.size()}, {"uri", "data:application/octet-stream;base64," + base64(b)}}});
  json nodes =
      json::array({{{"mesh", 0}}, {{"name", "cam"}, {"camera", 0}, {"translation", {0, 1, 0}}}});
  json roots = json::array({0, 1});
  for (size_t i = 0; i < light_nodes.size(); ++i) {
    json n = light_nodes[i];
    n["extensions"]["KHR_lights_punctual"]["light"] = int(i);
    roots.push_back(nodes.size());
    nodes.push_back(n);
  }
  j["nodes"] = nodes;
  j["scenes"] = json::array({{{"nodes", roots}}});
  j["scene"] = 0;
  j["extensions"]["KHR_lights_punctual"]["lights"] = lights;
  return j;
}

// Quaternion (x, y, z, w) of a rotation by -90° about X: local -Z → world -Y.
const json kDown = {-0.7071067811865476, 0, 0, 0.7071067811865476};

json three_lights() {
  return json::array(
      {{{"type", "directional"}, {"name", "sun"}, {"intensity", 3.0}, {"color", {1, 0.5, 0.25}}},
       {{"type", "point"}, {"intensity", 8.0}},
       {{"type", "spot"},
        {"name", "lamp"},
        {"intensity", 20.0},
        {"spot", {{"innerConeAngle", 0.3}, {"outerConeAngle", 0.6}}}}});
}

json three_nodes() {
  // The sun: rotated -60° about X, so it shines along (0, -sin60, -cos60)... toward the light
  // is the node's world +Z = (0, sin60, cos60).
  const double a = -kPi / 6;  // half of -60°
  return json::array({{{"rotation", {std::sin(a), 0, 0, std::cos(a)}}},
                      {{"name", "bulb"}, {"translation", {1, 2, -1}}},
                      {{"translation", {-2, 3, 1}}, {"rotation", kDown}}});
}

std::string write_scene(const std::string& dir, const json& j) {
  fs::create_directories(dir);
  std::string p = dir + "/floor.gltf";
  std::ofstream(p) << j.dump(1);
  return p;
}

}  // namespace

TEST(GltfLights, ReadInWorldSpaceAndProjectUnits) {
  Scene s =
      load_scene(write_scene(temp_dir("khr_read"), floor_scene(three_lights(), three_nodes())));
  ASSERT_EQ(s.lights.size(), 3u);
  EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
  const Light& sun = s.lights[0].light;
  EXPECT_EQ(s.lights[0].name, "sun");
  EXPECT_EQ(sun.type, LightType::Directional);
  EXPECT_NEAR(sun.direction.x, 0, 1e-12);
  EXPECT_NEAR(sun.direction.y, std::sin(kPi / 3), 1e-12);
  EXPECT_NEAR(sun.direction.z, std::cos(kPi / 3), 1e-12);
  EXPECT_NEAR(sun.intensity, 3.0 / (683 * kPi), 1e-15);  // lux at 683 lm/W
  EXPECT_EQ(sun.color, glm::dvec3(1, 0.5, 0.25));
  const SceneLight& bulb = s.lights[1];
  EXPECT_EQ(bulb.name, "bulb");  // the node's name when the light has none
  EXPECT_EQ(bulb.light.type, LightType::Point);
  EXPECT_FALSE(bulb.light.spot);
  EXPECT_EQ(bulb.light.position, glm::dvec3(1, 2, -1));
  EXPECT_NEAR(bulb.light.intensity, 8.0 / (683 * kPi), 1e-15);  // candela at 683 lm/W
  LoadOptions unitless;
  unitless.light_units = LightUnits::Unitless;
  Scene su = load_scene(
      write_scene(temp_dir("khr_read_u"), floor_scene(three_lights(), three_nodes())), unitless);
  EXPECT_NEAR(su.lights[0].light.intensity, 3.0 / kPi, 1e-15);
  EXPECT_NEAR(su.lights[2].light.intensity, 20.0 / kPi, 1e-15);
  EXPECT_EQ(bulb.light.falloff, Falloff::InverseSquare);
  EXPECT_EQ(bulb.light.range, 0.0);
  const Light& lamp = s.lights[2].light;
  EXPECT_TRUE(lamp.spot);
  EXPECT_NEAR(lamp.cone.axis.y, -1, 1e-12);
  EXPECT_NEAR(glm::length(lamp.cone.axis - glm::dvec3(0, -1, 0)), 0, 1e-12);
  EXPECT_EQ(lamp.cone.inner, 0.3);
  EXPECT_EQ(lamp.cone.outer, 0.6);
  // A scene without the extension has no lights.
  EXPECT_TRUE(load_scene(data_path("good/triangle.gltf")).lights.empty());
}

TEST(GltfLights, BakeScenesLightsMatchClosedForms) {
  const std::string d = temp_dir("khr_bake");
  const std::string scene = write_scene(d, floor_scene(three_lights(), three_nodes()));
  const std::string extra = d + "/extra.json";
  std::ofstream(extra) << R"({"lights": [{"type": "directional", "direction": [0, 1, 0]}]})";
  RunResult r = run_tool("pano-bake", {scene, "-o", d + "/bake", "--mapping", "equirect", "--size",
                                       "256x128", "--grid", "latlong:2x4", "--lights", "scene",
                                       "--lights", extra, "--light-units", "unitless", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  json hj = read_json_file(d + "/bake/heldout/heldout.json");
  ASSERT_EQ(hj["lights"].size(), 4u);
  EXPECT_EQ(hj["lights"][0]["name"], "scene:sun");
  EXPECT_EQ(hj["lights"][2]["type"], "spot");
  EXPECT_FALSE(hj["lights"][3].contains("name"));
  EXPECT_EQ(hj["lights_file"], json::array({"scene", extra}));
  BakeManifest m = read_manifest(d + "/bake");
  EXPECT_EQ(m.heldout_count, 4);
  EXPECT_EQ(m.camera, "cam");

  Image pts = read_image(d + "/bake/points.exr");
  const int ia = pts.channel_index("A"), ix = pts.channel_index("P.X"),
            iy = pts.channel_index("P.Y"), iz = pts.channel_index("P.Z");
  std::vector<Image> truth;
  for (int i = 0; i < 4; ++i) truth.push_back(read_image(d + "/bake/" + heldout_name(size_t(i))));
  LoadOptions unitless;
  unitless.light_units = LightUnits::Unitless;
  Scene s = load_scene(scene, unitless);
  EXPECT_EQ(m.params["khr_light_units"], "unitless");
  size_t floor_pixels = 0, in_cone = 0, in_penumbra = 0, outside = 0;
  for (size_t p = 0; p < pts.npixels(); ++p) {
    const float* v = &pts.data[p * pts.nch()];
    if (v[ia] <= 0.5f) continue;
    ++floor_pixels;
    const glm::dvec3 P(v[ix], v[iy], v[iz]);
    for (int i = 0; i < 3; ++i) {
      const Light& l = s.lights[size_t(i)].light;
      double want[3];
      if (l.type == LightType::Directional) {
        for (int c = 0; c < 3; ++c) want[c] = l.intensity * l.color[c] * l.direction.y;
      } else {
        glm::dvec3 to = l.position - P;
        double dist = glm::length(to);
        double cosv = to.y / dist;
        for (int c = 0; c < 3; ++c) want[c] = l.scale_toward(to, dist) * l.color[c] * cosv;
        if (l.spot) {
          double cd = -glm::dot(l.cone.axis, to) / dist;
          if (cd > std::cos(0.3) + 1e-3) {
            ++in_cone;
          } else if (cd < std::cos(0.6) - 1e-3) {
            ++outside;
            ASSERT_EQ(truth[size_t(i)].data[p * 3], 0.0f) << p;
          } else {
            ++in_penumbra;
          }
        }
      }
      for (int c = 0; c < 3; ++c)  // float shading: 1e-4 relative
        ASSERT_NEAR(truth[size_t(i)].data[p * 3 + c], want[c], 1e-4 * std::abs(want[c]) + 1e-6)
            << "light " << i << " pixel " << p << " channel " << c;
    }
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(truth[3].data[p * 3 + c], 1.0, 1e-4);  // extra.json
  }
  EXPECT_GT(floor_pixels, 10000u);
  EXPECT_GT(in_cone, 100u);
  EXPECT_GT(in_penumbra, 100u);
  EXPECT_GT(outside, 1000u);
  // Without a KHR light, --lights scene is bad input naming the file.
  RunResult none = run_tool(
      "pano-bake", {data_path("good/triangle.gltf"), "-o", d + "/b2", "--lights", "scene", "-q"});
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("--lights scene: the file has no KHR_lights_punctual lights"),
            std::string::npos)
      << none.err;
}

TEST(GltfLights, BadLightsRefusedByJsonPath) {
  struct Case {
    json light, node;
    std::string message;
  };
  const json at = json::object();
  const std::vector<Case> cases = {
      {{{"type", "area"}}, at, "KHR_lights_punctual.lights[0].type: 'area' is not"},
      {{{"type", "point"}, {"intensity", -1}}, at, "lights[0].intensity: must be finite and ≥ 0"},
      {{{"type", "point"}, {"color", {1, -1, 0}}}, at, "lights[0].color: components must be"},
      {{{"type", "spot"}, {"spot", {{"innerConeAngle", 0.7}, {"outerConeAngle", 0.6}}}},
       at,
       "lights[0].spot: spot cone angles inner 0.7 and outer 0.6"},
      {{{"type", "spot"}, {"spot", {{"outerConeAngle", 2.0}}}}, at, "outer 2 must satisfy"},
      {{{"type", "directional"}}, {{"scale", {0, 0, 0}}}, "collapses the light's direction"},
  };
  const std::string d = temp_dir("khr_bad");
  for (size_t i = 0; i < cases.size(); ++i) {
    const std::string dir = d + "/" + std::to_string(i);
    std::string f =
        write_scene(dir, floor_scene(json::array({cases[i].light}), json::array({cases[i].node})));
    try {
      load_scene(f);
      ADD_FAILURE() << "case " << i << " loaded";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), Exit::BadInput);
      EXPECT_NE(std::string(e.what()).find(cases[i].message), std::string::npos)
          << "case " << i << ": " << e.what();
    }
  }
  // A node naming a light that does not exist.
  json j = floor_scene(json::array(), json::array({json::object()}));
  try {
    load_scene(write_scene(d + "/missing", j));
    ADD_FAILURE() << "light index out of range loaded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "nodes[2].extensions.KHR_lights_punctual.light: light 0 out of range (0 lights)"),
              std::string::npos)
        << e.what();
  }
}
