// The report's WebGL2 viewer (report/viewer.hpp) in a real browser: headless Chromium with
// SwiftShader's WebGL2, driven by tests/browser/viewer_harness.py (a local http.server; the page
// loads tests/browser/viewer_test.js, which posts the canvas back). Label `browser`.
//
// Viewer.MatchesPanoRelightOnTheAttic: a 256x64 attic build (Makefile.assets, about 30 s); for
// every model the page offers and every held-out light (directional, and point lights by the
// model's own basis: pano-relight --point-model seed), the page's canvas in the flat view at
// exposure 1 against pano-relight --preview's PNG of the same model and light: at most
// 0.1 % of the pixels may differ by more than 1/255 in a channel. The traced model (its shadows
// from a sun depth map or a distance cube of the occluder proxy in the page, rays on the CPU)
// by the rule for shadow-mapped models: pixels within one pixel of a shadow edge of
// pano-relight's direct light (its copy of the pack without the indirect model) that are off
// are left out of that 0.1 % and counted, at most 0.5 % of the pixels. The same page with GLSL
// snippets perturbed (shaders.js: the SH constant Y_0, the grid taps' weights, the sun map's
// look-up) must fail it for every model, and with the sun map's look-up alone perturbed for the
// traced model. The truth view at a held-out light's exposure must give back the report's truth
// PNG, and the look-around view looking level at a bright column must see that column of the
// flat view. The page must log nothing to the console, every control must change the image, and
// opened from file:// it must name the command that serves it. PANO_VIEWER_PERTURB=1 runs every
// check on the perturbed page (the test then fails).
// Viewer.FramesPerSecondAt1024x256: on make all's out/attic (skipped when it is not built), the
// same comparison at full size, each model's frames/s (relight + display passes at 1024x256, each
// frame finished by a 1-pixel read) into out/attic/bench/viewer-fps.json (the report shows it when
// it is next written: pano-report reads OUT/bench/viewer-fps.json) and Chromium's screenshot of
// the page (PANO_VIEWER_SCREENSHOT: where to write it; README's docs/viewer.png was made so).
// PANO_VIEWER_OUT: another scene build than out/attic.
// Chromium missing is a failure, not a skip: install it (scripts/install-deps.sh).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include <fmt/format.h>

#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/io/image.hpp"
#include "test_make_util.hpp"
#include "testutil.hpp"

namespace fs = std::filesystem;
using namespace pano;

