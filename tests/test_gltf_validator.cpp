// The glTF loader against the Khronos glTF-Validator (npm gltf-validator, pinned in
// tests/validator/package-lock.json, run by tests/validator/validate.mjs) over every glTF file
// the tests have: the bad-input corpus (tests/data/bad), the fuzz seeds (fuzz/corpus/gltf), the
// good models (tests/data/good), Debian's assimp glTF2 models, the committed scenes (scenes/)
// and one scene of each kind pano-scenegen writes.
//
// For each file: when the validator reports an ERROR, pano::load_scene refuses it (Error
// BadInput) or loads it with a Scene warning naming the property the error points at (the
// validator's JSON pointer /materials/0/alphaCutoff as the loader's path materials[0].alphaCutoff);
// when the validator reports none, the file loads. The differences that are right on purpose
// are listed in kDifferences with the reason; any other disagreement, and any entry that no
// longer matches a disagreement, fails the test.
//
// Needs Node.js and `npm ci --prefix tests/validator` (scripts/install-deps.sh); skipped,
// saying so, when either is missing.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "panorelight/core/error.hpp"
#include "panorelight/scene/scene.hpp"
#include "testutil.hpp"

namespace fs = std::filesystem;
using namespace pano;

namespace {

const char* kAssimpRoot = "/usr/share/assimp/models/glTF2";

// A disagreement that is right on purpose. `file` is named as in the failure messages
// ("bad/x.gltf", "good/", "fuzz/", "assimp/<path under kAssimpRoot>"). `code` is the validator
// error the loader tolerates in that file, or "" for a file the validator finds no error in
// and the loader refuses.
struct Difference {
  const char* file;
  const char* code;
  const char* reason;
};

const char* const kUnaligned =
    "the loader copies attributes element by element, so a vertex attribute off a 4-byte "
    "boundary reads correctly (the alignment rule is for GPU vertex fetch)";
const char* const kNothingToRender =
    "a valid file holding only points or lines, or no nodes: nothing a bake can render";

const std::vector<Difference> kDifferences{
    // The loader refuses what the validator does not.
    {"bad/bad_alpha_mode.gltf", "",
     "the validator only warns about an alphaMode it does not know (VALUE_NOT_IN_LIST: a future "
     "glTF may add modes); the loader cannot render an unknown mode as the file means"},
    {"fuzz/bad_alpha_mode.gltf", "", "as bad/bad_alpha_mode.gltf"},
    {"bad/deep_hierarchy.gltf", "", "resource limit: LoadOptions::max_node_depth (1024)"},
    {"fuzz/deep_extras_300.gltf", "",
     "resource limit: JSON nested deeper than 256 levels is refused before it is parsed "
     "(check_json_depth, metadata.hpp)"},
    {"bad/index_count_not_multiple_3.gltf", "",
     "the validator warns (MESH_PRIMITIVE_INCOMPATIBLE_MODE); the loader refuses rather than "
     "drop the last, partial triangle"},
    {"bad/nan_transform.gltf", "",
     "each node's scale is finite; their product overflows, and the validator does not compose "
     "transforms"},
    {"bad/nothing_to_render.gltf", "", kNothingToRender},
    {"bad/required_extension.gltf", "",
     "the file requires KHR_draco_mesh_compression, which panorelight does not decode"},
    {"bad/symlink_outside.gltf", "",
     "the buffer is a symlink leaving the scene folder; the validator follows it, the loader "
     "reads only inside the folder"},
    {"assimp/BoxTextured-glTF-techniqueWebGL/BoxTextured.gltf", "",
     "the file requires KHR_technique_webgl, which panorelight does not implement"},
    {"assimp/draco/2CylinderEngine.gltf", "",
     "the file requires KHR_draco_mesh_compression, which panorelight does not decode"},
    {"assimp/TestNoRootNode/SceneWithoutNodes.gltf", "", kNothingToRender},
    {"assimp/glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_00.gltf", "",
     kNothingToRender},
    {"assimp/glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_01.gltf", "",
     kNothingToRender},
    {"assimp/glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_02.gltf", "",
     kNothingToRender},
    {"assimp/glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_03.gltf", "",
     kNothingToRender},
    {"assimp/glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_07.gltf", "",
     kNothingToRender},
    {"assimp/glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_08.gltf", "",
     kNothingToRender},
    {"assimp/glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_09.gltf", "",
     kNothingToRender},
    {"assimp/glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_10.gltf", "",
     kNothingToRender},
    // The loader reads what the validator reports an error in.
    {"good/textured_quad.gltf", "MESH_PRIMITIVE_ACCESSOR_UNALIGNED", kUnaligned},
    {"good/texture_transform.gltf", "MESH_PRIMITIVE_ACCESSOR_UNALIGNED", kUnaligned},
    {"assimp/BoxBadNormals-glTF-Binary/BoxBadNormals.glb", "ACCESSOR_MIN_MISMATCH",
     "the loader does not use accessor min/max (the scene's bounds come from the positions)"},
    {"assimp/BoxBadNormals-glTF-Binary/BoxBadNormals.glb", "ACCESSOR_MAX_MISMATCH",
     "the loader does not use accessor min/max (the scene's bounds come from the positions)"},
    {"assimp/BoxBadNormals-glTF-Binary/BoxBadNormals.glb", "ACCESSOR_VECTOR3_NON_UNIT",
     "shading normalizes the interpolated normal, so a stored normal's length does not matter"},
    {"assimp/ClearCoat-glTF/ClearCoatTest.gltf", "MESH_PRIMITIVE_NO_TANGENT_SPACE",
     "the loader generates tangents from the UVs when the file has none (scene.hpp)"},
};

struct Issue {
  std::string code, pointer, message;
};
struct Report {
  std::vector<Issue> errors, warnings;
};

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// The validator's JSON pointer (/materials/0/pbrMetallicRoughness) as the loader's path
// (materials[0].pbrMetallicRoughness).
std::string pointer_to_path(const std::string& pointer) {
  std::string out;
  size_t at = 0;
  while (at < pointer.size() && pointer[at] == '/') {
    size_t end = pointer.find('/', at + 1);
    std::string seg = pointer.substr(at + 1, end == std::string::npos ? end : end - at - 1);
    bool number = !seg.empty() &&
                  std::all_of(seg.begin(), seg.end(), [](char c) { return c >= '0' && c <= '9'; });
    out += number ? "[" + seg + "]" : (out.empty() ? "" : ".") + seg;
    if (end == std::string::npos) break;
    at = end;
  }
  return out;
}

struct Corpus {
  std::string label;  // "bad/", "fuzz/", ...
  std::string dir;
  bool recursive;
};

struct File {
  std::string name;  // label + path under the corpus folder
  std::string path;
};

std::vector<File> corpus_files() {
  std::vector<Corpus> corpora{{"bad/", test::data_path("bad"), false},
                              {"fuzz/", std::string(PANO_SOURCE_DIR) + "/fuzz/corpus/gltf", false},
                              {"good/", test::data_path("good"), false},
                              {"assimp/", kAssimpRoot, true}};
  // What pano-scenegen writes (the tests' and benchmarks' scenes), one of each kind.
  std::string gen = test::temp_dir("validator-scenegen");
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"sphere", "-o", gen + "/sphere.gltf"},
        {"sphere-plane", "-o", gen + "/sphere_plane.glb"},
        {"box", "-o", gen + "/box.gltf"},
        {"quad", "-o", gen + "/quad.gltf"},
        {"large", "--triangles", "20000", "-o", gen + "/large.glb"}}) {
    std::vector<std::string> a{"-q"};
    a.insert(a.end(), args.begin(), args.end());
    test::RunResult r = test::run_tool("pano-scenegen", a);
    EXPECT_EQ(r.exit_code, 0) << "pano-scenegen " << args[0] << ": " << r.err;
  }
  corpora.push_back({"scenes/", std::string(PANO_SOURCE_DIR) + "/scenes", true});
  corpora.push_back({"scenegen/", gen, false});
  std::vector<File> out;
  for (const Corpus& c : corpora) {
    std::vector<fs::path> found;
    auto take = [&](const fs::directory_entry& e) {
      std::string ext = e.path().extension().string();
      if (e.is_regular_file() && (ext == ".gltf" || ext == ".glb")) found.push_back(e.path());
    };
    if (!fs::is_directory(c.dir)) continue;  // assimp-testmodels: test_scene_models insists
    if (c.recursive)
      for (const auto& e : fs::recursive_directory_iterator(c.dir)) take(e);
    else
      for (const auto& e : fs::directory_iterator(c.dir)) take(e);
    std::sort(found.begin(), found.end());
    for (const fs::path& p : found)
      out.push_back({c.label + fs::relative(p, c.dir).string(), p.string()});
  }
  return out;
}

