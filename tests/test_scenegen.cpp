// pano-scenegen: the committed attic never drifts from its generator; the generated courtyard
// is deterministic and large; every scene parses, has the triangle and vertex counts its
// definition gives, and loads through pano::load_scene; bad options are refused with exit 1
// and unwritable outputs with exit 3.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "panorelight/bake/raytrace.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/scene/scene.hpp"
#include "testutil.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using pano::test::exited_ok;
using pano::test::run_tool;
using pano::test::temp_dir;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  EXPECT_TRUE(f.good()) << "cannot read " << path;
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// The JSON of a .gltf, or of a .glb's first chunk (after checking the GLB header).
json gltf_json(const std::string& path) {
  std::string bytes = slurp(path);
  if (fs::path(path).extension() != ".glb") return json::parse(bytes);
  EXPECT_GE(bytes.size(), 20u);
  uint32_t head[5];
  std::memcpy(head, bytes.data(), 20);
  EXPECT_EQ(head[0], 0x46546C67u);  // "glTF"
  EXPECT_EQ(head[1], 2u);
  EXPECT_EQ(head[2], bytes.size());
  EXPECT_EQ(head[4], 0x4E4F534Au);  // "JSON"
  return json::parse(bytes.substr(20, head[3]));
}

// Triangles drawn: index counts / 3 of every primitive, once per node using its mesh.
size_t triangles(const json& g) {
  size_t n = 0;
  for (const auto& node : g["nodes"]) {
    if (!node.contains("mesh")) continue;
    for (const auto& prim : g["meshes"][node["mesh"].get<int>()]["primitives"]) {
      EXPECT_EQ(prim.value("mode", 4), 4);
      n += g["accessors"][prim["indices"].get<int>()]["count"].get<size_t>() / 3;
    }
  }
  return n;
}

size_t vertices_of_mesh(const json& g, int mesh) {
  size_t n = 0;
  for (const auto& prim : g["meshes"][mesh]["primitives"])
    n += g["accessors"][prim["attributes"]["POSITION"].get<int>()]["count"].get<size_t>();
  return n;
}

const json* camera_node(const json& g, const std::string& name) {
  for (const auto& n : g["nodes"])
    if (n.value("name", "") == name && n.contains("camera")) return &n;
  return nullptr;
}

// For ASSERT_TRUE(generate(...)): a failed generator run stops the test.
::testing::AssertionResult generate(const std::vector<std::string>& args) {
  return exited_ok(run_tool("pano-scenegen", args), "pano-scenegen");
}

}  // namespace

// The committed scenes/attic/ is exactly what the generator writes today. On failure, after an
// intended generator change: pano-scenegen attic -o scenes/attic/attic.gltf
TEST(Scenegen, AtticMatchesCommittedFiles) {
  const std::string dir = temp_dir("scenegen-attic");
  ASSERT_TRUE(generate({"-q", "attic", "-o", dir + "/attic.gltf"}));
  const fs::path committed = fs::path(PANO_SOURCE_DIR) / "scenes" / "attic";
  std::set<std::string> made, kept;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) made.insert(fs::relative(e.path(), dir).string());
  for (const auto& e : fs::recursive_directory_iterator(committed))
    if (e.is_regular_file()) kept.insert(fs::relative(e.path(), committed).string());
  EXPECT_EQ(made, kept);
  size_t total = 0;
  for (const auto& f : made) {
    std::string a = slurp(dir + "/" + f), b = slurp((committed / f).string());
    total += b.size();
    EXPECT_TRUE(a == b) << f << " differs from the committed file; regenerate with "
                        << "pano-scenegen attic -o scenes/attic/attic.gltf";
  }
  EXPECT_LT(total, 2u << 20);  // the brief: well under 2 MB
  EXPECT_GT(total, 100u << 10);
}

