// Deeply nested JSON in every kind of JSON input is refused (Error BadInput / exit 2, naming
// the file) before any parser recurses through it: 100,000 levels of arrays or objects in a
// .gltf, a .glb's JSON chunk, a light list, the bake manifest, tiles.json, fit.json,
// pack.json, the report's inputs and an EXR's pano:* metadata attribute. The whole test
// process, and every tool it starts, runs with a 1 MiB stack (set below), so a parser that
// recursed once per level would crash here instead of passing.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>
#include <sys/resource.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "panorelight/bake/manifest.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/fit/shmap.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/lights.hpp"
#include "panorelight/pack/pack.hpp"
#include "panorelight/scene/scene.hpp"
#include "panorelight/tiles/tiles.hpp"
#include "testutil.hpp"

using namespace pano;
using namespace pano::test;
namespace fs = std::filesystem;

namespace {

// 1 MiB of stack for this process and the tools it runs (children inherit the limit).
const bool kSmallStack = [] {
  rlimit r{};
  if (getrlimit(RLIMIT_STACK, &r) == 0 && (r.rlim_cur == RLIM_INFINITY || r.rlim_cur > (1 << 20))) {
    r.rlim_cur = 1 << 20;
    setrlimit(RLIMIT_STACK, &r);
  }
  return true;
}();

constexpr int kLevels = 100000;

std::string deep_arrays(int n) {
  return std::string(size_t(n), '[') + std::string(size_t(n), ']');
}

std::string deep_objects(int n) {
  std::string s;
  for (int i = 0; i < n; ++i) s += "{\"a\":";
  s += "1";
  s += std::string(size_t(n), '}');
  return s;
}

// A JSON object whose "extras" member holds `inner` (valid at the top, deep inside).
std::string with_deep_member(const std::string& head, const std::string& inner) {
  return "{" + head + "\"extras\": " + inner + "}";
}

void write(const std::string& path, const std::string& bytes) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path, std::ios::binary) << bytes;
}

std::string glb_with_json(std::string json) {
  while (json.size() % 4) json += ' ';
  auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  return "glTF" + u32(2) + u32(uint32_t(20 + json.size())) + u32(uint32_t(json.size())) +
         u32(0x4E4F534Au) + json;
}

// Expects `f` to throw Error BadInput whose message names `file` and the depth limit.
template <class F>
void expect_depth_refusal(F&& f, const std::string& file) {
  try {
    f();
    ADD_FAILURE() << file << ": accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), Exit::BadInput) << e.what();
    EXPECT_EQ(e.file(), file) << e.what();
    EXPECT_NE(std::string(e.what()).find("nested deeper than the limit of 256"), std::string::npos)
        << e.what();
  }
}

void expect_tool_refusal(const std::string& tool, const std::vector<std::string>& args,
                         const std::string& file) {
  RunResult r = run_tool(tool, args);
  EXPECT_EQ(r.exit_code, 2) << tool << " " << file << "\n" << r.err;
  EXPECT_NE(r.err.find(tool + ": error: " + file + ": JSON nested deeper"), std::string::npos)
      << r.err;
}

}  // namespace

TEST(JsonDepth, LimitAndScan) {
  ASSERT_TRUE(kSmallStack);
  EXPECT_NO_THROW(check_json_depth(deep_arrays(kMaxJsonDepth), "x.json"));
  EXPECT_NO_THROW(parse_json(deep_objects(kMaxJsonDepth), "x.json"));
  expect_depth_refusal([] { check_json_depth(deep_arrays(kMaxJsonDepth + 1), "x.json"); },
                       "x.json");
  // Brackets inside strings, escaped quotes included, are not nesting.
  std::string s = "[\"" + std::string(1000, '[') + "\\\"" + std::string(1000, '{') + "\"]";
  EXPECT_NO_THROW(parse_json(s, "x.json"));
  // An escaped backslash ends before the quote: the string closes, the brackets count.
  std::string t = "[\"\\\\\"" + std::string(300, ',') + deep_arrays(300) + "]";
  expect_depth_refusal([&] { check_json_depth(t, "t.json"); }, "t.json");
}