namespace {

std::string chromium() {
  if (const char* c = std::getenv("PANO_CHROMIUM")) return c;
  for (const char* n : {"chromium", "chromium-browser", "google-chrome"})
    if (auto p = test::find_on_path(n)) return *p;
  return {};
}

// Runs the harness on `report` (results into `out`); true when the page posted its summary.
bool run_viewer(const std::string& report, const std::string& out, const std::string& query,
                std::string& log) {
  const std::string cmd =
      "python3 " + test::shq(std::string(PANO_SOURCE_DIR) + "/tests/browser/viewer_harness.py") +
      " --root " + test::shq(report) + " --out " + test::shq(out) + " --chromium " +
      test::shq(chromium()) + " --timeout 300 --query " + test::shq(query);
  test::ShellResult r = test::run_shell(cmd);
  log = r.output;
  return r.exit_code == 0 && fs::exists(out + "/done.json");
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// The page's console, from Chromium's log: every message the page logged (none expected).
std::vector<std::string> console_lines(const std::string& log_file) {
  std::vector<std::string> r;
  std::ifstream f(log_file);
  std::string line;
  while (std::getline(f, line))
    if (line.find(":CONSOLE") != std::string::npos) r.push_back(line);
  return r;
}

struct Match {
  size_t pixels = 0, off = 0;     // off: pixels with a channel more than 1/255 away (off no edge)
  size_t edge = 0, edge_off = 0;  // pixels on the `edge` mask, and those of them off
  int max_diff = 0;               // off no edge
  double fraction() const { return pixels ? double(off) / double(pixels) : 1.0; }
  double edge_fraction() const { return pixels ? double(edge_off) / double(pixels) : 1.0; }
};

// The page's canvas (RGBA bytes, row 0 at the top) against a PNG preview; pixels where `edge`
// (when given) is set are counted apart.
Match compare_rgba(const std::string& rgba_file, const std::string& png,
                   const std::vector<uint8_t>& edge = {}) {
  Match m;
  const std::string px = slurp(rgba_file);
  Image ref = read_image(png);
  if (px.size() != ref.npixels() * 4) {
    ADD_FAILURE() << rgba_file << ": " << px.size() << " bytes, the PNG is " << ref.width << "x"
                  << ref.height;
    m.off = m.pixels = 1;
    return m;
  }
  for (size_t p = 0; p < ref.npixels(); ++p) {
    int d = 0;
    for (int c = 0; c < 3; ++c) {
      const int r = int(std::lround(ref.data[p * size_t(ref.nch()) + size_t(c)] * 255.0f));
      d = std::max(d, std::abs(int(uint8_t(px[p * 4 + size_t(c)])) - r));
    }
    ++m.pixels;
    if (!edge.empty() && edge.size() == ref.npixels() && edge[p]) {
      ++m.edge;
      m.edge_off += d > 1;
      continue;
    }
    m.off += d > 1;
    m.max_diff = std::max(m.max_diff, d);
  }
  return m;
}

// The pixels within one pixel of a shadow edge of pano-relight's direct light: `direct` is the
// traced pack's direct light alone (its copy without the indirect model), `emissive` its
// emissive; a pixel is lit where the direct light exceeds the emissive, and on an edge where its
// 3x3 neighbourhood (x wrapping around the panorama) holds both lit and unlit pixels.
std::vector<uint8_t> shadow_edges(const Image& direct, const std::vector<float>& emissive) {
  const int W = direct.width, H = direct.height, nc = direct.nch();
  std::vector<uint8_t> lit(direct.npixels()), edge(direct.npixels(), 0);
  for (size_t p = 0; p < direct.npixels(); ++p) {
    float d = 0;
    for (int c = 0; c < 3; ++c)
      d = std::max(d, direct.data[p * size_t(nc) + size_t(c)] -
                          (emissive.empty() ? 0.0f : emissive[p * 3 + size_t(c)]));
    lit[p] = d > 0;
  }
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      bool any_lit = false, any_dark = false;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int yy = y + dy, xx = (x + dx + W) % W;
          if (yy < 0 || yy >= H) continue;
          (lit[size_t(yy) * size_t(W) + size_t(xx)] ? any_lit : any_dark) = true;
        }
      edge[size_t(y) * size_t(W) + size_t(x)] = any_lit && any_dark;
    }
  return edge;
}

// The traced pack of `folder` relit without its indirect model (a copy whose pack.json names
// none): the direct light pano-relight traces (point lights as the comparison's, seed), for
// shadow_edges.
std::string direct_only_relight(const std::string& out, const std::string& folder,
                                const std::string& work) {
  std::string tag = folder;
  std::replace(tag.begin(), tag.end(), '/', '-');
  const std::string copy = work + "/direct-" + tag, rdir = work + "/direct-relight-" + tag;
  if (fs::exists(rdir + "/relight.json")) return rdir;
  fs::remove_all(copy);
  fs::create_directories(copy);
  for (const auto& f : fs::directory_iterator(out + "/" + folder))
    if (f.is_regular_file()) fs::copy_file(f.path(), copy + "/" + f.path().filename().string());
  json pj = read_json_file(copy + "/pack.json");
  pj["clusters"] = 0, pj["terms"] = 0, pj["indirect"] = "";
  json files = json::array();
  for (const json& f : pj["files"])
    if (f["name"].get<std::string>().rfind("indirect/", 0) != 0) files.push_back(f);
  pj["files"] = files;
  write_json_file(copy + "/pack.json", pj);
  EXPECT_TRUE(test::tool_ok("pano-relight",
                            {copy, "-o", rdir, "--compare", out + "/bake/heldout", "--lights",
                             out + "/bake/heldout/heldout.json", "--point-model", "seed", "-q"}));
  return rdir;
}

// The traced model's point lights in the page (a 1024² distance cube of the proxy against the
// CPU's rays) are not held to the shadow-edge rule: the attic's 256x64 build measured 0.04-2.1 %
// of the pixels off (edges included; the point light 2 m from the eye the worst, its rafters),
// so at most 3 % (the cube's ±Y faces flipped put 0.4-10.5 % off, four lights over 3 %).
constexpr double kTracedPointOff = 0.03;