TEST(Scenegen, AtticHasTheRequiredFeatures) {
  const std::string path = std::string(PANO_SOURCE_DIR) + "/scenes/attic/attic.gltf";
  json g = gltf_json(path);
  size_t tris = triangles(g);
  EXPECT_GE(tris, 3000u);
  EXPECT_LE(tris, 50000u);
  const json* cam = camera_node(g, "viewpoint");
  ASSERT_NE(cam, nullptr);
  EXPECT_DOUBLE_EQ((*cam)["translation"][1].get<double>(), 1.6);  // head height
  std::set<std::string> ext(g["extensionsUsed"].begin(), g["extensionsUsed"].end());
  EXPECT_TRUE(ext.count("KHR_materials_specular"));
  EXPECT_TRUE(ext.count("KHR_materials_emissive_strength"));
  int mask = 0, glossy = 0, metal = 0, emissive = 0, textured = 0;
  for (const auto& m : g["materials"]) {
    const auto& pbr = m["pbrMetallicRoughness"];
    if (m.value("alphaMode", "") == "MASK") ++mask;
    double r = pbr.value("roughnessFactor", 1.0);
    if (r >= 0.2 && r <= 0.4) ++glossy;
    if (pbr.value("metallicFactor", 1.0) == 1.0) ++metal;
    if (m.contains("emissiveFactor") && m["extensions"].contains("KHR_materials_emissive_strength"))
      ++emissive;
    if (pbr.contains("baseColorTexture")) ++textured;
  }
  EXPECT_GE(mask, 1);
  EXPECT_GE(glossy, 2);
  EXPECT_GE(metal, 1);
  EXPECT_GE(emissive, 1);
  EXPECT_GE(textured, 4);
  EXPECT_EQ(g["images"].size(), 6u);

  pano::Scene s = pano::load_scene(path);
  EXPECT_EQ(s.triangles.size(), tris);
  ASSERT_FALSE(s.cameras.empty());
  EXPECT_EQ(s.cameras[0].name, "viewpoint");
  EXPECT_NEAR(s.cameras[0].position.x, 0.0, 1e-9);
  EXPECT_NEAR(s.cameras[0].position.y, 1.6, 1e-9);
  EXPECT_NEAR(s.cameras[0].position.z, 0.8, 1e-9);
  // Room about 6 x 3 x 8 m (walls, roof overhangs and slabs add up to 0.6 m).
  EXPECT_NEAR(s.bounds_max.x - s.bounds_min.x, 6.0, 1.2);
  EXPECT_NEAR(s.bounds_max.y - s.bounds_min.y, 3.2, 0.3);
  EXPECT_NEAR(s.bounds_max.z - s.bounds_min.z, 8.0, 1.2);
  bool found_mask = false, found_spec = false;
  for (const auto& m : s.materials) {
    if (m.alpha_mode == pano::AlphaMode::Mask && m.base_color_texture.texture >= 0)
      found_mask = true;
    if (m.name == "varnished_wood") {
      found_spec = true;
      EXPECT_FLOAT_EQ(m.specular_factor, 0.8f);
    }
    if (m.name == "lamp_bulb") {
      EXPECT_FLOAT_EQ(m.emissive_strength, 20.0f);
    }
  }
  EXPECT_TRUE(found_mask);
  EXPECT_TRUE(found_spec);
}

// The bake lights the attic with directional lights from the whole sphere: through its
// openings (windows, door, skylights, floor hatch) nearly every direction must light some
// surface seen from the viewpoint. Coarse: 64 x 32 view directions, 128 Fibonacci lights.
TEST(Scenegen, AtticIsLitFromManyDirections) {
  pano::Scene s = pano::load_scene(std::string(PANO_SOURCE_DIR) + "/scenes/attic/attic.gltf");
  pano::RayTracer rt(s);
  const glm::vec3 eye(s.cameras.at(0).position);
  const int NL = 128, W = 64, H = 32;
  std::vector<glm::vec3> L(NL);
  for (int i = 0; i < NL; ++i) {
    double z = 1 - (2.0 * i + 1) / NL, r = std::sqrt(1 - z * z), ph = i * 2.399963229728653;
    L[i] = glm::vec3(r * std::cos(ph), r * std::sin(ph), z);
  }
  std::vector<int> reach(NL, 0);
  int escaped = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      double phi = 2 * M_PI * (x + 0.5) / W - M_PI, e = M_PI / 2 - M_PI * (y + 0.5) / H;
      glm::vec3 V(std::sin(phi) * std::cos(e), std::sin(e), -std::cos(phi) * std::cos(e));
      pano::Hit h = rt.intersect(eye, V);
      if (!h.valid()) {
        ++escaped;  // seen through an opening
        continue;
      }
      glm::vec3 n = glm::normalize(h.ng);
      if (glm::dot(n, V) > 0) n = -n;
      glm::vec3 P = eye + V * h.t + n * 1e-4f;
      for (int i = 0; i < NL; ++i)
        if (glm::dot(n, L[i]) > 0 && !rt.occluded(P, L[i], 0.0f, 1e30f)) ++reach[i];
    }
  int lit = 0, below = 0, below_lit = 0;
  for (int i = 0; i < NL; ++i) {
    lit += reach[i] > 0;
    if (L[i].y < -0.2f) {
      ++below;
      below_lit += reach[i] > 0;
    }
  }
  EXPECT_GE(lit, NL * 9 / 10);          // measured: all 128
  EXPECT_GE(below_lit, below * 3 / 4);  // light from below: the hatch; measured: all
  // The shell is closed apart from its openings: a small part of the view sees the sky.
  EXPECT_GT(escaped, 0);
  EXPECT_LT(escaped, W * H / 10);
}

