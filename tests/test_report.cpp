// pano-report: the report of a small make build opened in headless Chromium (Debian's
// chromium): a screenshot is taken, every image loads and no script error fires (the page
// sets data-check="ok" on <html> only then); report.json holds every section, and sections
// without data say so. Bad invocations give the documented exit codes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "panorelight/image.hpp"
#include "panorelight/metadata.hpp"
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
  for (const char* k :
       {"error_vs_k", "rate_distortion", "gl", "grids", "directions", "cases", "hemisphere",
        "quantisation", "recommendation", "adaptive_k", "evaluations"})
    EXPECT_TRUE(s.contains(k)) << k;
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
  const std::string html = slurp(*dir_ + "/out/report/index.html");
  EXPECT_NE(html.find("GL: no data"), std::string::npos);
  EXPECT_NE(html.find("No hemisphere grid was baked"), std::string::npos);
}

TEST_F(Report, OpensInHeadlessChromiumWithEveryImageLoaded) {
  ASSERT_TRUE(fs::exists("/usr/bin/chromium")) << "chromium is installed by install-deps.sh";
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

TEST(ReportCli, RefusesBadInvocations) {
  const std::string dir = temp_dir("report-cli");
  EXPECT_EQ(run_tool("pano-report", {"-o", dir + "/r"}).exit_code, 1);   // no OUT
  const RunResult r = run_tool("pano-report", {dir, "-o", dir + "/r"});  // not a build folder
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("pano-report: error: "), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/r/report.json"));
}

}  // namespace