// pano-relight --preview of each model the page offers, at the held-out lights; then the
// page's images against them. Returns per model the worst light's pixels off over their limit
// (above 1: the rule fails); the traced model's point lights apart.
// The traced model (shadow maps in the page, traced rays on the CPU) by the rule for
// shadow-mapped models: at most 0.1 % of the pixels off, leaving out and counting those within
// one pixel of a shadow edge (shadow_edges), at most 0.5 % of the pixels.
std::map<std::string, double> check_against_cpu(const std::string& out, const std::string& work,
                                                const json& done, bool expect_match) {
  std::map<std::string, double> worst;
  for (const json& m : done["models"]) {
    const std::string id = m["id"], folder = m["folder"];
    const std::string rdir = work + "/relight-" + id;
    if (!fs::exists(rdir + "/relight.json")) {
      EXPECT_TRUE(test::tool_ok("pano-relight",
                                {out + "/" + folder, "-o", rdir, "--compare", out + "/bake/heldout",
                                 "--point-model", "seed", "--preview", "-q"}));
    }
    double w_other = 0, w_cube = 0;
    int points = 0;
    for (const json& l : m["lights"]) points += l["type"] == "point";
    const bool traced = m.value("basis", "") == "traced";
    EXPECT_GE(points, 1) << id << ": no held-out point light compared";
    std::string direct;
    std::vector<float> emissive;
    if (traced) {
      direct = direct_only_relight(out, folder, work);
      const Image e0 = read_image(direct + "/0000.exr");
      emissive = read_emissive(out + "/" + folder + "/emissive.exr", e0.width, e0.height);
    }
    EXPECT_GE(m["lights"].size() - size_t(points), 1u) << id << ": no directional light compared";
    for (const json& l : m["lights"]) {
      const int i = l["index"];
      const std::string png = rdir + "/" + fmt::format("{:04d}.png", i);
      std::vector<uint8_t> edge;
      if (traced) edge = shadow_edges(read_image(direct + fmt::format("/{:04d}.exr", i)), emissive);
      const Match r = compare_rgba(work + "/run/" + l["file"].get<std::string>(), png, edge);
      const bool cube = traced && l["type"] == "point";
      // The limits (fractions of the pixels): off no edge, off on an edge; the traced model's
      // point lights (its distance cube) all off pixels together, kTracedPointOff.
      const double off_limit = cube ? kTracedPointOff : 0.001, edge_limit = 0.005;
      const double off = cube ? r.fraction() + r.edge_fraction() : r.fraction();
      double& w = cube ? w_cube : w_other;
      w = std::max({w, off / off_limit, traced && !cube ? r.edge_fraction() / edge_limit : 0.0});
      if (traced)
        std::printf(
            "%s %s light %d: %zu pixels on shadow edges, %zu of them (%.4f %%) off and "
            "left out\n",
            id.c_str(), m["label"].get<std::string>().c_str(), i, r.edge, r.edge_off,
            100 * r.edge_fraction());
      std::printf("%s %s light %d (%s): %.4f %% of %zu pixels more than 1/255 off (max %d/255)\n",
                  id.c_str(), m["label"].get<std::string>().c_str(), i,
                  l["type"].get<std::string>().c_str(), 100 * r.fraction(), r.pixels, r.max_diff);
      if (!expect_match) continue;
      if (traced && !cube) {
        EXPECT_LE(r.edge_fraction(), edge_limit)
            << m["label"] << " at held-out light " << i << ": " << r.edge_off
            << " shadow-edge pixels off, more than 0.5 % of " << r.pixels;
      }
      EXPECT_LE(off, off_limit) << m["label"] << " at held-out light " << i << ": " << 100 * off
                                << " % of " << r.pixels << " pixels more than 1/255 off (max "
                                << r.max_diff << "/255 off edges)";
    }
    worst[id] = w_other;
    if (traced) worst[id + " (point lights: the cube)"] = w_cube;
  }
  return worst;
}

// The summary's checks: no errors, no console output, every control changed the image.
void check_page(const json& done, const std::string& run_dir, bool controls) {
  EXPECT_TRUE(done["errors"].empty()) << "the page's errors: " << done["errors"].dump(1);
  for (const std::string& l : console_lines(run_dir + "/chromium.log"))
    ADD_FAILURE() << "console: " << l;
  if (!controls) return;
  EXPECT_GE(done["controls"].size(), 12u) << done["controls"].dump();
  for (auto it = done["controls"].begin(); it != done["controls"].end(); ++it)
    EXPECT_GT(it.value().get<long>(), 0)
        << "the control '" << it.key() << "' did not change the image";
}