// UV sphere with S segments: (S+1)(S/2+1) vertices (seam and poles duplicated for UVs) and
// 2*S*(S/2-1) triangles; every vertex at distance R from the centre with normal (p-c)/R.
TEST(Scenegen, SphereCountsAndAnalyticNormals) {
  const std::string dir = temp_dir("scenegen-sphere");
  for (int S : {4, 16, 64}) {
    const std::string out = dir + "/s" + std::to_string(S) + ".gltf";
    ASSERT_TRUE(
        generate({"-q", "sphere", "-o", out, "--radius", "0.5", "--center", "1,2,-3", "--segments",
                  std::to_string(S), "--albedo", "0.5", "--lambert", "--camera", "0,2,0"}));
    json g = gltf_json(out);
    EXPECT_EQ(triangles(g), size_t(2 * S * (S / 2 - 1))) << S;
    EXPECT_EQ(vertices_of_mesh(g, 0), size_t((S + 1) * (S / 2 + 1))) << S;
    const json& m = g["materials"][0];
    EXPECT_EQ(m["extensions"]["KHR_materials_specular"]["specularFactor"], 0.0);
    EXPECT_EQ(m["pbrMetallicRoughness"]["baseColorFactor"], json({0.5, 0.5, 0.5, 1.0}));
    EXPECT_EQ(m["pbrMetallicRoughness"]["roughnessFactor"], 1.0);
    EXPECT_EQ(m["pbrMetallicRoughness"]["metallicFactor"], 0.0);
    ASSERT_NE(camera_node(g, "viewpoint"), nullptr);

    pano::Scene s = pano::load_scene(out);
    ASSERT_EQ(s.triangles.size(), size_t(2 * S * (S / 2 - 1)));
    const glm::dvec3 c(1, 2, -3);
    double worst_r = 0, worst_n = 0;
    for (size_t i = 0; i < s.positions.size(); ++i) {
      glm::dvec3 p(s.positions[i]), n(s.normals[i]);
      worst_r = std::max(worst_r, std::abs(glm::length(p - c) - 0.5));
      worst_n = std::max(worst_n, glm::length(n - (p - c) / 0.5));
    }
    // Float storage: positions within a few ulps of |p| <= 3.6 (~1e-6), normals ~1e-6.
    EXPECT_LT(worst_r, 2e-6) << S;
    EXPECT_LT(worst_n, 1e-5) << S;
    // Front faces point outward: the geometric normal agrees with the vertex normals.
    for (const auto& t : s.triangles) {
      glm::dvec3 a(s.positions[t.x]), b(s.positions[t.y]), d(s.positions[t.z]);
      EXPECT_GT(glm::dot(glm::cross(b - a, d - a), (a + b + d) / 3.0 - c), 0.0);
    }
    ASSERT_EQ(s.cameras.size(), 1u);
    EXPECT_EQ(s.cameras[0].name, "viewpoint");
  }
}

TEST(Scenegen, SphereAsGlbParsesAndLoads) {
  const std::string dir = temp_dir("scenegen-glb");
  ASSERT_TRUE(generate({"-q", "sphere", "-o", dir + "/s.glb", "--segments", "8"}));
  json g = gltf_json(dir + "/s.glb");
  EXPECT_EQ(triangles(g), 2u * 8 * 3);
  EXPECT_FALSE(g["buffers"][0].contains("uri"));
  EXPECT_EQ(pano::load_scene(dir + "/s.glb").triangles.size(), 48u);
  // Same arguments, same bytes.
  fs::create_directories(dir + "/again");
  ASSERT_TRUE(generate({"-q", "sphere", "-o", dir + "/again/s.glb", "--segments", "8"}));
  EXPECT_TRUE(slurp(dir + "/s.glb") == slurp(dir + "/again/s.glb"));
}

