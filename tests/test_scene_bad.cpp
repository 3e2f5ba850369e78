// Every scene under tests/data/bad (one broken file per failure case, written by
// tests/data/make_scene_data.py) is refused with Error BadInput naming the file and the
// problem. Files there that are not .gltf/.glb are companions (broken images, a symlink).
// A scene file missing from the table below fails the test, so a new case must say what it
// expects.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/scene/scene.hpp"
#include "testutil.hpp"

namespace fs = std::filesystem;
using namespace pano;

namespace {

// File -> substring the message must contain. Every case is a bad input (exit 2).
const std::map<std::string, std::string>& expected() {
  static const std::map<std::string, std::string> m{
      {"absolute_uri.gltf", "uri '/etc/hostname' is an absolute path"},
      {"accessor_bufferview_missing.gltf", "accessor 0 (POSITION): bufferView 9 out of range"},
      {"accessor_offset_out_of_range.gltf",
       "accessor 0 (POSITION): count 3 exceeds bufferView 0 (max 2)"},
      {"accessor_out_of_range.gltf", "accessor 0 (POSITION): count 5 exceeds bufferView 0 (max 3)"},
      {"attribute_accessor_missing.gltf", "POSITION: accessor 4 out of range"},
      {"attribute_count_mismatch.gltf", "NORMAL count 2 differs from POSITION count 3"},
      {"bad_alpha_mode.gltf", "material 0: alphaMode 'CUTOUT' invalid"},
      {"bad_json.gltf", "not valid glTF JSON"},
      {"bad_magic.glb", "not a .glb file (bad magic)"},
      {"bad_mode.gltf", "meshes[0].primitives[0].mode: expected an integer in [0, 6], got 9"},
      {"bad_sampler_wrap.gltf", "sampler 0: wrapS 1234 invalid"},
      {"bad_stride.gltf", "byteStride 8 invalid for 12-byte elements"},
      {"buffer_length_mismatch.gltf", "Failed to decode 'uri'"},
      {"bufferview_out_of_range.gltf",
       "bufferView 0: byteOffset 0 + byteLength 4096 exceeds buffer 0"},
      {"child_out_of_range.gltf", "node 0: child 5 out of range"},
      {"corrupt_crc_texture.gltf", "image 0 ('corrupt_crc.png'): corrupt PNG (CRC mismatch"},
      {"corrupt_texture.gltf", "image 0 ('corrupt_texture.png'): truncated PNG"},
      {"data_uri_not_base64.gltf", "buffer 0: data URI is not base64-encoded"},
      {"deep_hierarchy.gltf", "hierarchy deeper than the limit of 1024 levels"},
      {"default_scene_out_of_range.gltf", "default scene 2 out of range"},
      {"empty_scene.gltf", "nothing to render"},
      {"extension_value_not_number.gltf", "material 0: ior is not a number"},
      {"file_scheme_uri.gltf", "uri 'file:///etc/hostname' is not a relative file path"},
      {"float_indices.gltf", "wrong componentType 5126 (FLOAT) for indices"},
      {"glb_version_1.glb", ".glb version 1"},
      {"huge_count.gltf", "count 1099511627776 exceeds the limit"},
      {"huge_count_no_bufferview.gltf",
       "count 1073741824 without a bufferView exceeds the scene's buffer data"},
      {"huge_texture.gltf", "image 0 ('huge_texture.png'): 100000x100000 exceeds the limit"},
      {"image_bufferview_out_of_range.gltf", "image 0: bufferView out of range"},
      {"image_outside_folder.gltf",
       "image 0: uri '../good/quad%204x4.png' resolves outside the scene folder"},
      {"index_count_not_multiple_3.gltf", "index count 4 is not a multiple of 3"},
      {"index_out_of_range.gltf",
       "index 7 (element 2 of accessor 1) out of range (vertex count 3)"},
      {"inf_vertex.gltf", "accessor 0: element 1 is not finite"},
      {"invalid_base64.gltf", "buffer 0: data URI holds invalid base64"},
      {"invalid_percent_escape.gltf", "uri 'quad%zz.bin' has an invalid percent escape"},
      {"json_not_object.gltf", "root is not an object"},
      {"material_out_of_range.gltf", "material 2 out of range"},
      {"matrix_wrong_size.gltf", "nodes[0].matrix: expected an array of 16 numbers, got 15 items"},
      {"mesh_out_of_range.gltf", "node 0: mesh 3 out of range"},
      {"missing_buffer.gltf", "buffer 0: file 'missing.bin' not found"},
      {"missing_image.gltf", "image 0 ('missing.png'): file not found"},
      {"nan_normal.gltf", "accessor 1: element 1 is not finite"},
      {"nan_transform.gltf", "node 1: world transform is not finite"},
      {"no_asset_version.gltf", "asset: missing (a required property in glTF 2.0)"},
      {"no_position.gltf", "no POSITION attribute"},
      {"node_cycle.gltf", "node cycle through node 1"},
      {"node_own_child.gltf", "node cycle: node 0 is its own child"},
      {"node_two_parents.gltf", "node 2 has two parents (nodes 0 and 1)"},
      {"nothing_to_render.gltf", "nothing to render"},
      {"percent_encoded_outside.gltf",
       "uri '%2E%2E/good/quad.bin' resolves outside the scene folder"},
      {"quantized_normal_not_normalized.gltf",
       "accessor 1 (NORMAL): integer NORMAL must be normalized"},
      {"required_extension.gltf", "requires extension \"KHR_draco_mesh_compression\""},
      {"scene_node_out_of_range.gltf", "scene 0: node 3 out of range"},
      {"sparse_index_out_of_range.gltf", "sparse index 9 at 0 out of range"},
      {"symlink_outside.gltf",
       "uri 'symlink_outside.bin' resolves outside the scene folder (via a symlink)"},
      {"texcoord_set_2.gltf", "texCoord 2 not supported"},
      {"texture_transform_bad_offset.gltf",
       "material 0 baseColorTexture KHR_texture_transform: offset needs 2 numbers"},
      {"texture_not_an_image.gltf", "image 0 ('not_an_image.jpg'): cannot decode"},
      {"texture_out_of_range.gltf", "texture 3 out of range"},
      {"texture_source_out_of_range.gltf", "texture 0: source image 5 missing or out of range"},
      {"truncated.glb", "truncated .glb: 12 bytes"},
      {"truncated_bin_chunk.glb", "truncated .glb chunk: BIN chunk"},
      {"truncated_chunk.glb", "truncated .glb chunk: JSON chunk"},
      {"unnormalized_uv.gltf", "integer TEXCOORD_0 must be normalized"},
      {"uri_outside_folder.gltf", "uri '../good/quad.bin' resolves outside the scene folder"},
      {"texture_declared_size.gltf",
       "image 0 ('texture_declared_size.png'): declares 4096x4096 pixels x 3 channels (50331648 "
       "bytes) but a 69-byte file (png) holds at most"},
      {"texture_exr_declared_size.gltf",
       "image 0 ('exr_declared_size_beyond_file.exr'): declares 3801104x8 pixels x 1 channels "
       "(121635328 bytes) but a 1999-byte file (openexr, zip) holds at most"},
      {"wrong_component_type.gltf", "wrong componentType 5123 (UNSIGNED_SHORT) for POSITION"},
      {"wrong_type.gltf", "accessor 0 (POSITION): type VEC2 not allowed"},
      {"zero_bytes.gltf", "empty file (0 bytes)"},
      {"zero_quaternion.gltf", "rotation quaternion has zero length"},
      // glTF 2.0 schema type errors (gltf_schema.cpp), named by their JSON path.
      {"pbr_not_object.gltf",
       "materials[0].pbrMetallicRoughness: expected an object, got an array"},
      {"texture_index_negative.gltf",
       "materials[0].pbrMetallicRoughness.baseColorTexture.index: expected an integer ≥ 0, got -1"},
      {"texture_index_float.gltf",
       "materials[0].pbrMetallicRoughness.baseColorTexture.index: expected an integer ≥ 0, got "
       "0.0"},
      {"accessor_count_string.gltf", "accessors[0].count: expected an integer ≥ 1, got \"3\""},
      {"accessor_component_type_missing.gltf",
       "accessors[0].componentType: missing (a required property in glTF 2.0)"},
      {"children_not_array.gltf", "nodes[0].children: expected an array of integers ≥ 0, got 1"},
      {"extensions_not_object.gltf",
       "nodes[0].extensions: expected an object (of extension objects), got an array"},
      {"stride_not_multiple_of_4.gltf",
       "bufferViews[0].byteStride: expected an integer in [4, 252] and a multiple of 4, got 14"},
      {"base_color_factor_out_of_range.gltf",
       "materials[0].pbrMetallicRoughness.baseColorFactor[0]: expected a number in [0, 1], got 2"},
      {"double_sided_not_boolean.gltf",
       "materials[0].doubleSided: expected a boolean (true or false), got \"yes\""},
      {"scene_node_twice.gltf", "scenes[0].nodes[1]: 0 is listed twice"},
      {"asset_version_3.gltf", "asset.version: glTF \"3.0\" (only glTF 2.x is read)"},
      {"camera_yfov_zero.gltf", "cameras[0].perspective.yfov: expected a number > 0, got 0"},
  };
  return m;
}

std::vector<std::string> scene_files() {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(test::data_path("bad"))) {
    std::string ext = e.path().extension().string();
    if (ext == ".gltf" || ext == ".glb") out.push_back(e.path().filename().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST(SceneBad, CorpusHasTheListedCases) {
  std::vector<std::string> files = scene_files();
  EXPECT_GE(files.size(), 25u);
  std::set<std::string> present(files.begin(), files.end());
  for (const auto& [name, msg] : expected())
    EXPECT_TRUE(present.count(name)) << name << " is listed but missing from tests/data/bad";
}

TEST(SceneBad, EveryFileIsRefusedWithItsMessage) {
  for (const std::string& name : scene_files()) {
    SCOPED_TRACE(name);
    auto it = expected().find(name);
    ASSERT_NE(it, expected().end()) << name << ": add it to the table in test_scene_bad.cpp";
    std::string path = test::data_path("bad/" + name);
    try {
      Scene s = load_scene(path);
      ADD_FAILURE() << name << " loaded (" << s.triangles.size() << " triangles)";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), Exit::BadInput) << e.what();
      EXPECT_EQ(e.file(), path);
      EXPECT_NE(std::string(e.what()).find(it->second), std::string::npos)
          << "message: " << e.what() << "\nexpected to contain: " << it->second;
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "multi-line message";
    }
  }
}

TEST(SceneBad, UnreadableSceneIsIoError) {
  // A folder is not a readable file.
  std::string dir = test::temp_dir("scene-bad-dir");
  std::string path = dir + "/folder.gltf";
  fs::create_directories(path);
  try {
    load_scene(path);
    FAIL() << "a folder loaded as a scene";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::IO) << e.what();
    EXPECT_EQ(e.file(), path);
  }
}

