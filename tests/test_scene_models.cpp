// Every .gltf/.glb of Debian's assimp-testmodels (/usr/share/assimp/models/glTF2, a build
// dependency in scripts/install-deps.sh) either loads into a sane scene or is refused with
// pano::Error BadInput and a message; never a crash. Which files are refused, and why, is
// listed below so that a change in behaviour shows up as a failure.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>

#include "panorelight/core/error.hpp"
#include "panorelight/scene/scene.hpp"

namespace fs = std::filesystem;
using namespace pano;

namespace {

const char* kRoot = "/usr/share/assimp/models/glTF2";

// Path under kRoot -> substring of the refusal. Everything else must load.
const std::map<std::string, std::string>& expected_failures() {
  static const std::map<std::string, std::string> m{
      {"BoxTextured-glTF-techniqueWebGL/BoxTextured.gltf",
       "requires extension \"KHR_technique_webgl\""},
      {"BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb", "is not finite"},
      {"IncorrectVertexArrays/Cube.gltf",
       "bufferView 2: byteOffset 504 + byteLength 432 exceeds buffer 0"},
      {"IndexOutOfRange/AllIndicesOutOfRange.gltf",
       "index 65535 (element 0 of accessor 0) out of range"},
      {"IndexOutOfRange/IndexOutOfRange.gltf", "index 255 (element 0 of accessor 0) out of range"},
      {"MissingBin/BoxTextured.gltf", "buffer 0: file 'BoxTextured0.bin' not found"},
      {"RecursiveNodes/RecursiveNodes.gltf", "node cycle"},
      {"SchemaFailures/sceneWrongType.gltf", "scene: expected an integer ≥ 0, got \"hello\""},
      {"TestNoRootNode/NoScene.gltf", "default scene 0 out of range (0 scenes)"},
      {"TestNoRootNode/SceneWithoutNodes.gltf", "nothing to render"},
      {"draco/2CylinderEngine.gltf", "requires extension \"KHR_draco_mesh_compression\""},
      // Mesh_PrimitiveMode 00-03 and 07-10 hold only points and lines.
      {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_00.gltf", "nothing to render"},
      {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_01.gltf", "nothing to render"},
      {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_02.gltf", "nothing to render"},
      {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_03.gltf", "nothing to render"},
      {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_07.gltf", "nothing to render"},
      {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_08.gltf", "nothing to render"},
      {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_09.gltf", "nothing to render"},
      {"glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_10.gltf", "nothing to render"},
      // glTF 2.0 schema type errors (gltf_schema.cpp), named by their JSON path.
      {"wrongTypes/badArray.gltf",
       "meshes[0].primitives: expected an array of objects, got an object"},
      {"wrongTypes/badExtension.gltf",
       "materials[0].pbrMetallicRoughness.baseColorTexture.extensions.KHR_texture_transform: "
       "expected an object, got \"Not an object\""},
      {"wrongTypes/badNumber.gltf",
       "materials[0].normalTexture.index: missing (a required property in glTF 2.0)"},
      {"wrongTypes/badObject.gltf",
       "materials[0].pbrMetallicRoughness: expected an object, got an array"},
      {"wrongTypes/badString.gltf", "scenes[0].name: expected a string, got 42"},
      {"wrongTypes/badUint.gltf",
       "materials[0].pbrMetallicRoughness.baseColorTexture.index: expected an integer ≥ 0, got -1"},
  };
  return m;
}

std::vector<std::string> model_files() {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(kRoot)) {
    std::string ext = e.path().extension().string();
    if (e.is_regular_file() && (ext == ".gltf" || ext == ".glb"))
      out.push_back(fs::relative(e.path(), kRoot).string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

void check_sane(const Scene& s, const std::string& name) {
  ASSERT_FALSE(s.triangles.empty()) << name;
  const size_t nv = s.positions.size();
  EXPECT_EQ(s.normals.size(), nv);
  EXPECT_EQ(s.tangents.size(), nv);
  EXPECT_EQ(s.uv0.size(), nv);
  EXPECT_EQ(s.uv1.size(), nv);
  EXPECT_EQ(s.colors.size(), nv);
  EXPECT_EQ(s.triangle_material.size(), s.triangles.size());
  EXPECT_FALSE(s.materials.empty());
  size_t bad_pos = 0, bad_idx = 0, bad_mat = 0;
  for (const auto& p : s.positions)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) ++bad_pos;
  for (const auto& t : s.triangles)
    if (t.x >= nv || t.y >= nv || t.z >= nv) ++bad_idx;
  for (uint32_t m : s.triangle_material)
    if (m >= s.materials.size()) ++bad_mat;
  EXPECT_EQ(bad_pos, 0u) << name;
  EXPECT_EQ(bad_idx, 0u) << name;
  EXPECT_EQ(bad_mat, 0u) << name;
  for (const auto& m : s.materials)
    for (const TextureRef* r : {&m.base_color_texture, &m.metallic_roughness_texture,
                                &m.normal_texture, &m.emissive_texture})
      EXPECT_LT(r->texture, int(s.textures.size())) << name;
}

}  // namespace

TEST(SceneModels, AssimpGltf2ModelsLoadOrAreRefused) {
  if (!fs::is_directory(kRoot))
    GTEST_SKIP() << kRoot
                 << " missing: apt-get install assimp-testmodels (CI installs it: "
                    "scripts/install-deps.sh)";
  std::vector<std::string> files = model_files();
  EXPECT_GE(files.size(), 40u);  // 46 in Debian 12's assimp-testmodels
  for (const auto& [name, msg] : expected_failures())
    EXPECT_NE(std::find(files.begin(), files.end(), name), files.end()) << name << " not found";
  for (const std::string& name : files) {
    SCOPED_TRACE(name);
    auto t0 = std::chrono::steady_clock::now();
    auto fail = expected_failures().find(name);
    try {
      Scene s = load_scene(std::string(kRoot) + "/" + name);
      EXPECT_EQ(fail, expected_failures().end())
          << name << " loaded but should fail with: " << fail->second;
      check_sane(s, name);
    } catch (const Error& e) {
      ASSERT_NE(fail, expected_failures().end()) << name << " refused: " << e.what();
      EXPECT_EQ(e.code(), Exit::BadInput) << e.what();
      EXPECT_NE(std::string(e.what()).find(fail->second), std::string::npos)
          << "message: " << e.what() << "\nexpected: " << fail->second;
    }
    // The largest (2CylinderEngine.glb, 1.8 MB, 121k triangles) loads in well under a second;
    // 20 s leaves room for a loaded 2-core machine.
    double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LT(secs, 20.0) << name;
  }
}
