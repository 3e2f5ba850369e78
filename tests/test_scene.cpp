// The glTF loader on the hand-made models in tests/data/good (written by
// tests/data/make_scene_data.py): exact positions, triangulation, generated normals and
// tangents, materials, texture decoding and sampling, cameras, hashes; parse_vec3.
#include <gtest/gtest.h>

#include <glm/mat3x3.hpp>

#include <cmath>
#include <fstream>

#include "panorelight/bake/shading.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/hash.hpp"
#include "panorelight/core/parse.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/scene/scene.hpp"
#include "testutil.hpp"

using namespace pano;

namespace {

std::string good(const std::string& name) {
  return test::data_path("good/" + name);
}

// Positions are transformed in double and stored as float: values like 10 or -2 are exact,
// results of a rotation by a rounded quaternion are within a few float ulps.
constexpr float kPosTol = 2e-6f;

void expect_vec3(glm::vec3 a, glm::vec3 b, float tol, const char* what) {
  EXPECT_NEAR(a.x, b.x, tol) << what;
  EXPECT_NEAR(a.y, b.y, tol) << what;
  EXPECT_NEAR(a.z, b.z, tol) << what;
}

}  // namespace

TEST(Scene, TriangleDataUriDefaultMaterialGeneratedNormals) {
  Scene s = load_scene(good("triangle.gltf"));
  ASSERT_EQ(s.positions.size(), 3u);
  EXPECT_EQ(s.positions[0], glm::vec3(0, 0, 0));
  EXPECT_EQ(s.positions[1], glm::vec3(1, 0, 0));
  EXPECT_EQ(s.positions[2], glm::vec3(0, 1, 0));
  ASSERT_EQ(s.triangles.size(), 1u);
  EXPECT_EQ(s.triangles[0], glm::uvec3(0, 1, 2));
  // Area-weighted normal of a counter-clockwise triangle in the z = 0 plane: exactly +z.
  for (auto n : s.normals) EXPECT_EQ(n, glm::vec3(0, 0, 1));
  // No UVs: an arbitrary unit tangent orthogonal to N (exact for axis-aligned N), w = +1.
  ASSERT_EQ(s.tangents.size(), 3u);
  for (auto t : s.tangents) {
    EXPECT_FLOAT_EQ(glm::length(glm::vec3(t)), 1.0f);
    EXPECT_EQ(glm::dot(glm::vec3(t), s.normals[0]), 0.0f);
    EXPECT_EQ(t.w, 1.0f);
  }
  EXPECT_EQ(s.uv0, std::vector<glm::vec2>(3, glm::vec2(0)));
  EXPECT_EQ(s.colors, std::vector<glm::vec4>(3, glm::vec4(1)));
  // The glTF default material.
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_EQ(s.triangle_material, std::vector<uint32_t>{0});
  const Material& m = s.materials[0];
  EXPECT_EQ(m.base_color_factor, glm::vec4(1));
  EXPECT_EQ(m.metallic_factor, 1.0f);
  EXPECT_EQ(m.roughness_factor, 1.0f);
  EXPECT_EQ(m.base_color_texture.texture, -1);
  EXPECT_EQ(m.alpha_mode, AlphaMode::Opaque);
  EXPECT_FALSE(m.double_sided);
  EXPECT_TRUE(s.cameras.empty());
  EXPECT_EQ(s.bounds_min, glm::dvec3(0, 0, 0));
  EXPECT_EQ(s.bounds_max, glm::dvec3(1, 1, 0));
  // A data-URI file references nothing: the hash is the file's own.
  EXPECT_EQ(s.source_hash, hash_file(good("triangle.gltf")));
}

TEST(Scene, GlbIndexedQuadWithMaterial) {
  Scene s = load_scene(good("quad.glb"));
  ASSERT_EQ(s.positions.size(), 4u);
  EXPECT_EQ(s.positions[0], glm::vec3(0, 2, 0));
  EXPECT_EQ(s.positions[2], glm::vec3(1, 2, -1));
  ASSERT_EQ(s.triangles.size(), 2u);
  EXPECT_EQ(s.triangles[0], glm::uvec3(0, 1, 2));
  EXPECT_EQ(s.triangles[1], glm::uvec3(0, 2, 3));
  for (auto n : s.normals) EXPECT_EQ(n, glm::vec3(0, 1, 0));
  ASSERT_EQ(s.materials.size(), 1u);  // no primitive without a material: no default added
  EXPECT_EQ(s.materials[0].name, "blue");
  EXPECT_EQ(s.materials[0].base_color_factor, glm::vec4(0.5f, 0.25f, 1.0f, 1.0f));
  EXPECT_EQ(s.materials[0].metallic_factor, 0.0f);
  EXPECT_EQ(s.materials[0].roughness_factor, 0.5f);
  EXPECT_EQ(s.source_hash, hash_file(good("quad.glb")));
}