// Runs validate.mjs over `files`; one report per file, in order. Empty when it fails (the
// test reports why).
std::vector<Report> validate(const std::vector<File>& files, std::string* why) {
  std::string cmd =
      "node " + shell_quote(std::string(PANO_SOURCE_DIR) + "/tests/validator/validate.mjs");
  for (const File& f : files) cmd += " " + shell_quote(f.path);
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) {
    *why = "cannot run node";
    return {};
  }
  std::string out;
  char buf[65536];
  for (size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  int status = pclose(p);
  if (status != 0) {
    *why = "validate.mjs failed (status " + std::to_string(status) + ")";
    return {};
  }
  std::vector<Report> reports;
  size_t at = 0;
  while (at < out.size()) {
    size_t end = out.find('\n', at);
    if (end == std::string::npos) end = out.size();
    auto j = nlohmann::json::parse(out.substr(at, end - at));
    Report r;
    for (const char* kind : {"errors", "warnings"})
      for (const auto& i : j.at(kind))
        (std::string(kind) == "errors" ? r.errors : r.warnings)
            .push_back({i.at("code"), i.at("pointer"), i.at("message")});
    if (j.at("file") != files[reports.size()].path) {
      *why = "validate.mjs answered out of order";
      return {};
    }
    reports.push_back(std::move(r));
    at = end + 1;
  }
  if (reports.size() != files.size()) *why = "validate.mjs answered for fewer files";
  return reports;
}

