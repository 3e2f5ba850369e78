// pano-bake on every scene of the bad-input corpus (tests/data/bad, see test_scene_bad.cpp):
// exit 2 (bad input), stderr starting "pano-bake: error: <file>: ", and no file left in the
// output folder (no half-written or temporary output that make would take for done).
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "testutil.hpp"

namespace fs = std::filesystem;

namespace {

std::vector<std::string> bad_scenes() {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(pano::test::data_path("bad"))) {
    std::string ext = e.path().extension().string();
    if (ext == ".gltf" || ext == ".glb") out.push_back(e.path().filename().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::string> files_under(const std::string& dir) {
  std::vector<std::string> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (!e.is_directory()) out.push_back(e.path().string());
  return out;
}

}  // namespace

// One test per file (ctest can run them in parallel; each is one pano-bake process).
class BakeBadInput : public ::testing::TestWithParam<std::string> {};

TEST_P(BakeBadInput, Exits2WithNamedErrorAndNoOutput) {
  const std::string name = GetParam();
  std::string path = pano::test::data_path("bad/" + name);
  std::string tmp = pano::test::temp_dir("bake-bad-" + name);
  std::string out = tmp + "/bake";
  // Tiny panorama and grid: if a file were wrongly accepted, the bake stays short.
  auto r = pano::test::run_tool("pano-bake",
                                {path, "-o", out, "--size", "8x4", "--grid", "latlong:2x4", "-q"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  std::string prefix = "pano-bake: error: " + path + ": ";
  EXPECT_EQ(r.err.substr(0, prefix.size()), prefix) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line expected:\n" << r.err;
  std::vector<std::string> left = files_under(tmp);
  EXPECT_TRUE(left.empty()) << left.size() << " file(s) left, e.g. " << left.front();
}

INSTANTIATE_TEST_SUITE_P(Corpus, BakeBadInput, ::testing::ValuesIn(bad_scenes()),
                         [](const ::testing::TestParamInfo<std::string>& param_info) {
                           std::string n = param_info.param;
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

TEST(BakeBadInputCorpus, HasTheCases) {
  EXPECT_GE(bad_scenes().size(), 25u);
}

TEST(BakeBadInputCorpus, MissingSceneIsIoError) {
  std::string tmp = pano::test::temp_dir("bake-missing-scene");
  std::string path = pano::test::data_path("bad/no_such_scene.gltf");
  auto r = pano::test::run_tool("pano-bake", {path, "-o", tmp + "/bake", "-q"});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_EQ(r.err.rfind("pano-bake: error: " + path + ": ", 0), 0u) << r.err;
  EXPECT_TRUE(files_under(tmp).empty());
}