TEST(Scenegen, SpherePlane) {
  const std::string dir = temp_dir("scenegen-sp");
  const std::string out = dir + "/sp.gltf";
  ASSERT_TRUE(generate({"-q",
                        "sphere-plane",
                        "-o",
                        out,
                        "--segments",
                        "32",
                        "--radius",
                        "1",
                        "--center",
                        "0,2,0",
                        "--plane-size",
                        "10",
                        "--plane-height",
                        "0.5",
                        "--lambert",
                        "--plane-lambert",
                        "--plane-albedo",
                        "0.25",
                        "--camera",
                        "3,1.5,3"}));
  json g = gltf_json(out);
  EXPECT_EQ(triangles(g), size_t(2 * 32 * 15 + 2));
  pano::Scene s = pano::load_scene(out);
  EXPECT_EQ(s.triangles.size(), size_t(2 * 32 * 15 + 2));
  // Exact extents: the plane spans [-5, 5] in x and z at y = 0.5; the sphere tops out at 3.
  EXPECT_DOUBLE_EQ(s.bounds_min.x, -5.0);
  EXPECT_DOUBLE_EQ(s.bounds_max.z, 5.0);
  EXPECT_DOUBLE_EQ(s.bounds_min.y, 0.5);
  EXPECT_DOUBLE_EQ(s.bounds_max.y, 3.0);
  ASSERT_EQ(s.materials.size(), 2u);
  EXPECT_FLOAT_EQ(s.materials[1].base_color_factor.x, 0.25f);
  EXPECT_FLOAT_EQ(s.materials[1].specular_factor, 0.0f);
}

TEST(Scenegen, BoxIsClosedAndFacesInward) {
  const std::string dir = temp_dir("scenegen-box");
  const std::string out = dir + "/box.gltf";
  ASSERT_TRUE(generate({"-q", "box", "-o", out, "--size", "4,3,5", "--center", "0,1.5,0",
                        "--camera", "0,1.5,0", "--lambert"}));
  json g = gltf_json(out);
  EXPECT_EQ(triangles(g), 12u);
  pano::Scene s = pano::load_scene(out);
  ASSERT_EQ(s.triangles.size(), 12u);
  double area = 0;
  const glm::dvec3 c(0, 1.5, 0);
  for (const auto& t : s.triangles) {
    glm::dvec3 a(s.positions[t.x]), b(s.positions[t.y]), d(s.positions[t.z]);
    glm::dvec3 n = glm::cross(b - a, d - a);
    area += glm::length(n) / 2;
    EXPECT_LT(glm::dot(n, a - c), 0.0);  // front faces look at the centre
    EXPECT_LT(glm::dot(glm::dvec3(s.normals[t.x]), a - c), 0.0);
  }
  EXPECT_NEAR(area, 2 * (4 * 3 + 4 * 5 + 3 * 5), 1e-9);  // exact in binary floats
}