TEST(Scene, StripAndFanTriangulationLinesSkipped) {
  Scene s = load_scene(good("strip_fan.gltf"));
  // Strip (4 vertices, base 0): triangle i = v_i, v_{i+1+i%2}, v_{i+2-i%2}.
  // Fan (5 vertices, base 4): triangle i = v_{i+1}, v_{i+2}, v_0. The LINES primitive adds none.
  ASSERT_EQ(s.positions.size(), 9u);
  std::vector<glm::uvec3> want{{0, 1, 2}, {1, 3, 2}, {5, 6, 4}, {6, 7, 4}, {7, 8, 4}};
  EXPECT_EQ(s.triangles, want);
  // Every one of them is counter-clockwise in the z = 0 plane.
  for (auto n : s.normals) EXPECT_EQ(n, glm::vec3(0, 0, 1));
}

TEST(Scene, TrsHierarchy) {
  Scene s = load_scene(good("trs_hierarchy.gltf"));
  // World = T(10,0,0) R_y(90) S(2) T(0,1,0); R_y(90): (x,y,z) -> (z, y, -x).
  ASSERT_EQ(s.positions.size(), 3u);
  expect_vec3(s.positions[0], {10, 2, 0}, kPosTol, "p0");
  expect_vec3(s.positions[1], {10, 2, -2}, kPosTol, "p1");
  expect_vec3(s.positions[2], {10, 4, 0}, kPosTol, "p2");
  EXPECT_EQ(s.triangles[0], glm::uvec3(0, 1, 2));
  // File normal +z through the inverse transpose, normalised: +x.
  for (auto n : s.normals) expect_vec3(n, {1, 0, 0}, 1e-6f, "normal");
  EXPECT_NEAR(s.bounds_min.z, -2.0, kPosTol);
  EXPECT_NEAR(s.bounds_max.y, 4.0, kPosTol);
}

TEST(Scene, MatrixHierarchyMirrorFlipsWinding) {
  Scene s = load_scene(good("matrix_hierarchy.gltf"));
  // World = T(0,0,5) S(-1,1,1) T(1,0,0): exact in float.
  ASSERT_EQ(s.positions.size(), 3u);
  EXPECT_EQ(s.positions[0], glm::vec3(-1, 0, 5));
  EXPECT_EQ(s.positions[1], glm::vec3(-2, 0, 5));
  EXPECT_EQ(s.positions[2], glm::vec3(-1, 1, 5));
  // Negative determinant: the last two vertices swap so the front face still faces +z.
  EXPECT_EQ(s.triangles[0], glm::uvec3(0, 2, 1));
  for (auto n : s.normals) EXPECT_EQ(n, glm::vec3(0, 0, 1));
}