TEST(JsonDepth, EveryReaderRefusesInProcess) {
  const std::string d = temp_dir("json_depth_lib");
  for (const std::string& deep : {deep_arrays(kLevels), deep_objects(kLevels)}) {
    write(d + "/a.gltf",
          with_deep_member("\"asset\": {\"version\": \"2.0\"}, \"scenes\": [], ", deep));
    expect_depth_refusal([&] { load_scene(d + "/a.gltf"); }, d + "/a.gltf");
    write(d + "/a.glb",
          glb_with_json(with_deep_member("\"asset\": {\"version\": \"2.0\"}, ", deep)));
    expect_depth_refusal([&] { load_scene(d + "/a.glb"); }, d + "/a.glb");
    write(d + "/lights.json", with_deep_member("\"lights\": [], ", deep));
    expect_depth_refusal([&] { read_lights(d + "/lights.json"); }, d + "/lights.json");
    write(d + "/bake/manifest.json", deep);
    expect_depth_refusal([&] { read_manifest(d + "/bake"); }, d + "/bake/manifest.json");
    write(d + "/tiles/tiles.json", deep);
    expect_depth_refusal([&] { TileStoreReader r(d + "/tiles"); }, d + "/tiles/tiles.json");
    write(d + "/fit/fit.json", deep);
    expect_depth_refusal([&] { load_fit_shmaps(d + "/fit"); }, d + "/fit/fit.json");
    write(d + "/pack/pack.json", deep);
    expect_depth_refusal([&] { load_packed_shmaps(d + "/pack"); }, d + "/pack/pack.json");
  }
}

TEST(JsonDepth, ExrMetadataAttribute) {
  const std::string d = temp_dir("json_depth_exr");
  const std::string f = d + "/meta.exr";
  OIIO::ImageSpec spec(2, 2, 1, OIIO::TypeDesc::FLOAT);
  spec.attribute("pano:params", deep_arrays(kLevels));
  auto out = OIIO::ImageOutput::create(f);
  ASSERT_TRUE(out && out->open(f, spec));
  float px[4] = {0, 0, 0, 0};
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px));
  out->close();
  expect_depth_refusal([&] { read_image(f); }, f);
  expect_depth_refusal([&] { read_image_header(f); }, f);
}

TEST(JsonDepth, ToolsExitTwo) {
  const std::string d = temp_dir("json_depth_cli");
  const std::string deep = deep_arrays(kLevels);
  write(d + "/deep.gltf", deep);
  expect_tool_refusal("pano-bake", {d + "/deep.gltf", "-o", d + "/o1", "-q"}, d + "/deep.gltf");
  EXPECT_FALSE(fs::exists(d + "/o1/manifest.json"));
  write(d + "/deep.glb", glb_with_json(deep));
  expect_tool_refusal("pano-bake", {d + "/deep.glb", "-o", d + "/o2", "-q"}, d + "/deep.glb");
  write(d + "/lights.json", with_deep_member("\"lights\": [], ", deep));
  expect_tool_refusal(
      "pano-bake",
      {data_path("good/triangle.gltf"), "-o", d + "/o3", "--lights", d + "/lights.json", "-q"},
      d + "/lights.json");
  EXPECT_FALSE(fs::exists(d + "/o3/manifest.json"));
  write(d + "/bake/manifest.json", deep);
  expect_tool_refusal("pano-rebin", {d + "/bake", "-o", d + "/t", "-q"}, d + "/bake/manifest.json");
  write(d + "/tiles/tiles.json", deep);
  expect_tool_refusal("pano-shfit", {d + "/tiles", "-o", d + "/f", "-q"}, d + "/tiles/tiles.json");
  write(d + "/fit/fit.json", deep);
  expect_tool_refusal("pano-pack", {d + "/fit", "-o", d + "/p", "-q"}, d + "/fit/fit.json");
  write(d + "/pack/pack.json", deep);
  expect_tool_refusal("pano-relight",
                      {d + "/pack", "--lights", data_path("../../pipeline/attic.lights.json"), "-o",
                       d + "/r", "-q"},
                      d + "/pack/pack.json");
  write(d + "/out/bake/manifest.json", deep);
  expect_tool_refusal("pano-report", {d + "/out", "-o", d + "/rep", "-q"},
                      d + "/out/bake/manifest.json");
}