// The quad's checker and alpha disc (scenes.hpp): sRGB 255 / 64 checks, alpha 255 inside the
// disc of radius 0.4 around the UV centre.
TEST(Scenegen, QuadTextureAndAlphaMaskHaveTheKnownPattern) {
  const std::string dir = temp_dir("scenegen-quad");
  const std::string out = dir + "/quad.gltf";
  ASSERT_TRUE(generate({"-q", "quad", "-o", out, "--texture", "--alpha-mask", "--checks", "4",
                        "--texture-size", "32", "--normal", "+y", "--double-sided"}));
  json g = gltf_json(out);
  EXPECT_EQ(triangles(g), 2u);
  ASSERT_EQ(g["images"].size(), 1u);
  EXPECT_EQ(g["materials"][0]["alphaMode"], "MASK");
  // OIIO associates (premultiplies) alpha on read, so the colour is checked where alpha is 1
  // here and everywhere in a checker-only quad below.
  pano::Image img = pano::read_image(dir + "/" + g["images"][0]["uri"].get<std::string>());
  ASSERT_EQ(img.width, 32);
  ASSERT_EQ(img.nch(), 4);
  int opaque = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      const float* p = img.px(x, y);
      double du = (x + 0.5) / 32 - 0.5, dv = (y + 0.5) / 32 - 0.5;
      const bool inside = du * du + dv * dv < 0.16;
      EXPECT_EQ(std::lround(p[3] * 255), inside ? 255 : 0) << x << "," << y;
      if (!inside) continue;
      ++opaque;
      EXPECT_EQ(std::lround(p[0] * 255), ((x / 8 + y / 8) % 2 == 0) ? 255 : 64) << x << "," << y;
    }
  EXPECT_GT(opaque, 400);  // pi * 0.16 * 1024 = 515 texels
  const std::string plain = dir + "/plain.gltf";
  ASSERT_TRUE(
      generate({"-q", "quad", "-o", plain, "--texture", "--checks", "4", "--texture-size", "32"}));
  json gp = gltf_json(plain);
  EXPECT_FALSE(gp["materials"][0].contains("alphaMode"));
  pano::Image chk = pano::read_image(dir + "/" + gp["images"][0]["uri"].get<std::string>());
  ASSERT_EQ(chk.nch(), 3);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x)
      EXPECT_EQ(std::lround(chk.px(x, y)[1] * 255), ((x / 8 + y / 8) % 2 == 0) ? 255 : 64);
  pano::Scene s = pano::load_scene(out);
  ASSERT_EQ(s.triangles.size(), 2u);
  ASSERT_EQ(s.textures.size(), 1u);
  EXPECT_EQ(s.materials[0].alpha_mode, pano::AlphaMode::Mask);
  EXPECT_TRUE(s.materials[0].double_sided);
  for (const auto& n : s.normals) EXPECT_EQ(glm::vec3(n), glm::vec3(0, 1, 0));
  // UV (0,0) is the corner at -right +up = (-1, 0, -1) for a +y quad (up = -z).
  for (size_t i = 0; i < s.positions.size(); ++i)
    if (s.uv0[i] == glm::vec2(0, 0)) {
      EXPECT_EQ(s.positions[i], glm::vec3(-1, 0, -1));
    }
}

TEST(Scenegen, LargeSceneHasAtLeastHalfAMillionTriangles) {
  const std::string dir = temp_dir("scenegen-large");
  ASSERT_TRUE(generate({"-q", "large", "-o", dir + "/large.glb"}));
  json g = gltf_json(dir + "/large.glb");
  EXPECT_GE(triangles(g), 600000u);
  ASSERT_NE(camera_node(g, "viewpoint"), nullptr);
  // The build-time copy (target scene-large, part of `all`) is the same file.
  const std::string built = std::string(PANO_BUILD_DIR) + "/scenes/large.glb";
  ASSERT_TRUE(fs::exists(built)) << built << " missing: build the 'all' target";
  EXPECT_TRUE(slurp(built) == slurp(dir + "/large.glb"));
  // A smaller budget is honoured as a lower bound too.
  ASSERT_TRUE(generate({"-q", "large", "-o", dir + "/small.glb", "--triangles", "20000"}));
  json h = gltf_json(dir + "/small.glb");
  EXPECT_GE(triangles(h), 20000u);
  EXPECT_LT(triangles(h), 30000u);
}