bool have_validator(std::string* why) {
  std::string modules =
      std::string(PANO_SOURCE_DIR) + "/tests/validator/node_modules/gltf-validator";
  if (std::system("node --version > /dev/null 2>&1") != 0) {
    *why =
        "node not found: install Node.js (Debian: apt-get install nodejs npm), then run "
        "`npm ci --prefix tests/validator` (scripts/install-deps.sh does both)";
    return false;
  }
  if (!fs::is_directory(modules)) {
    *why =
        "the Khronos glTF-Validator is not installed: run `npm ci --prefix tests/validator` "
        "(scripts/install-deps.sh does)";
    return false;
  }
  return true;
}

const Difference* difference(const std::string& file, const std::string& code,
                             std::set<const Difference*>& used) {
  for (const Difference& d : kDifferences)
    if (file == d.file && code == d.code) {
      used.insert(&d);
      return &d;
    }
  return nullptr;
}

}  // namespace

TEST(GltfValidator, PointerToPath) {
  EXPECT_EQ(pointer_to_path(""), "");
  EXPECT_EQ(pointer_to_path("/scene"), "scene");
  EXPECT_EQ(pointer_to_path("/materials/0/pbrMetallicRoughness/baseColorTexture/index"),
            "materials[0].pbrMetallicRoughness.baseColorTexture.index");
  EXPECT_EQ(pointer_to_path("/meshes/0/primitives/1/attributes/TEXCOORD_0"),
            "meshes[0].primitives[1].attributes.TEXCOORD_0");
}