// The truth view gives back the report's truth PNG; the look-around view's centre is the
// panorama's centre.
void check_views(const json& done, const std::string& report, const std::string& run_dir) {
  ASSERT_TRUE(done.contains("truth")) << done.dump().substr(0, 400);
  const Match t = compare_rgba(run_dir + "/truth.rgba",
                               report + "/" + done["truth"]["file"].get<std::string>());
  EXPECT_LE(t.fraction(), 0.001) << "the truth view differs from " << done["truth"]["file"]
                                 << " on " << t.off << " pixels (max " << t.max_diff << "/255)";
  std::printf("truth view: %.4f %% of pixels more than 1/255 off (max %d/255)\n",
              100 * t.fraction(), t.max_diff);
  const json& c = done["look_centre"];
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(c["look"][k].get<double>(), c["flat"][k].get<double>(), 2.0) << c.dump();
}

// Copies `report` to `dst` with shaders.js perturbed: All, the SH constant Y_0, the grid tap
// weights and proxy_shadow_glsl's look-ups (the sun map's 1/64 of the map aside, the cube's at
// d.yxz); SunShadow, those look-ups only.
enum class Perturb { All, SunShadow };
void perturbed_copy(const std::string& report, const std::string& dst,
                    Perturb what = Perturb::All) {
  fs::remove_all(dst);
  fs::copy(report, dst, fs::copy_options::recursive);
  const std::string path = dst + "/viewer/shaders.js";
  std::string s = slurp(path);
  const std::string y0 = "Y[0] = 2.820947918e-01", taps = "w = vec4((1.0 - fu)";
  const std::string sun = "ivec2 t = clamp(ivec2(uv * vec2(sz))";
  const std::string cube = "<= texture(map, d).r";
  for (const std::string& k : {y0, taps, sun, cube})
    ASSERT_NE(s.find(k), std::string::npos) << "shaders.js: no " << k;
  s.replace(s.find(sun), sun.size(), "ivec2 t = clamp(ivec2(uv * vec2(sz)) + ivec2(sz.x / 64, 0)");
  s.replace(s.find(cube), cube.size(), "<= texture(map, d.yxz).r");
  if (what == Perturb::All) {
    s.replace(s.find(y0), y0.size(), "Y[0] = 2.90e-01");
    s.replace(s.find(taps), taps.size(), "w = vec4((1.0 - 0.9 * fu)");
  }
  write_file_atomic(path, s);
}

}  // namespace

TEST(Viewer, MatchesPanoRelightOnTheAttic) {
  ASSERT_FALSE(chromium().empty())
      << "Chromium is not installed (apt-get install chromium; scripts/install-deps.sh): the "
         "browser test cannot run";
  const std::string work = test::temp_dir("browser");
  const std::string out = work + "/attic";
  const std::string cmd =
      "make --no-print-directory -C " + test::shq(PANO_SOURCE_DIR) +
      " -f Makefile.assets BIN=" + test::shq(PANO_BIN_DIR) +
      " SCENE=scenes/attic/attic.gltf OUT=" + test::shq(out) +
      " SIZE=256x64 SWEEP_K=4 SMALL_VIS=1 VIS_GRIDS=latlong:16x32 ALL_FORMATS=u8"
      " VERIFY=0 THREADS=2 FPS_SECONDS=0.02 report";
  test::ShellResult mk = test::run_shell(cmd);
  ASSERT_EQ(mk.exit_code, 0) << mk.output;
  std::string report = out + "/report";
  ASSERT_TRUE(fs::exists(report + "/viewer.html"));
  if (std::getenv("PANO_VIEWER_PERTURB")) {  // shows the test failing: every check on a bad shader
    perturbed_copy(report, work + "/report-perturbed");
    report = work + "/report-perturbed";
  }
  EXPECT_NE(slurp(report + "/index.html").find("viewer.html"), std::string::npos);

  // Opened from file:// the page says how to serve it instead of failing silently.
  const test::ShellResult dom = test::run_shell(
      test::shq(chromium()) +
      " --headless --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader "
      "--virtual-time-budget=5000 --user-data-dir=" +
      test::shq(work + "/profile-file") + " --dump-dom " +
      test::shq("file://" + fs::absolute(report + "/viewer.html").string()) + " 2>/dev/null");
  EXPECT_NE(dom.output.find("python3 -m http.server -d " + fs::absolute(report).string()),
            std::string::npos)
      << dom.output.substr(0, 2000);

  std::string log;
  ASSERT_TRUE(run_viewer(report, work + "/run", "fps=0", log)) << log;
  const json done = json::parse(slurp(work + "/run/done.json"));
  ASSERT_GE(done["models"].size(), 3u) << "the page offers the SH, the cpca and the vis pack";
  check_page(done, work + "/run", true);
  check_against_cpu(out, work, done, true);
  check_views(done, report, work + "/run");

  // A perturbed shader snippet must fail the comparison for every model.
  perturbed_copy(report, work + "/perturbed");
  ASSERT_TRUE(run_viewer(work + "/perturbed", work + "/run-perturbed", "fps=0&controls=0", log))
      << log;
  fs::rename(work + "/run", work + "/run-good");
  fs::rename(work + "/run-perturbed", work + "/run");
  const json bad = json::parse(slurp(work + "/run/done.json"));
  for (const auto& [id, over] : check_against_cpu(out, work, bad, false))
    EXPECT_GT(over, 1.0) << id << ": a perturbed shader still matched the CPU (" << over
                         << " x the pixels off allowed): the comparison cannot fail";

  // The traced model's shadows alone perturbed (proxy_shadow_glsl's sun map read 1/64 of its
  // width aside, its cube at d.yxz; the indirect model's taps intact) must fail it too, for the
  // suns and for the point lights.
  perturbed_copy(report, work + "/perturbed-shadow", Perturb::SunShadow);
  ASSERT_TRUE(run_viewer(work + "/perturbed-shadow", work + "/run-perturbed-shadow",
                         "fps=0&controls=0&basis=traced", log))
      << log;
  fs::rename(work + "/run", work + "/run-perturbed");
  fs::rename(work + "/run-perturbed-shadow", work + "/run");
  const json bad_shadow = json::parse(slurp(work + "/run/done.json"));
  ASSERT_EQ(bad_shadow["models"].size(), 1u) << "the page offers the traced model";
  for (const auto& [id, over] : check_against_cpu(out, work, bad_shadow, false))
    EXPECT_GT(over, 1.0) << id << ": a perturbed sun_lit / cube_lit still matched the CPU (" << over
                         << " x the pixels off allowed): the traced comparison cannot fail";
}