// The courtyard (Makefile.assets generates it into scenes/courtyard/, never committed): the same
// arguments give the same bytes, the defaults give at least 500k triangles, and the file loads
// with no warnings: an open sky above the eye, sunlit paving, the materials the brief asks for.
TEST(Scenegen, CourtyardIsDeterministicLargeAndLoads) {
  const std::string dir = temp_dir("scenegen-courtyard");
  fs::create_directories(dir + "/a");
  fs::create_directories(dir + "/b");
  ASSERT_TRUE(generate({"-q", "courtyard", "-o", dir + "/a/courtyard.glb"}));
  ASSERT_TRUE(generate({"-q", "courtyard", "-o", dir + "/b/courtyard.glb"}));
  const std::string path = dir + "/a/courtyard.glb";
  EXPECT_TRUE(slurp(path) == slurp(dir + "/b/courtyard.glb")) << "two runs differ";
  json g = gltf_json(path);
  const size_t tris = triangles(g);
  EXPECT_GE(tris, 500000u);
  EXPECT_LT(tris, 520000u);  // measured: 504,264
  const json* cam = camera_node(g, "viewpoint");
  ASSERT_NE(cam, nullptr);
  EXPECT_DOUBLE_EQ((*cam)["translation"][1].get<double>(), 1.6);
  int mask = 0, metal = 0, glossy = 0, textured = 0;
  for (const auto& m : g["materials"]) {
    const auto& pbr = m["pbrMetallicRoughness"];
    if (m.value("alphaMode", "") == "MASK" && pbr.contains("baseColorTexture")) ++mask;
    if (pbr.value("metallicFactor", 1.0) == 1.0) ++metal;
    if (pbr.value("roughnessFactor", 1.0) <= 0.35 && m.contains("extensions")) ++glossy;
    if (pbr.contains("baseColorTexture")) ++textured;
  }
  EXPECT_GE(mask, 2);  // leaves and lattice
  EXPECT_GE(metal, 1);
  EXPECT_GE(glossy, 2);  // lacquer, glazed tiles
  EXPECT_GE(textured, 8);
  EXPECT_EQ(g["images"].size(), 8u);

  pano::Scene s = pano::load_scene(path);
  EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
  EXPECT_EQ(s.triangles.size(), tris);
  ASSERT_FALSE(s.cameras.empty());
  EXPECT_EQ(s.cameras[0].name, "viewpoint");
  // The compound: 59.2 m wall to wall in x (the side halls' eaves reach 30 m), 45.2 m in z
  // plus the gate roof, main hall ridge ornaments near 15 m.
  EXPECT_NEAR(s.bounds_max.x - s.bounds_min.x, 60.0, 1.0);
  EXPECT_NEAR(s.bounds_max.z - s.bounds_min.z, 49.3, 1.0);
  EXPECT_NEAR(s.bounds_max.y, 15.0, 1.5);
  pano::RayTracer rt(s);
  const glm::vec3 eye(s.cameras[0].position);
  EXPECT_FALSE(rt.intersect(eye, {0, 1, 0}).valid()) << "no open sky above the viewpoint";
  const pano::Hit down = rt.intersect(eye, {0, -1, 0});
  ASSERT_TRUE(down.valid());
  EXPECT_NEAR(down.t, 1.6f, 1e-3f);
  const glm::vec3 noon = glm::normalize(glm::vec3(0.007f, 0.921f, 0.391f));
  EXPECT_FALSE(rt.occluded(eye - glm::vec3(0, 1.6f - 1e-3f, 0), noon, 0.0f, 1e30f));

  // A smaller budget is a lower bound too; bad options are refused.
  fs::create_directories(dir + "/c");
  ASSERT_TRUE(generate({"-q", "courtyard", "-o", dir + "/c/courtyard.glb", "--triangles", "250000",
                        "--trees", "2", "--seed", "7"}));
  const size_t small = triangles(gltf_json(dir + "/c/courtyard.glb"));
  EXPECT_GE(small, 250000u);
  EXPECT_LT(small, 260000u);
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"courtyard", "-o", dir + "/x.glb", "--triangles", "10"},
        {"courtyard", "-o", dir + "/x.glb", "--trees", "9"},
        {"courtyard", "-o", dir + "/x.glb", "--leaves", "0"}}) {
    auto r = run_tool("pano-scenegen", args);
    EXPECT_EQ(r.exit_code, 1) << args[4] << "\n" << r.err;
  }
  EXPECT_FALSE(fs::exists(dir + "/x.glb"));
}

TEST(Scenegen, BadOptionsAreRefused) {
  const std::string dir = temp_dir("scenegen-bad");
  const std::string o = dir + "/x.gltf";
  const std::vector<std::vector<std::string>> usage = {
      {},
      {"sphere", "-o", o, "--segments", "7"},
      {"sphere", "-o", o, "--albedo", "1,2"},
      {"sphere", "-o", o, "--center", "1,2,x"},
      {"sphere", "-o", dir + "/x.obj"},
      {"sphere-plane", "-o", o, "--center", "0,0.5,0"},
      {"box", "-o", o, "--camera", "10,0,0"},
      {"quad", "-o", o, "--normal", "up"},
      {"large", "-o", dir + "/x.glb", "--triangles", "10"},
      {"attic", "--bogus"},
  };
  for (const auto& args : usage) {
    auto r = run_tool("pano-scenegen", args);
    std::string joined;
    for (const auto& a : args) joined += a + " ";
    EXPECT_EQ(r.exit_code, 1) << joined << "\n" << r.err;
    EXPECT_NE(r.err.find("pano-scenegen: error:"), std::string::npos) << joined;
  }
  EXPECT_FALSE(fs::exists(o));
  // An output folder that cannot be created is an I/O failure (exit 3).
  auto r = run_tool("pano-scenegen", {"sphere", "-o", "/proc/no/such/x.gltf"});
  EXPECT_EQ(r.exit_code, 3) << r.err;
}