TEST(SceneBad, LimitOnElementsIsHonouredBeforeAllocation) {
  // The triangle has 3 vertices: a limit of 2 refuses it by its declared count.
  LoadOptions opt;
  opt.max_elements = 2;
  try {
    load_scene(test::data_path("good/triangle.gltf"), opt);
    FAIL() << "limit ignored";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::BadInput);
    EXPECT_NE(std::string(e.what()).find("count 3 exceeds the limit of 2"), std::string::npos)
        << e.what();
  }
}

namespace {

// Loads `bytes` written to `path`: true if it loaded, false if refused with pano::Error; any
// other exception fails the test.
bool load_or_refuse(const std::string& path, const std::string& bytes) {
  {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(bytes.data(), std::streamsize(bytes.size()));
  }
  try {
    load_scene(path);
    return true;
  } catch (const Error& e) {
    EXPECT_NE(e.code(), Exit::Ok);
    return false;
  } catch (const std::exception& e) {
    ADD_FAILURE() << path << " (" << bytes.size() << " bytes): not a pano::Error: " << e.what();
    return false;
  }
}

}  // namespace

TEST(SceneBad, EveryTruncationOfAGlbIsRefused) {
  // Every proper prefix of a valid .glb is refused (the header's length no longer matches),
  // with a pano::Error, never a crash.
  std::string glb = read_file(test::data_path("good/quad.glb"));
  std::string dir = test::temp_dir("scene-bad-trunc");
  for (size_t n = 0; n < glb.size(); ++n)
    EXPECT_FALSE(load_or_refuse(dir + "/t.glb", glb.substr(0, n))) << "prefix " << n << " loaded";
  EXPECT_TRUE(load_or_refuse(dir + "/t.glb", glb));
}

