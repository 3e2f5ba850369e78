// Integration test of Makefile.assets: the make-driven build on a small scene (sphere on a
// plane, 64x16 cylindrical, latlong:8x16 grid) in a temporary folder: every stage's output
// exists, a second make rebuilds nothing, and a new K re-runs the fit but not the bake; make -n
// and make clean write nothing, and a rebuilt tool re-runs its stage; `dense` plans a grid
// without a tile store (bake --no-ref, pano-fit from the bake folder, packs, the report) and is
// not part of `all`.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/metadata.hpp"
#include "test_make_util.hpp"
#include "testutil.hpp"

namespace fs = std::filesystem;
using namespace pano::test;

namespace {

std::map<std::string, fs::file_time_type> mtimes(const std::string& dir) {
  std::map<std::string, fs::file_time_type> m;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) m[e.path().string()] = e.last_write_time();
  return m;
}

TEST(Make, BuildsNothingTwiceAndKReRunsOnlyTheFit) {
  const std::string dir = temp_dir("make");
  const std::string scene = small_scene(dir);
  ASSERT_TRUE(fs::exists(scene));
  const std::string out = dir + "/out";

  // First build, in parallel (-j2: the stages are a chain, the sweep fans out).
  ShellResult r = run_make(scene, out, {}, "all", "-j2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f :
       {"bake/manifest.json", "bake/heldout/heldout.json", "tiles/tiles.json", "fit/fit.json",
        "fit/shmaps.exr", "pack/pack.json", "relight/relight.json", "relight/compare.json",
        "report/report.json", "report/index.html", "sweep/fit-lsq-k1/fit.json",
        "sweep/fit-lsq-k9/fit.json", "sweep/pack-u8-k4/pack.json"})
    EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  EXPECT_EQ(pano::read_json_file(out + "/fit/fit.json")["k"], 16);

  // Up to date: make -q says so, and a real second make touches no file.
  r = run_make(scene, out, {}, "all", "-q");
  EXPECT_EQ(r.exit_code, 0) << "make -q: something is out of date\n" << r.output;
  const auto before = mtimes(out);
  r = run_make(scene, out, {}, "all");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(mtimes(out), before) << r.output;

  // A new K: the fit and what follows re-run, the bake and the tiles do not.
  r = run_make(scene, out, {"K=9"}, "report");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto after = mtimes(out);
  for (const char* f : {"bake/manifest.json", "tiles/tiles.json", "bake/heldout/0000.exr"})
    EXPECT_EQ(after.at(out + "/" + f), before.at(out + "/" + f)) << f << " was rebuilt";
  for (const char* f :
       {"fit/fit.json", "pack/pack.json", "relight/relight.json", "report/report.json"})
    EXPECT_NE(after.at(out + "/" + f), before.at(out + "/" + f)) << f << " was not rebuilt";
  EXPECT_EQ(pano::read_json_file(out + "/fit/fit.json")["k"], 9);
  EXPECT_EQ(run_make(scene, out, {"K=9"}, "report", "-q").exit_code, 0);

  // A new grid re-runs the bake.
  r = run_make(scene, out, {"K=9", "GRID=latlong:6x12"}, "fit");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(fs::last_write_time(out + "/bake/manifest.json"),
            after.at(out + "/bake/manifest.json"));
  EXPECT_EQ(pano::read_json_file(out + "/bake/manifest.json")["grid"]["spec"], "latlong:6x12");
}