TEST(Scene, TexturedQuadExternalFilesSrgbAndSampler) {
  Scene s = load_scene(good("textured_quad.gltf"));
  ASSERT_EQ(s.uv0.size(), 4u);
  EXPECT_EQ(s.uv0[1], glm::vec2(1, 1));
  // TEXCOORD_1 is normalized UNSIGNED_BYTE: 255 -> exactly 1.
  EXPECT_EQ(s.uv1[0], glm::vec2(0, 1));
  EXPECT_EQ(s.uv1[2], glm::vec2(1, 0));
  // UV u along +x and v down along +y: T = +x, bitangent +y = cross(N, T) -> w = +1.
  for (auto t : s.tangents) expect_vec3(glm::vec3(t), {1, 0, 0}, 1e-6f, "tangent");
  for (auto t : s.tangents) EXPECT_EQ(t.w, 1.0f);

  ASSERT_EQ(s.materials.size(), 1u);
  const Material& m = s.materials[0];
  // One glTF texture, used as sRGB (base colour, emissive) and linear (metallic-roughness,
  // normal): two decoded textures.
  ASSERT_EQ(s.textures.size(), 2u);
  EXPECT_EQ(m.base_color_texture.texture, 0);
  EXPECT_EQ(m.emissive_texture.texture, 0);
  EXPECT_EQ(m.metallic_roughness_texture.texture, 1);
  EXPECT_EQ(m.metallic_roughness_texture.texcoord, 1);
  EXPECT_EQ(m.normal_texture.texture, 1);
  EXPECT_EQ(m.normal_scale, 0.5f);
  const Texture& srgb = s.textures[0];
  const Texture& lin = s.textures[1];
  ASSERT_EQ(srgb.width, 4);
  ASSERT_EQ(srgb.height, 4);
  ASSERT_EQ(srgb.channels, 3);
  // Texel (0,0) is (128, 64, 255). Linear: 128/255 (OIIO's 8-bit to float, within 1 ulp).
  EXPECT_NEAR(lin.data[0], 128.0f / 255.0f, 1e-7f);
  EXPECT_NEAR(lin.data[1], 64.0f / 255.0f, 1e-7f);
  // sRGB-decoded: ((128/255 + 0.055)/1.055)^2.4 = 0.2158605 (1e-6: float evaluation).
  EXPECT_NEAR(srgb.data[0], 0.2158605f, 1e-6f);
  EXPECT_NEAR(srgb.data[1], 0.0512695f, 1e-6f);  // 64/255 -> 0.0512695
  EXPECT_EQ(srgb.data[2], 1.0f);
  // Row 0 is the top of the image (v = 0): texel (1, 0) is (64, 0, 255).
  EXPECT_NEAR(lin.data[3], 64.0f / 255.0f, 1e-7f);
  EXPECT_EQ(lin.data[4], 0.0f);
  // Sampler: NEAREST, wrapS CLAMP_TO_EDGE, wrapT MIRRORED_REPEAT.
  EXPECT_TRUE(lin.nearest);
  EXPECT_EQ(lin.wrap_s, Wrap::Clamp);
  EXPECT_EQ(lin.wrap_t, Wrap::Mirror);
  EXPECT_NEAR(lin.sample({0.1f, 0.1f}).x, 128.0f / 255.0f, 1e-7f);
  EXPECT_NEAR(lin.sample({-3.0f, 0.1f}).x, 128.0f / 255.0f, 1e-7f);  // clamped to column 0
  // v = 1.1 mirrors back into row 3: texel (0, 3) = (0, 192, 255).
  glm::vec4 t = lin.sample({0.1f, 1.1f});
  EXPECT_EQ(t.x, 0.0f);
  EXPECT_NEAR(t.y, 192.0f / 255.0f, 1e-7f);
  EXPECT_EQ(t.w, 1.0f);  // RGB texture: alpha 1
  // The hash covers the .gltf, then the buffer, then the image, in that order.
  Hasher h;
  h.add(read_file(good("textured_quad.gltf")));
  h.add(read_file(good("quad.bin")));
  h.add(read_file(good("quad 4x4.png")));
  EXPECT_EQ(s.source_hash, h.hex());
}

