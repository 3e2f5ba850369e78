// pano-report: the report of a small make build opened in headless Chromium (Debian's
// chromium): a screenshot is taken, every image loads and no script error fires (the page
// sets data-check="ok" on <html> only then); report.json holds every section, and sections
// without data say so. Bad invocations give the documented exit codes. A swept grid baked
// without a tile store (a dense grid) gets its floor by replaying its bake, and its packs are
// evaluated and compared with the main grid's.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "panorelight/bake/bake.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/fit/cpca.hpp"
#include "panorelight/fit/shfit.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/pack/pack.hpp"
#include "panorelight/report/floor.hpp"
#include "panorelight/report/report.hpp"
#include "panorelight/report/report_analysis.hpp"
#include "panorelight/report/report_data.hpp"
#include "test_make_util.hpp"
#include "testutil.hpp"

namespace fs = std::filesystem;
using namespace pano::test;

namespace {

std::string slurp(const std::string& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string chromium(const std::string& profile) {
  return "/usr/bin/chromium --headless --no-sandbox --disable-gpu "
         "--disable-background-networking --disable-component-update --disable-sync "
         "--no-first-run --disable-dev-shm-usage --user-data-dir=" +
         shq(profile) + " ";
}

class Report : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(temp_dir("report"));
    const std::string scene = small_scene(*dir_);
    // One extension the bake does not implement: its warning reaches the report's notes.
    auto g = pano::read_json_file(scene);
    g["extensionsUsed"] = {"KHR_materials_clearcoat"};
    std::ofstream(scene) << g.dump(1);
    ShellResult r = run_make(scene, *dir_ + "/out", {}, "report");
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string* dir_;
};
std::string* Report::dir_ = nullptr;

TEST_F(Report, JsonHasEverySectionFromMeasuredData) {
  const auto j = pano::read_json_file(*dir_ + "/out/report/report.json");
  ASSERT_EQ(j["scenes"].size(), 1u);
  const auto& s = j["scenes"][0];
  // The bake's scene warnings (manifest params.scene_warnings) are listed among the notes.
  bool noted = false;
  for (const auto& n : s["notes"])
    noted |= n.get<std::string>() ==
             "scene: extension KHR_materials_clearcoat is not supported: ignored";
  EXPECT_TRUE(noted) << s["notes"].dump();
  for (const char* k :
       {"error_vs_k", "rate_distortion", "gl", "grids", "directions", "cases", "hemisphere",
        "quantisation", "recommendation", "adaptive_k", "evaluations"})
    EXPECT_TRUE(s.contains(k)) << k;
  // The occluder proxy: its bytes and its shadows measured against the full scene at every
  // held-out light (bake/occluders_check.hpp), within the issue's 0.5%.
  ASSERT_TRUE(s["proxy"].is_object()) << s["proxy"].dump();
  EXPECT_GT(s["proxy"]["bytes"].get<uint64_t>(), 0u);
  ASSERT_TRUE(s["proxy"]["agreement"].is_object()) << s["proxy"].dump();
  EXPECT_EQ(s["proxy"]["agreement"]["lights"].size(), s["heldout_lights"].size());
  EXPECT_LE(s["proxy"]["agreement"]["worst_fraction"].get<double>(), 0.005);
  // The k sweep (1, 4, 9) plus the main fit (16) of lsq.
  EXPECT_EQ(s["error_vs_k"]["lsq"].size(), 4u);
  // PSNR grows with k on this smooth scene's directional lights (k = 1 is a constant per
  // pixel, far from a lit sphere's shading).
  EXPECT_LT(s["error_vs_k"]["lsq"][0]["psnr_db"].get<double>(),
            s["error_vs_k"]["lsq"][3]["psnr_db"].get<double>());
  // pano-relight's compare.json and the report's own evaluation agree (same formulas; 1e-6 dB
  // allows printing/rounding noise only).
  EXPECT_LT(s["cross_check_max_psnr_diff_db"].get<double>(), 1e-6);
  EXPECT_TRUE(s["gl"].is_null());  // VERIFY=0: no GL data, stated as such
  // Makefile.assets' default budget metric and budget, stated in the params, the rule and the
  // recommendation; every metric stays reported in the k table.
  EXPECT_EQ(j["params"]["metric"], "srgb-psnr");
  EXPECT_EQ(j["budget"]["metric"], "srgb-psnr");
  EXPECT_EQ(j["budget"]["budget"].get<double>(), 30.0);
  EXPECT_NE(j["budget_rule"].get<std::string>().find("srgb-psnr"), std::string::npos);
  EXPECT_EQ(s["recommendation"]["metric"], "srgb-psnr");
  for (const char* k : {"psnr_db", "srgb_psnr_db", "ssim", "rel_rmse"})
    EXPECT_TRUE(s["error_vs_k"]["lsq"][0].contains(k)) << k;
  const std::string html = slurp(*dir_ + "/out/report/index.html");
  EXPECT_NE(html.find("GL: no data"), std::string::npos);
  EXPECT_NE(html.find("No hemisphere grid was baked"), std::string::npos);
}

// pano-glview --verify --bench's log of the traced pack (Makefile.assets' verify/traced/, VERIFY=1)
// becomes report.json's gl.traced: frames, frames verified, the traced bench lines and the worst
// frame's share of pixels past the per-pixel bound (the shadow-map edges), with no main log.
TEST_F(Report, ReadsTheTracedPacksGlVerifyLog) {
  const std::string out = *dir_ + "/out", log = out + "/verify/traced/verify.jsonl";
  fs::create_directories(out + "/verify/traced");
  std::ofstream(log)
      << R"({"frame":0,"light":"directional","verify":{"ok":true,"pixels_over":30,"pixels":1024}})"
      << "\n"
      << R"({"frame":1,"light":"point","verify":{"ok":true,"pixels_over":5,"pixels":1024}})"
      << "\n"
      << R"({"bench":"glview","basis":"traced","path":"modern","light":"directional","fps":2.5,)"
      << R"("ms_per_frame":400,"renderer":"test"})"
      << "\n";
  pano::ReportOptions o;
  o.outs = {out};
  o.out_dir = *dir_ + "/report-traced-gl";
  o.fps_seconds = 0.01;
  const auto s = pano::build_report(o, "test_report")["scenes"][0];
  fs::remove_all(out + "/verify/traced");
  ASSERT_TRUE(s["gl"].is_object()) << s["gl"].dump();
  const auto& t = s["gl"]["traced"];
  EXPECT_EQ(t["frames"], 2);
  EXPECT_EQ(t["frames_verified"], 2);
  EXPECT_EQ(t["bench"].size(), 1u);
  EXPECT_DOUBLE_EQ(t["max_edge_fraction"].get<double>(), 30.0 / 1024.0);
  EXPECT_NE(slurp(o.out_dir + "/index.html").find("the traced u8 pack"), std::string::npos);
}

TEST_F(Report, OpensInHeadlessChromiumWithEveryImageLoaded) {
  if (!fs::exists("/usr/bin/chromium"))
    GTEST_SKIP() << "/usr/bin/chromium missing: apt-get install chromium (CI installs it: "
                    "scripts/install-deps.sh)";
  const std::string url = "file://" + fs::absolute(*dir_ + "/out/report/index.html").string();
  ShellResult dom =
      run_shell(chromium(*dir_ + "/profile1") + "--virtual-time-budget=10000 --dump-dom " +
                shq(url) + " 2>/dev/null");
  ASSERT_EQ(dom.exit_code, 0) << dom.output;
  EXPECT_NE(dom.output.find("data-check=\"ok\""), std::string::npos) << dom.output.substr(0, 400);
  const std::string png = *dir_ + "/shot.png";
  ShellResult shot = run_shell(chromium(*dir_ + "/profile2") +
                               "--enable-logging=stderr --v=0 --window-size=1280,900 "
                               "--screenshot=" +
                               shq(png) + " " + shq(url));
  ASSERT_EQ(shot.exit_code, 0) << shot.output;
  // No console error or uncaught exception from the page itself.
  EXPECT_EQ(shot.output.find("Uncaught"), std::string::npos) << shot.output;
  EXPECT_EQ(shot.output.find("Failed to load resource"), std::string::npos) << shot.output;
  ASSERT_TRUE(fs::exists(png));
  const pano::Image h = pano::read_image_header(png);
  EXPECT_EQ(h.width, 1280);
  EXPECT_EQ(h.height, 900);
}

// ---- the budget rule on synthetic evaluations (no build needed) ----------------------------

pano::MapsEval pack_eval(int k, uint64_t bytes, double psnr, double srgb, double rel, double ssim) {
  pano::MapsEval e;
  e.kind = "pack";
  e.format = "u8";
  e.method = "lsq";
  e.k = k;
  e.bytes = bytes;
  e.psnr_dir = psnr;
  e.srgb_psnr_dir = srgb;
  e.rel_rmse_dir = rel;
  e.ssim_dir = ssim;
  return e;
}

// The attic's situation: linear PSNR flat over k (35 dB), the visible-error metrics improving.
pano::OutData flat_psnr_set() {
  pano::OutData d;
  d.grid = "latlong:16x32";
  d.evals.push_back(pack_eval(1, 100, 35.0, 22.0, 0.60, 0.30));
  d.evals.push_back(pack_eval(4, 400, 35.1, 27.0, 0.35, 0.45));
  d.evals.push_back(pack_eval(9, 900, 35.2, 31.0, 0.18, 0.60));
  d.evals.push_back(pack_eval(16, 1600, 35.3, 33.0, 0.12, 0.72));
  pano::MapsEval other_grid = pack_eval(2, 10, 50, 50, 0.01, 0.99);  // not the main grid
  other_grid.grid = "hemi-latlong:8x32";
  d.evals.push_back(other_grid);
  return d;
}

TEST(ReportBudget, RecommendsTheSmallestPackMeetingTheChosenMetric) {
  const pano::OutData d = flat_psnr_set();
  auto rec_k = [&](const std::string& metric, double budget) {
    const pano::Recommendation r = pano::recommend(d, pano::report_budget(metric, budget));
    return r.met ? d.evals[r.eval].k : -1;
  };
  EXPECT_EQ(rec_k("psnr", 30), 1);       // linear PSNR: met by everything, so k = 1
  EXPECT_EQ(rec_k("srgb-psnr", 30), 9);  // 22, 27 < 30 <= 31
  EXPECT_EQ(rec_k("srgb-psnr", 31), 9);  // the boundary counts as met (>=)
  EXPECT_EQ(rec_k("rel-rmse", 0.2), 9);  // lower is better: 0.18 <= 0.2
  EXPECT_EQ(rec_k("rel-rmse", 0.12), 16);
  EXPECT_EQ(rec_k("ssim", 0.5), 9);
}

TEST(ReportBudget, SaysNoneWhenNothingMeetsIt) {
  const pano::OutData d = flat_psnr_set();
  const pano::Recommendation r = pano::recommend(d, pano::report_budget("srgb-psnr", 40));
  EXPECT_FALSE(r.met);
  EXPECT_EQ(r.eval, -1);
  ASSERT_GE(r.best, 0);
  EXPECT_EQ(d.evals[r.best].k, 16);  // the best in the metric (33 dB), not the other grid's
  const pano::Recommendation q = pano::recommend(d, pano::report_budget("rel-rmse", 0.05));
  EXPECT_FALSE(q.met);
  ASSERT_GE(q.best, 0);
  EXPECT_EQ(d.evals[q.best].k, 16);  // lowest rel-rmse (0.12)
}

TEST(ReportBudget, RefusesBudgetsTheMetricCannotTake) {
  EXPECT_THROW(pano::report_budget("ssim", 2), pano::Error);
  EXPECT_THROW(pano::report_budget("rel-rmse", 0), pano::Error);
  EXPECT_THROW(pano::report_budget("psnr-ish", 30), pano::Error);
  EXPECT_THROW(pano::report_budget("srgb-psnr", INFINITY), pano::Error);
  EXPECT_NO_THROW(pano::report_budget("ssim", 0.9));
}

TEST(ReportBudget, AdaptiveKCountsOnlyTilesMeetingTheBudget) {
  pano::OutData d;
  d.grid = "latlong:16x32";
  d.heldout.width = 64;  // 4 tiles of 16x16 in a row
  d.heldout.height = 16;
  // Per tile sRGB MSE for k = 1, 4, 9 (PSNR = -10 log10 MSE): tile 0 reaches 30 dB at k = 4,
  // tile 1 never (at best 23 dB), tile 2 at k = 1, tile 3 has no hit pixel (NaN).
  const double nan = pano::kNaN;
  const std::vector<std::vector<double>> mse = {
      {1e-2, 1e-1, 1e-3, nan}, {1e-3, 1e-2, 1e-4, nan}, {1e-4, 5e-3, 1e-5, nan}};
  const int ks[] = {1, 4, 9};
  for (int i = 0; i < 3; ++i) {
    pano::MapsEval f;
    f.kind = "fit";
    f.method = "lsq";
    f.k = ks[i];
    f.tile_srgb_mse = mse[i];
    f.tile_nmse = {1e-6, 1e-6, 1e-6, nan};  // linear PSNR 60 dB everywhere: met at k = 1
    d.evals.push_back(f);
  }
  const pano::AdaptiveK a = pano::adaptive_k(d, pano::report_budget("srgb-psnr", 30));
  ASSERT_EQ(a.ks, (std::vector<int>{1, 4, 9}));
  EXPECT_EQ(a.tile_k, (std::vector<int>{4, 0, 1, 0}));
  EXPECT_EQ(a.tile_met, (std::vector<int>{1, 0, 1, 2}));
  EXPECT_EQ(a.tiles_met, 2);
  EXPECT_EQ(a.tiles_not_met, 1);
  EXPECT_EQ(a.k_uniform, 4);
  // Only tiles 0 and 2 count: 256 pixels · (4 + 1) · 3 bytes against 256 · 2 · 4 · 3 (exact).
  EXPECT_EQ(a.bytes_adaptive, 256.0 * 5 * 3);
  EXPECT_EQ(a.bytes_uniform, 256.0 * 2 * 4 * 3);
  const pano::AdaptiveK p = pano::adaptive_k(d, pano::report_budget("psnr", 30));
  EXPECT_EQ(p.tile_k, (std::vector<int>{1, 1, 1, 0}));
  EXPECT_EQ(p.tiles_not_met, 0);
}

// ---- a swept grid without a tile store (the dense grids' layout), in-process -------------

// Bakes `scene` (camera 'viewpoint') at 64x16 on `grid` with the held-out lights of `lights`
// into `bake`: no ref/, and a fused tile store in `tiles` unless it is "".
void bake_small(const std::string& scene, const std::string& bake, const std::string& grid,
                const std::string& lights, const std::string& tiles) {
  pano::BakeOptions o;
  o.pano.width = 64;
  o.pano.height = 16;
  o.grid = grid;
  o.camera = "viewpoint";
  o.lights = {lights};
  o.write_ref = false;
  o.tiles_dir = tiles;
  pano::Progress p;
  pano::bake(scene, bake, o, "test_report", p, nullptr);
}

// OUT with a main bake, tiles, SH k=1 fit and u8 pack, and three swept grids without tiles:
// grid-latlong-8x16 (CPCA fit and u8 pack, fitted from a tile store kept outside OUT: as
// pano-fit streams a dense bake), grid-fibonacci-24 (a bake only: no fits, no packs) and
// grid-latlong-2x4 (a bake whose scene is gone: no floor, a note). report.json: the swept
// grids' floors (replayed) with evaluate_floor's figures on the same bake's tiles, the grid
// pack in the comparison, on the rate-distortion chart and a candidate of the recommendation.
TEST(ReportGrid, GridWithoutTilesHasItsFloorAndItsPacksEvaluated) {
  const std::string dir = temp_dir("report-grid");
  const std::string scene = small_scene(dir);
  const std::string out = dir + "/out", sw = out + "/sweep";
  {
    std::vector<pano::Light> ls;
    for (glm::dvec3 d :
         {glm::dvec3(0.3, 0.8, 0.5), glm::dvec3(-0.6, 0.5, 0.2), glm::dvec3(0.1, 0.9, -0.4)}) {
      pano::Light l;
      l.direction = glm::normalize(d);
      ls.push_back(l);
    }
    pano::Light pt;
    pt.type = pano::LightType::Point;
    pt.position = {1, 3, 1};
    pt.intensity = 5;
    ls.push_back(pt);
    std::ofstream(dir + "/lights.json") << pano::lights_to_json(ls).dump();
  }
  const std::string lights = dir + "/lights.json";
  bake_small(scene, out + "/bake", "latlong:4x8", lights, out + "/tiles");
  pano::FitOptions fo;
  fo.k = 1;
  pano::fit_tile_store(out + "/tiles", out + "/fit", fo, "test_report", [](const std::string&) {});
  pano::pack_shmaps(out + "/fit", out + "/pack", pano::PackOptions{}, "test_report");
  const std::string g = sw + "/grid-latlong-8x16";
  bake_small(scene, g + "/bake", "latlong:8x16", lights, dir + "/outside/tiles");
  pano::CpcaOptions co;
  co.clusters = 2;
  co.terms = 2;
  co.reduce = 8;
  pano::fit_cpca(dir + "/outside/tiles", g + "/fit-cpca-c2-t2", co, "test_report");
  pano::pack_cpca(g + "/fit-cpca-c2-t2", g + "/pack-u8-cpca-c2-t2", pano::PackFormat::U8, 9,
                  "test_report");
  bake_small(scene, sw + "/grid-fibonacci-24/bake", "fibonacci:24", lights, "");
  {  // a bake of a scene copy that is then removed
    fs::create_directories(dir + "/gone");
    for (const char* f : {"sp.gltf", "sp.bin"}) fs::copy_file(dir + "/" + f, dir + "/gone/" + f);
    bake_small(dir + "/gone/sp.gltf", sw + "/grid-latlong-2x4/bake", "latlong:2x4", lights, "");
    fs::remove_all(dir + "/gone");
  }
  ASSERT_FALSE(fs::exists(g + "/tiles"));

  auto report = [&](double budget) {
    pano::ReportOptions o;
    o.outs = {out};
    o.out_dir = out + "/report";
    o.budget = budget;
    o.fps_seconds = 0.01;
    return pano::build_report(o, "test_report")["scenes"][0];
  };
  const auto s = report(30);
  // The floors: main (tiles), then the swept grids in folder order; the one whose scene is
  // gone has none, and says why.
  const auto& fl = s["floor"];
  ASSERT_EQ(fl.size(), 3u) << s["notes"].dump();
  EXPECT_EQ(fl[0]["scope"], "main");
  EXPECT_EQ(fl[0]["source"], "tiles");
  EXPECT_EQ(fl[1]["scope"], "sweep/grid-fibonacci-24");
  EXPECT_EQ(fl[2]["scope"], "sweep/grid-latlong-8x16");
  EXPECT_EQ(fl[2]["spec"], "latlong:8x16");
  for (size_t i : {1, 2}) {
    EXPECT_EQ(fl[i]["source"], "replay");
    EXPECT_TRUE(fl[i]["tiles"].is_null());
    EXPECT_EQ(fl[i]["lights"].size(), 3u);
    EXPECT_TRUE(fl[i]["mean"]["srgb_psnr"].is_number()) << fl[i].dump();
  }
  const pano::FloorEval ft = pano::evaluate_floor(dir + "/outside/tiles", g + "/bake");
  EXPECT_EQ(fl[2]["mean"]["srgb_psnr"].get<double>(), ft.srgb_psnr);
  EXPECT_EQ(fl[2]["mean"]["rel_rmse"].get<double>(), ft.rel_rmse);
  EXPECT_TRUE(fl[2]["best_fit"].is_object());  // the grid's CPCA fit
  EXPECT_TRUE(fl[1]["best_fit"].is_null());
  bool noted = false;
  for (const auto& n : s["notes"]) {
    const std::string t = n.get<std::string>();
    noted |= t.find("sweep/grid-latlong-2x4: no floor:") == 0 && t.find("not found") != t.npos;
  }
  EXPECT_TRUE(noted) << s["notes"].dump();
  // The grid's pack: evaluated on its grid, in the comparison and on the chart.
  const std::string label = "sweep/grid-latlong-8x16/pack-u8-cpca-c2-t2";
  const nlohmann::ordered_json* gp = nullptr;
  const nlohmann::ordered_json* mp = nullptr;
  for (const auto& m : s["comparison"]["models"]) {
    if (m["dir"] == label) gp = &m;
    if (m["dir"] == "pack") mp = &m;
  }
  ASSERT_TRUE(gp && mp) << s["comparison"].dump();
  EXPECT_EQ((*gp)["grid"], "latlong:8x16");
  EXPECT_EQ((*gp)["basis"], "cpca");
  EXPECT_EQ((*mp)["grid"], "latlong:4x8");
  EXPECT_TRUE((*gp)["srgb_psnr_directional_mean_db"].is_number());
  bool in_evals = false;
  for (const auto& e : s["evaluations"]) in_evals |= e["dir"] == label && e["scope"] == "grid";
  EXPECT_TRUE(in_evals);
  const std::string gpl = slurp(out + "/report/charts/s0-rate_distortion.gp");
  EXPECT_NE(gpl.find("cpca u8 latlong:8x16"), std::string::npos) << gpl;
  EXPECT_NE(gpl.find("floor latlong:8x16"), std::string::npos) << gpl;
  // A candidate of the recommendation: the only one meeting the budget when it is the better,
  // else (both meeting) the smaller.
  const double vg = (*gp)["value"], vm = (*mp)["value"];
  const uint64_t bg = (*gp)["bytes"], bm = (*mp)["bytes"];
  std::printf("main SH k=1 u8: %llu bytes %.2f dB; grid CPCA 2x2 u8: %llu bytes %.2f dB\n",
              (unsigned long long)bm, vm, (unsigned long long)bg, vg);
  ASSERT_TRUE(vg > vm || bg < bm) << "the grid's pack is neither better nor smaller";
  const auto r = report(vg)["recommendation"];
  EXPECT_TRUE(r["meets_budget"].get<bool>()) << r.dump();
  EXPECT_EQ(r["folder"], g + "/pack-u8-cpca-c2-t2") << r.dump();
  EXPECT_EQ(r["grid"], "latlong:8x16");
  EXPECT_EQ(r["grid_lights"].get<size_t>(), 128u);
}

TEST(ReportCli, RefusesBadInvocations) {
  const std::string dir = temp_dir("report-cli");
  EXPECT_EQ(run_tool("pano-report", {"-o", dir + "/r"}).exit_code, 1);   // no OUT
  const RunResult r = run_tool("pano-report", {dir, "-o", dir + "/r"});  // not a build folder
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("pano-report: error: "), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/r/report.json"));
  // An unknown metric and a budget the metric cannot take are usage errors.
  EXPECT_EQ(run_tool("pano-report", {dir, "-o", dir + "/r", "--metric", "bogus"}).exit_code, 1);
  const RunResult s =
      run_tool("pano-report", {dir, "-o", dir + "/r", "--metric", "ssim", "--budget", "2"});
  EXPECT_EQ(s.exit_code, 1) << s.err;
  EXPECT_NE(s.err.find("ssim"), std::string::npos) << s.err;
}

}  // namespace