// make -n and make clean write nothing (the parameter stamps included); a rebuilt tool re-runs
// its stage and what follows, not what comes before. The tools are this build's, linked into a
// folder of the test's own (BIN=) where pano-pack is a copy whose time the test sets.
TEST(Make, DryRunAndCleanWriteNothingAndARebuiltToolReRunsItsStage) {
  const std::string dir = temp_dir("make-tools");
  const std::string scene = small_scene(dir);
  ASSERT_TRUE(fs::exists(scene));
  const std::string out = dir + "/out", bin = dir + "/bin";
  fs::create_directories(bin);
  for (const auto& e : fs::directory_iterator(PANO_BIN_DIR)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("pano-", 0) != 0) continue;
    if (name == "pano-pack")
      fs::copy_file(e.path(), bin + "/" + name);
    else
      fs::create_symlink(e.path(), bin + "/" + name);
  }
  const std::string BIN = "BIN=" + bin;

  ShellResult r = run_make(scene, out, {BIN}, "pack", "-n");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("pano-bake"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out)) << "make -n wrote into OUT";
  r = run_make(scene, out, {BIN}, "clean");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(out)) << "make clean wrote into OUT";

  r = run_make(scene, out, {BIN}, "pack");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto before = mtimes(out);
  // A changed parameter under make -n: the plan shows the fit, the stamp keeps its value.
  const std::string fit_stamp = pano::read_file(out + "/.params/fit");
  r = run_make(scene, out, {BIN, "K=9"}, "pack", "-n");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("-k 9"), std::string::npos) << r.output;
  EXPECT_EQ(pano::read_file(out + "/.params/fit"), fit_stamp);
  EXPECT_EQ(mtimes(out), before);

  // pano-pack rebuilt (its binary newer than the pack): the pack re-runs, the fit does not.
  fs::last_write_time(bin + "/pano-pack", fs::file_time_type::clock::now());
  EXPECT_EQ(run_make(scene, out, {BIN}, "pack", "-q").exit_code, 1);
  r = run_make(scene, out, {BIN}, "pack");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto after = mtimes(out);
  EXPECT_NE(after.at(out + "/pack/pack.json"), before.at(out + "/pack/pack.json"));
  for (const char* f : {"bake/manifest.json", "tiles/tiles.json", "fit/fit.json"})
    EXPECT_EQ(after.at(out + "/" + f), before.at(out + "/" + f)) << f << " was rebuilt";
  EXPECT_EQ(run_make(scene, out, {BIN}, "pack", "-q").exit_code, 0);

  r = run_make(scene, out, {BIN}, "clean");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

// `dense` (make -n: the plan only; the streamed fit is pano-fit's, tested with it): per
// DENSE_GRIDS grid a bake with --no-ref and the main bake's settings, per DENSE_CPCA model a
// cpca fit of the bake folder and its DENSE_FORMATS packs, then the report; `all` plans none
// of it.
TEST(Make, DensePlansABakeWithoutTilesItsStreamedFitsAndPacks) {
  const std::string dir = temp_dir("make-dense");
  const std::string scene = small_scene(dir);
  const std::string out = dir + "/out", g = out + "/sweep/grid-latlong-16x32";
  const std::vector<std::string> vars = {"DENSE_GRIDS=latlong:16x32", "DENSE_CPCA=4x2 8x1"};
  ShellResult r = run_make(scene, out, vars, "dense", "-n");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(out)) << "make -n wrote into OUT";
  auto has = [&](const std::string& s) { return r.output.find(s) != std::string::npos; };
  EXPECT_TRUE(has("pano-bake " + scene + " -o " + g +
                  "/bake --grid latlong:16x32 --size 64x16 "
                  "--mapping cylindrical --camera viewpoint"))
      << r.output;
  EXPECT_TRUE(has("--no-ref")) << r.output;
  EXPECT_FALSE(has(g + "/tiles")) << r.output;
  for (const char* m : {"fit-cpca-c4-t2 --basis cpca --clusters 4 --terms 2",
                        "fit-cpca-c8-t1 --basis cpca --clusters 8 --terms 1"})
    EXPECT_TRUE(has("pano-fit " + g + "/bake -o " + g + "/" + m)) << m << "\n" << r.output;
  for (const char* p : {"pack-u8-cpca-c4-t2 --format u8", "pack-half-cpca-c4-t2 --format half",
                        "pack-u8-cpca-c8-t1 --format u8", "pack-half-cpca-c8-t1 --format half"})
    EXPECT_TRUE(has("-o " + g + "/" + p)) << p << "\n" << r.output;
  EXPECT_TRUE(has("pano-report " + out + " -o " + out + "/report")) << r.output;
  EXPECT_TRUE(has("touch " + out + "/report/.dense-report")) << r.output;
  r = run_make(scene, out, vars, "all", "-n");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(has("grid-latlong-16x32")) << r.output;
  EXPECT_FALSE(has("--no-ref")) << r.output;
}

}  // namespace