// KHR_texture_transform (tests/data/good/texture_transform.gltf): the rows against the
// extension's T·R·S matrix built independently here (R as in glTF issue #1563: u' = cos·u +
// sin·v, v' = −sin·u + cos·v), and texels looked up through eval_surface.
TEST(Scene, TextureTransformOffsetRotationScaleTexCoord) {
  Scene s = load_scene(good("texture_transform.gltf"));
  const Material& m = s.materials[0];
  auto expect_affine = [](const TextureRef& r, glm::vec2 offset, float rot, glm::vec2 scale) {
    glm::mat3 t(1, 0, 0, 0, 1, 0, offset.x, offset.y, 1);  // columns, as the extension's GLSL
    glm::mat3 rm(std::cos(rot), -std::sin(rot), 0, std::sin(rot), std::cos(rot), 0, 0, 0, 1);
    glm::mat3 sm(scale.x, 0, 0, 0, scale.y, 0, 0, 0, 1);
    glm::mat3 a = t * rm * sm;
    for (glm::vec2 uv : {glm::vec2(0, 0), glm::vec2(1, 0), glm::vec2(0.3f, 0.7f)}) {
      glm::vec3 want = a * glm::vec3(uv, 1.0f);
      glm::vec2 got = r.apply(uv);
      EXPECT_NEAR(got.x, want.x, 1e-6f);
      EXPECT_NEAR(got.y, want.y, 1e-6f);
    }
  };
  const float kPi = 3.14159265358979f;
  expect_affine(m.base_color_texture, {0, 1}, kPi / 2, {1, 1});
  expect_affine(m.emissive_texture, {0.5f, 0}, 0, {0.5f, 0.5f});
  expect_affine(m.metallic_roughness_texture, {0.25f, -0.5f}, 0.3f, {2, 0.5f});
  EXPECT_EQ(m.base_color_texture.texcoord, 0);
  EXPECT_EQ(m.emissive_texture.texcoord, 1);  // the transform's texCoord overrides 0
  EXPECT_EQ(m.normal_texture.apply({0.3f, 0.7f}), glm::vec2(0.3f, 0.7f));  // no transform

  // The quad spans (0,0,0)-(1,1,0) with uv0 = (x, 1 - y); triangle 0 = vertices 0, 1, 2, so
  // barycentrics (u, v) sit at x = u + v, y = v. The 4x4 texture's texel (i, j) is
  // (64 i, 64 j, 255) except (0, 0); NEAREST, CLAMP in s, MIRRORED_REPEAT in t.
  Hit hit;
  hit.triangle = 0;
  hit.u = 0.5f;
  hit.v = 0.2f;  // x = 0.7, y = 0.2: uv0 = (0.7, 0.8)
  hit.ng = glm::vec3(0, 0, 1);
  SurfacePoint sp = eval_surface(s, hit, glm::vec3(0, 0, 1));
  // Base colour: (0.7, 0.8) -> (v, 1 - u) = (0.8, 0.3) -> texel (3, 1) = (192, 64, 255), sRGB.
  EXPECT_NEAR(sp.base_color.x, srgb_to_linear(192.0f / 255.0f), 1e-6f);
  EXPECT_NEAR(sp.base_color.y, srgb_to_linear(64.0f / 255.0f), 1e-6f);
  // Emissive, through set 1 (here equal to set 0): 0.5·(0.7, 0.8) + (0.5, 0) = (0.85, 0.4) ->
  // texel (3, 1). Untransformed, (0.7, 0.8) would be texel (2, 3) = (128, 192, 255).
  EXPECT_NEAR(sp.emissive.x, srgb_to_linear(192.0f / 255.0f), 1e-6f);
  EXPECT_NEAR(sp.emissive.y, srgb_to_linear(64.0f / 255.0f), 1e-6f);
}

// KHR_mesh_quantization (tests/data/good/quantized.gltf): SHORT positions under a node scale
// of 0.01, normalized BYTE normals, normalized UNSIGNED_SHORT UVs, all padded to 4-byte
// strides. Without the extension the same componentTypes are refused (wrong_component_type).
TEST(Scene, MeshQuantizationIntegerAttributes) {
  Scene s = load_scene(good("quantized.gltf"));
  ASSERT_EQ(s.positions.size(), 3u);
  expect_vec3(s.positions[0], {0, 0, 0}, 1e-7f, "p0");
  expect_vec3(s.positions[1], {1, 0, 0}, 1e-6f, "p1");
  expect_vec3(s.positions[2], {0, 2, -0.5f}, 1e-6f, "p2");
  expect_vec3(s.normals[0], {0, 0, 1}, 1e-7f, "n0");
  expect_vec3(s.normals[2], {-1, 0, 0}, 1e-7f, "n2");  // −127/127, renormalised
  EXPECT_EQ(s.uv0[1], glm::vec2(1, 0));
  EXPECT_NEAR(s.uv0[2].y, 32768.0f / 65535.0f, 1e-7f);
}