TEST(Viewer, FramesPerSecondAt1024x256) {
  ASSERT_FALSE(chromium().empty())
      << "Chromium is not installed (apt-get install chromium; scripts/install-deps.sh)";
  const char* env = std::getenv("PANO_VIEWER_OUT");
  const std::string out = env ? env : std::string(PANO_SOURCE_DIR) + "/out/attic";
  if (!fs::exists(out + "/report/viewer.html"))
    GTEST_SKIP() << out << "/report/viewer.html: not built (make -f Makefile.assets all)";
  const std::string work = test::temp_dir("browser-full");
  std::string log;
  ASSERT_TRUE(run_viewer(out + "/report", work + "/run", "fps=2", log)) << log;
  const json done = json::parse(slurp(work + "/run/done.json"));
  check_page(done, work + "/run", true);
  check_against_cpu(out, work, done, true);
  check_views(done, out + "/report", work + "/run");

  json fps;
  fps["device"] = "headless Chromium, SwiftShader WebGL2 (CPU), " +
                  std::to_string(std::max(1u, std::thread::hardware_concurrency())) + " cores";
  fps["measured_by"] = "tests/test_browser.cpp Viewer.FramesPerSecondAt1024x256";
  fps["frame"] =
      "relight pass + display pass at the panorama's size, finished by a 1-pixel readPixels";
  fps["models"] = done["fps"];
  for (const json& f : done["fps"])
    std::printf("viewer fps %s (%s bytes): %.1f at %dx%d\n", f["label"].get<std::string>().c_str(),
                f["bytes"].dump().c_str(), f["fps"].get<double>(), f["width"].get<int>(),
                f["height"].get<int>());
  make_dirs(out + "/bench");
  write_json_file(out + "/bench/viewer-fps.json", fps);

  // README's screenshot: Chromium's own capture of the page (the recommended model, flat view,
  // held-out light 0).
  const char* sp = std::getenv("PANO_VIEWER_SCREENSHOT");
  const std::string shot = sp ? sp : work + "/viewer.png";
  const std::string cmd =
      "python3 " + test::shq(std::string(PANO_SOURCE_DIR) + "/tests/browser/viewer_harness.py") +
      " --root " + test::shq(out + "/report") + " --out " + test::shq(work + "/shot") +
      " --chromium " + test::shq(chromium()) + " --screenshot " + test::shq(shot) +
      " --width 1000 --height 420 --timeout 120 --query " + test::shq("light=0");
  test::ShellResult r = test::run_shell(cmd);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(shot)) << r.output;
  for (const std::string& l : console_lines(work + "/shot/chromium.log"))
    ADD_FAILURE() << "console: " << l;
}
