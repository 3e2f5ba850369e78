// The report's page: index.html around the sections, and report.json (written last).
#include <fmt/format.h>

#include <cmath>
#include <filesystem>

#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/core/parallel.hpp"
#include "panorelight/relight/metrics.hpp"
#include "panorelight/report/report_analysis.hpp"
#include "panorelight/report/report_html.hpp"
#include "panorelight/report/viewer.hpp"

namespace fs = std::filesystem;

namespace pano {

namespace {

const char* kStyle = R"(
body { font-family: sans-serif; margin: 1.2em 2em; color: #222; max-width: 1500px; }
h1 { font-size: 1.5em; margin-bottom: 0.2em; } h2 { border-bottom: 2px solid #446; }
h3 { margin-top: 1.6em; color: #335; } h4 { margin-bottom: 0.3em; }
table { border-collapse: collapse; margin: 0.5em 0; font-size: 0.9em; }
td, th { border: 1px solid #ccc; padding: 2px 8px; text-align: right; }
th { background: #eef; } td:first-child { text-align: left; }
.row { display: flex; flex-wrap: wrap; gap: 6px; }
img.chart { width: 720px; max-width: 48%; height: auto; border: 1px solid #ddd; }
img.wide { width: 900px; max-width: 100%; height: auto; }
img.pano { width: 33%; height: auto; image-rendering: pixelated; } span.pano { width: 33%; }
.trip { display: flex; gap: 4px; margin-bottom: 8px; }
.rec { background: #e8f6e8; border: 1px solid #7b7; padding: 0.6em 1em; font-size: 1.05em; }
.rec.fail { background: #fbeaea; border-color: #c77; }
.nodata { color: #a33; font-style: italic; } .small, .cap { font-size: 0.85em; color: #555; }
.cap { margin: 0.2em 0; } img.day { width: 160px; height: auto; display: block; }
)";

// Sets data-check="ok" on <html> once every image has loaded and no script error fired
// (read back by the headless-browser test).
const char* kCheck = R"(<script>
var panoErrors = [];
window.onerror = function (m) { panoErrors.push(String(m)); };
window.addEventListener('load', function () {
  var bad = [], im = document.images;
  for (var i = 0; i < im.length; i++)
    if (!im[i].complete || im[i].naturalWidth === 0) bad.push(im[i].getAttribute('src'));
  document.documentElement.setAttribute('data-check',
      bad.length === 0 && panoErrors.length === 0 ? 'ok' : 'fail ' + bad.concat(panoErrors).join(' '));
  document.getElementById('check').textContent = im.length + ' images, ' + bad.length +
      ' not loaded, ' + panoErrors.length + ' script errors';
});
</script>)";

}  // namespace

// A warning when the directional PSNR hardly moves over the k sweep while SSIM does: the
// budget is then met by the smallest model although the images are far from the truth.
std::string flat_psnr_note(const OutData& d) {
  double pmin = INFINITY, pmax = -INFINITY, smin = INFINITY, smax = -INFINITY;
  int n = 0;
  for (const MapsEval& e : d.evals)
    if (e.kind == "fit" && e.basis == Basis::Sh && std::isfinite(e.psnr_dir) &&
        (e.grid.empty() || e.grid == d.grid)) {
      pmin = std::min(pmin, e.psnr_dir);
      pmax = std::max(pmax, e.psnr_dir);
      smin = std::min(smin, e.ssim_dir);
      smax = std::max(smax, e.ssim_dir);
      ++n;
    }
  if (n < 3 || pmax - pmin >= 1.0) return "";
  return fmt::format(
      "<p class=\"nodata\">Caution: the held-out linear PSNR hardly changes with k ({:.2f} to "
      "{:.2f} dB over {} fits) while SSIM goes from {:.3f} to {:.3f}: the PSNR's peak (the "
      "brightest truth pixel) dwarfs the errors, so the budget is met by the smallest model "
      "although the relit images are far from the truth (section 5). Use --metric srgb-psnr "
      "(the default) or ssim, or read the images.</p>\n",
      pmin, pmax, n, smin, smax);
}

namespace {

std::string summary_box(const OutData& d, const ReportOptions& opt) {
  const Budget b = report_budget(opt.metric, opt.budget);
  const Recommendation r = recommend(d, b);
  std::string s = "<div class=\"rec" + std::string(r.met ? "" : " fail") + "\">";
  if (r.chosen >= 0) {
    const MapsEval& e = d.evals[r.chosen];
    s += fmt::format(
        "{}: <b>{}</b> — held-out {} <b>{}</b> (budget {}), linear PSNR {}, SSIM {}, "
        "<b>{:.2f} MB</b>, <b>{} frames/s</b> (CPU). {}",
        r.met ? "Recommended" : "Not met; best within the reference size", html_escape(e.name),
        metric_name(b.metric), metric_str(b.metric, metric_value(e, b.metric)),
        metric_str(b.metric, b.value), metric_str(Metric::Psnr, e.psnr_dir), fmt_num(e.ssim_dir, 4),
        double(e.bytes) / 1e6, fmt_num(e.fps, 0), html_escape(r.sentence));
  } else {
    s += "No recommendation: no packed models with held-out errors.";
  }
  return s + "</div>\n" + (b.metric == Metric::Psnr ? flat_psnr_note(d) : std::string());
}

// Max |PSNR difference| between pano-relight's compare.json and this report's evaluation of
// the same maps (they must agree: same formulas).
double cross_check(const OutData& d) {
  const int m = d.main_pack >= 0 ? d.main_pack : d.main_fit;
  if (m < 0 || !d.compare) return kNaN;
  const MapsEval& e = d.evals[m];
  double mx = 0;
  const std::vector<CompareEntry>& L = d.compare->lights;
  if (L.size() != e.lights.size()) return INFINITY;
  for (size_t i = 0; i < L.size(); ++i) {
    if (!std::isfinite(L[i].stats.psnr)) continue;  // identical images: no PSNR
    mx = std::max(mx, std::abs(L[i].stats.psnr - e.lights[i].psnr));
  }
  return mx;
}

}  // namespace

nlohmann::ordered_json write_report_pages(const std::vector<OutData>& outs,
                                          const ReportOptions& opt, const std::string& tool) {
  ReportCtx c{opt};
  c.charts = (fs::path(opt.out_dir) / "charts").string();
  c.img = (fs::path(opt.out_dir) / "img").string();
  c.threads = thread_count();
  // charts/ and img/ belong to the report: cleared so no stale figure survives a rerun.
  std::error_code ec;
  fs::remove_all(c.charts, ec);
  fs::remove_all(c.img, ec);
  make_dirs(c.charts);
  make_dirs(c.img);
  json rj;
  rj["provenance"] = provenance_json(tool);
  rj["conventions"] = conventions_json();
  rj["metrics"] = metrics_conventions_json();
  json outs_j = json::array();
  for (const auto& o : opt.outs) outs_j.push_back(o);
  rj["params"] = {{"outs", outs_j},
                  {"metric", opt.metric},
                  {"budget", opt.budget},
                  {"lights", opt.lights_file},
                  {"fps_seconds", opt.fps_seconds},
                  {"threads", c.threads}};
  const Budget bud = report_budget(opt.metric, opt.budget);
  rj["budget"] = budget_json(bud);
  rj["budget_rule"] = fmt::format(
      "met when the mean {} over the held-out directional lights (a sun path's frames apart: "
      "the day of sun) is {} {} (report_analysis.hpp)",
      metric_name(bud.metric),
      metric_higher_is_better(bud.metric) ? ">=" : "<=", metric_str(bud.metric, bud.value));
  json scenes = json::array();

  std::string body;
  json viewer_scenes = json::array();
  std::vector<int> viewer_ks;
  for (size_t si = 0; si < outs.size(); ++si) {
    const OutData& d = outs[si];
    c.prefix = fmt::format("s{}-", si);
    c.h.clear();
    json sj;
    sj["out"] = d.out;
    sj["scene"] = d.scene;
    sj["grid"] = d.grid;
    sj["size"] = {d.width, d.height};
    sj["mapping"] = d.mapping;
    sj["bake_hash"] = d.manifest.value("bake_hash", std::string());
    json hl = json::array();
    for (const HeldoutLight& l : d.heldout.lights)
      hl.push_back({{"name", l.name},
                    {"case", l.kase},
                    {"type", l.directional() ? "directional" : "point"}});
    sj["heldout_lights"] = hl;
    c.h += fmt::format("<h2>{}</h2>\n", html_escape(d.scene));
    c.h += summary_box(d, opt);
    c.h += floor_summary(d, report_budget(opt.metric, opt.budget));
    c.h += fmt::format(
        "<table><tr><th>scene</th><td>{}</td></tr><tr><th>build folder</th><td>{}</td></tr>"
        "<tr><th>panorama</th><td>{} {}x{}</td></tr><tr><th>light grid</th><td>{}</td></tr>"
        "<tr><th>held-out lights</th><td>{} ({} directional)</td></tr>"
        "<tr><th>model folders evaluated</th><td>{}</td></tr></table>\n",
        html_escape(d.scene), html_escape(d.out), html_escape(d.mapping), d.width, d.height,
        html_escape(d.grid), d.heldout.lights.size(),
        std::count_if(d.heldout.lights.begin(), d.heldout.lights.end(),
                      [](const HeldoutLight& l) { return l.directional(); }),
        d.evals.size() + [&] {
          size_t n = 0;
          for (auto& g : d.grids) n += g.fits.size();
          return n;
        }());
    const double xc = cross_check(d);
    sj["cross_check_max_psnr_diff_db"] = num_or_null(xc);
    if (std::isfinite(xc))
      c.h += fmt::format(
          "<p class=\"small\">Cross-check: this report's held-out PSNRs differ "
          "from pano-relight's relight/compare.json by at most {:.2g} dB.</p>\n",
          xc);
    else if (d.compare)
      c.h += "<p class=\"nodata\">relight/compare.json does not match this report's lights.</p>";
    for (const std::string& n : d.notes) c.h += "<p class=\"nodata\">" + html_escape(n) + "</p>\n";
    sj["notes"] = d.notes;
    const size_t viewer_at = c.h.size();
    section_k(c, d, sj);
    section_floor(c, d, sj);
    section_rd_speed(c, d, sj);
    section_grid(c, d, sj);
    section_stability(c, d, sj);
    section_point_lights(c, d, sj);
    section_proxy(c, d, sj);
    section_day(c, d, sj);
    section_recommend(c, d, sj);
    section_adaptive(c, d, sj);
    // After the sections: the viewer shows their truth images (img/).
    json vs = write_viewer_scene(d, si, opt.out_dir);
    c.h.insert(viewer_at, viewer_section_html(vs, opt.out_dir));
    if (vs.contains("sh_k"))
      for (const json& k : vs["sh_k"]) viewer_ks.push_back(k.get<int>());
    viewer_scenes.push_back(vs);
    sj["viewer"] = vs;
    json ev = json::array();
    for (const MapsEval& e : d.evals) ev.push_back(eval_to_json(e));
    for (const GridEval& g : d.grids)
      for (const MapsEval& e : g.fits) ev.push_back(eval_to_json(e));
    sj["evaluations"] = ev;
    scenes.push_back(sj);
    body += c.h;
  }
  rj["scenes"] = scenes;
  write_viewer_page(opt.out_dir, viewer_ks, viewer_scenes);

  std::string page =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<title>panorelight report</title>\n<style>" +
      std::string(kStyle) + "</style>\n" + kCheck + "\n</head>\n<body>\n";
  page += fmt::format(
      "<h1>panorelight reconstruction-error report</h1>\n<p class=\"small\">{} "
      "{} · budget metric <b>{}</b>, budget <b>{}</b> · every figure measured from the build "
      "folders (report.json holds the numbers) · <span id=\"check\"></span></p>\n",
      html_escape(tool), PANO_VERSION, metric_name(bud.metric), metric_str(bud.metric, bud.value));
  page += body + "</body>\n</html>\n";
  write_file_atomic((fs::path(opt.out_dir) / "index.html").string(), page);
  write_json_file((fs::path(opt.out_dir) / "report.json").string(), rj);
  return rj;
}

}  // namespace pano