TEST(Scene, MaterialsAlphaModesAndExtensions) {
  Scene s = load_scene(good("alpha_mask.gltf"));
  // What is used but not rendered as a viewer would: one warning each, in this order
  // (KHR_lights_punctual, listed in extensionsUsed, is supported: no warning, no lights).
  ASSERT_EQ(s.warnings.size(), 2u);
  EXPECT_EQ(s.warnings[0], "extension KHR_materials_clearcoat is not supported: ignored");
  EXPECT_EQ(s.warnings[1], "material 1 ('blend'): alphaMode BLEND is rendered opaque");
  EXPECT_TRUE(s.lights.empty());
  EXPECT_TRUE(load_scene(good("textured_quad.gltf")).warnings.empty());
  ASSERT_EQ(s.materials.size(), 3u);  // mask, blend, and the default for the third primitive
  EXPECT_EQ(s.triangle_material, (std::vector<uint32_t>{0, 1, 2}));
  const Material& m = s.materials[0];
  EXPECT_EQ(m.name, "mask");
  EXPECT_EQ(m.alpha_mode, AlphaMode::Mask);
  EXPECT_EQ(m.alpha_cutoff, 0.3f);
  EXPECT_TRUE(m.double_sided);
  EXPECT_EQ(m.emissive_factor, glm::vec3(1, 0.5f, 0.25f));
  EXPECT_EQ(m.emissive_strength, 4.0f);
  EXPECT_EQ(m.specular_factor, 0.5f);
  EXPECT_EQ(m.specular_color_factor, glm::vec3(0.9f, 0.8f, 0.7f));
  EXPECT_EQ(m.ior, 1.33f);
  EXPECT_EQ(s.materials[1].alpha_mode, AlphaMode::Blend);
  EXPECT_EQ(s.materials[1].base_color_factor.w, 0.5f);
  EXPECT_EQ(s.materials[1].alpha_cutoff, 0.5f);  // glTF default
  EXPECT_EQ(s.materials[2].name, "default");
  EXPECT_EQ(s.materials[2].ior, 1.5f);
}

TEST(Scene, CamerasInNodeOrder) {
  Scene s = load_scene(good("cameras.gltf"));
  ASSERT_EQ(s.cameras.size(), 3u);
  EXPECT_EQ(s.cameras[0].name, "eye");  // node 0, named
  EXPECT_EQ(s.cameras[0].position, glm::dvec3(1, 2, 3));
  EXPECT_EQ(s.cameras[1].name, "camera1");                 // node 2: no node or camera name
  EXPECT_EQ(s.cameras[1].position, glm::dvec3(0, 1, 10));  // under a parent at (0,1,0)
  EXPECT_EQ(s.cameras[2].name, "cam_b");                   // node 4: the camera's own name
  EXPECT_EQ(s.cameras[2].position, glm::dvec3(-4, 0, 0));
}

TEST(Scene, SparseAccessor) {
  Scene s = load_scene(good("sparse.gltf"));
  ASSERT_EQ(s.positions.size(), 3u);
  EXPECT_EQ(s.positions[1], glm::vec3(1, 0, 0));
  EXPECT_EQ(s.positions[2], glm::vec3(0, 2, 0));  // replaced by the sparse value
}

TEST(Scene, VeryDeepHierarchyIsIterative) {
  // 100000 nested nodes: no stack overflow; refused at the default depth limit (1024),
  // loaded when the limit allows it.
  std::string dir = test::temp_dir("scene-deep");
  std::string tri = read_file(good("triangle.gltf"));
  auto pos = tri.find("\"nodes\"");
  ASSERT_NE(pos, std::string::npos);
  const int depth = 100000;
  std::string nodes = "\"nodes\": [";
  for (int i = 0; i + 1 < depth; ++i) nodes += "{\"children\":[" + std::to_string(i + 1) + "]},";
  nodes += "{\"mesh\":0}],";
  std::string text = tri.substr(0, pos) + nodes + tri.substr(tri.find(']', pos) + 2);
  std::string path = dir + "/deep.gltf";
  std::ofstream(path) << text;
  try {
    load_scene(path);
    FAIL() << "a 100000-level hierarchy passed the default depth limit";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::BadInput);
    EXPECT_NE(std::string(e.what()).find("deeper than the limit of 1024"), std::string::npos)
        << e.what();
  }
  LoadOptions opt;
  opt.max_node_depth = depth;
  Scene s = load_scene(path, opt);
  EXPECT_EQ(s.triangles.size(), 1u);
}

TEST(Scene, MissingFileIsIoError) {
  try {
    load_scene(test::data_path("good/no_such_file.gltf"));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::IO);
    EXPECT_EQ(e.file(), test::data_path("good/no_such_file.gltf"));
  }
}

TEST(Texture, BilinearRepeatAndSingleChannel) {
  Texture t;
  t.width = 2;
  t.height = 1;
  t.channels = 1;
  t.data = {0.0f, 1.0f};
  // Texel centres at u = 0.25 and 0.75; halfway is the mean; RGB replicate, alpha 1.
  EXPECT_EQ(t.sample({0.25f, 0.5f}), glm::vec4(0, 0, 0, 1));
  EXPECT_EQ(t.sample({0.75f, 0.5f}), glm::vec4(1, 1, 1, 1));
  EXPECT_EQ(t.sample({0.5f, 0.5f}).x, 0.5f);
  // u = 0: halfway between texel 0 and (wrapped) texel 1.
  EXPECT_EQ(t.sample({0.0f, 0.5f}).x, 0.5f);
  EXPECT_EQ(t.sample({1.25f, 0.5f}).x, 0.0f);  // repeat
  t.wrap_s = Wrap::Clamp;
  EXPECT_EQ(t.sample({0.0f, 0.5f}).x, 0.0f);
  EXPECT_EQ(t.sample({5.0f, 0.5f}).x, 1.0f);
  t.nearest = true;
  EXPECT_EQ(t.sample({0.49f, 0.5f}).x, 0.0f);
  EXPECT_EQ(t.sample({0.51f, 0.5f}).x, 1.0f);
}