TEST(GltfValidator, LoaderAgreesWithTheKhronosValidator) {
  std::string why;
  if (!have_validator(&why)) GTEST_SKIP() << why;
  std::vector<File> files = corpus_files();
  ASSERT_GE(files.size(), 100u);  // 172 at the time of writing
  std::vector<Report> reports = validate(files, &why);
  ASSERT_EQ(reports.size(), files.size()) << why;

  std::set<const Difference*> used;
  size_t refused = 0, loaded = 0;
  for (size_t i = 0; i < files.size(); ++i) {
    const File& f = files[i];
    const Report& r = reports[i];
    SCOPED_TRACE(f.name);
    try {
      Scene s = load_scene(f.path);
      ++loaded;
      for (const Issue& e : r.errors) {
        std::string path = pointer_to_path(e.pointer);
        bool warned = !path.empty() &&
                      std::any_of(s.warnings.begin(), s.warnings.end(), [&](const std::string& w) {
                        return w.rfind(path + ":", 0) == 0;
                      });
        if (warned || difference(f.name, e.code, used)) continue;
        ADD_FAILURE() << f.name << " loads, but the validator reports " << e.code << " at '"
                      << e.pointer << "': " << e.message << "\nRefuse it, warn naming '" << path
                      << "', or add it to kDifferences with the reason.";
      }
    } catch (const Error& e) {
      ++refused;
      EXPECT_EQ(e.code(), Exit::BadInput) << e.what();
      if (r.errors.empty() && !difference(f.name, "", used))
        ADD_FAILURE() << f.name << " is refused (" << e.what()
                      << ") but the validator finds no error; accept it, or add it to "
                         "kDifferences with the reason.";
    }
  }
  // An entry for a file this machine lacks (e.g. without assimp-testmodels) is not checked.
  std::set<std::string> names;
  for (const File& f : files) names.insert(f.name);
  for (const Difference& d : kDifferences)
    EXPECT_TRUE(used.count(&d) || !names.count(d.file))
        << "kDifferences entry {" << d.file << ", '" << d.code
        << "'} matches no disagreement any more: remove it";
  std::printf("%zu files: %zu loaded, %zu refused\n", files.size(), loaded, refused);
}

namespace {

// Writes `json` as a .gltf in a fresh folder and loads it.
Scene load_json(const std::string& name, const nlohmann::json& json) {
  std::string path = test::temp_dir("schema-" + name) + "/" + name + ".gltf";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  std::string text = json.dump();
  std::fwrite(text.data(), 1, text.size(), f);
  std::fclose(f);
  return load_scene(path);
}

}  // namespace

// What the validator only warns about loads, with a Scene warning naming the property; no
// validator needed.
TEST(GltfValidator, SchemaWarningsNameTheProperty) {
  std::FILE* f = std::fopen(test::data_path("good/triangle.gltf").c_str(), "rb");
  ASSERT_TRUE(f);
  std::string text;
  char buf[4096];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) text.append(buf, n);
  std::fclose(f);
  nlohmann::json j = nlohmann::json::parse(text);
  EXPECT_TRUE(load_json("plain", j).warnings.empty());

  j["nodes"][0]["children"] = nlohmann::json::array();
  j["nodes"][0]["colour"] = "red";
  j["bufferViews"][0]["target"] = 1;
  j["nodes"][0]["extras"] = "any value";  // extras may be anything: no warning
  Scene s = load_json("warned", j);
  std::vector<std::string> want{
      "nodes[0].children: empty array (glTF 2.0 requires at least one item; read as absent)",
      "nodes[0].colour: property not defined by glTF 2.0 (ignored)",
      "bufferViews[0].target: value 1 is not one glTF 2.0 defines"};
  for (const std::string& w : want)
    EXPECT_NE(std::find(s.warnings.begin(), s.warnings.end(), w), s.warnings.end())
        << "missing warning: " << w;
  EXPECT_EQ(s.warnings.size(), want.size());

  // Many of them: the first 20, then one line counting the rest.
  for (int i = 0; i < 30; ++i) j["asset"]["x" + std::to_string(100 + i)] = i;
  s = load_json("many", j);
  ASSERT_EQ(s.warnings.size(), 21u);
  EXPECT_EQ(s.warnings.back(), "... and 13 more glTF schema warnings");
}