TEST(SceneBad, ByteFlipsInAGlbAreRefusedOrLoadAsTheirRegionSays) {
  // Each byte of quad.glb XOR 0xFF in turn, never a crash, and each flip asserts what its
  // region of the file makes of it:
  //   12-byte header and the JSON chunk's 8-byte header: refused (magic, version, length,
  //     chunk length or type no longer match);
  //   the JSON chunk (660 bytes of ASCII, no padding): refused (a byte >= 0x80 is invalid
  //     UTF-8 or not JSON wherever it lands);
  //   the BIN chunk's header: refused;
  //   the BIN chunk's positions (bufferView 0, 4 x VEC3 float): load (a flipped byte of 0.0,
  //     1.0 or -1.0 is still a finite float: the quad only moves);
  //   the BIN chunk's indices (bufferView 1, 6 x uint16 in 0..3): refused (any flipped byte
  //     makes an index >= 255, out of range).
  std::string glb = read_file(test::data_path("good/quad.glb"));
  auto u32 = [&](size_t at) {
    uint32_t v = 0;
    std::memcpy(&v, glb.data() + at, 4);
    return size_t(v);
  };
  ASSERT_EQ(glb.size(), u32(8));
  const size_t json_begin = 20, json_end = json_begin + u32(12);
  const size_t bin_begin = json_end + 8, bin_end = bin_begin + u32(json_end);
  ASSERT_EQ(bin_end, glb.size());
  const size_t positions_end = bin_begin + 4 * 12;  // bufferView 0: byteOffset 0, length 48
  ASSERT_EQ(bin_end - positions_end, 6u * 2u);      // bufferView 1: 6 uint16 indices
  std::string dir = test::temp_dir("scene-bad-flip");
  for (size_t i = 0; i < glb.size(); ++i) {
    const char* region = i < json_begin      ? "header"
                         : i < json_end      ? "JSON chunk"
                         : i < bin_begin     ? "BIN chunk header"
                         : i < positions_end ? "positions"
                                             : "indices";
    const bool loads = i >= bin_begin && i < positions_end;
    std::string b = glb;
    b[i] = char(b[i] ^ 0xFF);
    EXPECT_EQ(load_or_refuse(dir + "/f.glb", b), loads)
        << "byte " << i << " (" << region << ") " << (loads ? "refused" : "loaded");
  }
}