// An alpha_only mask samples as the 4-channel texture (1, 1, 1, a) it stands for, bit for bit,
// at texel centres, between them, wrapped, clamped, nearest, and far outside [0, 1] (where the
// lookup takes its fmod path); the in-range fast paths of the wrap change nothing.
TEST(Texture, AlphaOnlyMaskSamplesAsItsRgbaTexture) {
  Texture m;
  m.width = 3, m.height = 2, m.channels = 1, m.alpha_only = true;
  m.data = {0.0f, 0.2f, 1.0f, 0.6f, 0.4f, 0.8f};
  Texture rgba = m;
  rgba.alpha_only = false, rgba.channels = 4;
  rgba.data.assign(m.data.size() * 4, 1.0f);
  for (size_t i = 0; i < m.data.size(); ++i) rgba.data[i * 4 + 3] = m.data[i];
  const float us[] = {0.0f, 1.0f / 6.0f, 0.3f, 0.5f, 0.99f, 1.0f, -0.4f, 7.3f, 3.0e6f, -2.5e6f};
  for (Wrap w : {Wrap::Repeat, Wrap::Clamp, Wrap::Mirror})
    for (bool nearest : {false, true}) {
      m.wrap_s = m.wrap_t = rgba.wrap_s = rgba.wrap_t = w;
      m.nearest = rgba.nearest = nearest;
      for (float u : us)
        for (float v : us) {
          const glm::vec4 a = m.sample({u, v}), b = rgba.sample({u, v});
          EXPECT_EQ(a, b) << "u " << u << " v " << v << " wrap " << int(w) << " nearest "
                          << nearest;
          EXPECT_EQ(glm::vec3(a), glm::vec3(1.0f));
        }
    }
  EXPECT_EQ(m.sample({0.5f, 0.25f}).w, 0.2f);  // the centre of texel (1, 0)
}

TEST(ParseVec3, FiniteTriplesOnly) {
  EXPECT_EQ(parse_vec3("1,2,3"), glm::dvec3(1, 2, 3));
  EXPECT_EQ(parse_vec3("-0.5,1e3,0"), glm::dvec3(-0.5, 1000, 0));
  for (const char* bad : {"", "1,2", "1,2,3,4", "a,b,c", "nan,0,0", "inf,0,0", "1,,3", "1,2,3x",
                          " 1,2,3", "1e999,0,0"}) {
    try {
      parse_vec3(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), Exit::Usage) << bad;
    }
  }
}

TEST(Scene, GeneratedNormalsAreAreaWeighted) {
  Scene s = load_scene(good("fold.gltf"));
  ASSERT_EQ(s.positions.size(), 5u);
  // Shared vertex: (0,0,4) + (1,0,0) normalised (float rounding: 1e-6).
  expect_vec3(s.normals[0], glm::vec3(1, 0, 4) / std::sqrt(17.0f), 1e-6f, "shared");
  EXPECT_EQ(s.normals[1], glm::vec3(0, 0, 1));
  EXPECT_EQ(s.normals[3], glm::vec3(1, 0, 0));
}

TEST(Scene, GeneratedTangentHandedness) {
  Scene s = load_scene(good("uv_handedness.gltf"));
  ASSERT_EQ(s.tangents.size(), 6u);
  for (int i = 0; i < 6; ++i) expect_vec3(glm::vec3(s.tangents[i]), {1, 0, 0}, 1e-6f, "T");
  // v decreasing along +y: the bitangent (toward -v) is +y = cross(N, T): w = +1.
  for (int i = 0; i < 3; ++i) EXPECT_EQ(s.tangents[i].w, 1.0f);
  // Mirrored UVs: -v points along -y: w = -1.
  for (int i = 3; i < 6; ++i) EXPECT_EQ(s.tangents[i].w, -1.0f);
}
