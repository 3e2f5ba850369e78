// The report's presentation: charts (gnuplot SVG), truth | relit | error previews, index.html
// and report.json (report.hpp). Everything shown comes from OutData (measured); a section
// without data says so.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <sstream>

#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/report/report.hpp"
#include "panorelight/report/report_analysis.hpp"
#include "panorelight/report/report_html.hpp"

namespace fs = std::filesystem;

namespace pano {

namespace {}  // namespace

// gnuplot titles: single-quoted strings, quotes doubled; '_' is literal with noenhanced.
std::string gq(const std::string& s) {
  std::string r = "'";
  for (char c : s) r += c == '\'' ? std::string("''") : std::string(1, c);
  return r + "'";
}

std::string datablock(const std::string& name, const Series& s) {
  std::string b = "$" + name + " << EOD\n";
  for (size_t r = 0; r < s.rows.size(); ++r) {
    for (double v : s.rows[r]) b += std::isfinite(v) ? fmt::format("{:.9g} ", v) : "NaN ";
    if (r < s.labels.size()) b += "\"" + s.labels[r] + "\"";
    b += "\n";
  }
  return b + "EOD\n";
}

bool line_chart(const ReportCtx& c, const std::string& name, const std::vector<Series>& ss,
                const std::string& xl, const std::string& yl, int col, const std::string& extra,
                bool labels, const std::string& style, const std::string& more) {
  std::string script = "set termoption noenhanced\n";
  std::string plot;
  int n = 0;
  for (size_t i = 0; i < ss.size(); ++i) {
    bool any = false;
    for (const auto& r : ss[i].rows)
      any = any || (r.size() >= size_t(col) && std::isfinite(r[col - 1]) && std::isfinite(r[0]));
    if (!any) continue;
    script += datablock(fmt::format("d{}", i), ss[i]);
    plot += fmt::format("{}$d{} u 1:{} w {} pt 7 ps 0.6 lw 1.5 t {}", plot.empty() ? "" : ", ", i,
                        col, style, gq(ss[i].title));
    if (labels)
      plot += fmt::format(", $d{} u 1:{}:{} w labels offset 0,0.8 font 'sans,8' notitle", i, col,
                          ss[i].rows[0].size() + 1);
    ++n;
  }
  if (!n) return false;
  script += fmt::format("set xlabel {}\nset ylabel {}\n{}\nplot {}{}\n", gq(xl), gq(yl), extra,
                        plot, more);
  gnuplot_svg(c.opt.gnuplot, c.charts, c.prefix + name, script);
  return true;
}

std::string img_tag(const std::string& rel, const std::string& alt, const std::string& cls) {
  return fmt::format("<img class=\"{}\" src=\"{}\" alt=\"{}\">", cls, rel, html_escape(alt));
}

double p99_max_channel(const Image& im, const PixelMask& mask) {
  std::vector<float> v;
  for (size_t p = 0; p < im.npixels(); ++p) {
    if (!mask.empty() && !mask[p]) continue;
    const float* q = &im.data[p * im.nch()];
    v.push_back(std::max({q[0], q[1], q[2]}));
  }
  if (v.empty()) return 1;
  const size_t i = std::min(v.size() - 1, size_t(0.99 * double(v.size())));
  std::nth_element(v.begin(), v.begin() + i, v.end());
  return v[i] > 0 ? v[i] : 1;
}

std::string html_escape(const std::string& s) {
  std::string r;
  for (char ch : s) {
    switch (ch) {
      case '<':
        r += "&lt;";
        break;
      case '>':
        r += "&gt;";
        break;
      case '&':
        r += "&amp;";
        break;
      case '"':
        r += "&quot;";
        break;
      default:
        r += ch;
    }
  }
  return r;
}

// ---- section 1: held-out error against k per fit method ------------------------------------
void section_k(ReportCtx& c, const OutData& d, json& sj) {
  c.h += "<h3>1. Held-out error against k, per fit method</h3>\n";
  std::map<std::string, Series> by_method;
  for (const MapsEval& e : d.evals) {
    if (e.kind != "fit" || e.basis != Basis::Sh || (!e.grid.empty() && e.grid != d.grid) ||
        !std::isfinite(e.psnr_dir))
      continue;
    Series& s = by_method[e.method];
    s.title = e.method;
    bool dup = false;
    for (auto& r : s.rows) dup = dup || int(r[0]) == e.k;
    if (!dup)
      s.rows.push_back({double(e.k), e.psnr_dir, e.ssim_dir, e.rmse_dir, e.psnr_point,
                        e.srgb_psnr_dir, e.rel_rmse_dir});
  }
  std::vector<Series> ss, sp;
  json jm = json::object();
  for (auto& [m, s] : by_method) {
    std::sort(s.rows.begin(), s.rows.end());
    ss.push_back(s);
    Series p = s;
    p.title = m + " (point lights)";
    sp.push_back(p);
    json rows = json::array();
    for (auto& r : s.rows)
      rows.push_back({{"k", int(r[0])},
                      {"psnr_db", num_or_null(r[1])},
                      {"ssim", num_or_null(r[2])},
                      {"rmse", num_or_null(r[3])},
                      {"psnr_point_db", num_or_null(r[4])},
                      {"srgb_psnr_db", num_or_null(r[5])},
                      {"rel_rmse", num_or_null(r[6])}});
    jm[m] = rows;
  }
  sj["error_vs_k"] = jm;
  if (ss.empty() ||
      (ss.size() == 1 && ss[0].rows.size() < 2 && by_method.size() == 1 && ss[0].rows.empty())) {
    c.h += "<p class=\"nodata\">No data: no fits were found (OUT/fit, OUT/sweep/fit-*).</p>\n";
    return;
  }
  std::vector<Series> both = ss;
  for (auto& p : sp) both.push_back(p);
  // The budget line goes on the chart of the budget metric only, the y range widened to show it.
  const Budget b = report_budget(c.opt.metric, c.opt.budget);
  auto budget_line = [&](Metric m) {
    if (m != b.metric) return std::string();
    // Autoscaled, but reaching at least 4% of |budget| past it on both sides (rel-rmse is on a
    // log scale: a factor 1.2).
    const bool log = m == Metric::RelRmse;
    const double lo = log ? b.value / 1.2 : b.value - 0.04 * std::abs(b.value);
    const double hi = log ? b.value * 1.2 : b.value + 0.04 * std::abs(b.value);
    return fmt::format(
        "set yrange [*<{1}:{2}<*]\nset arrow from graph 0, first {0} to graph 1, first {0} "
        "nohead dt 2 lc rgb '#aa0000'\n",
        b.value, lo, hi);
  };
  // The grid's floor (report_floor.cpp) on every directional error chart: dotted blue.
  line_chart(c, "srgb_psnr_vs_k", ss, "k (SH coefficients)", "sRGB PSNR, held-out directional (dB)",
             6, budget_line(Metric::SrgbPsnr), false, "lp", floor_plot(d, "srgb_psnr"));
  line_chart(c, "psnr_vs_k", ss, "k (SH coefficients)", "linear PSNR, held-out directional (dB)", 2,
             budget_line(Metric::Psnr), false, "lp", floor_plot(d, "psnr"));
  line_chart(c, "ssim_vs_k", ss, "k", "SSIM, held-out directional", 3, budget_line(Metric::Ssim),
             false, "lp", floor_plot(d, "ssim"));
  line_chart(c, "rel_rmse_vs_k", ss, "k", "relative RMSE, held-out directional", 7,
             "set logscale y\n" + budget_line(Metric::RelRmse), false, "lp",
             floor_plot(d, "rel_rmse"));
  line_chart(c, "rmse_vs_k", ss, "k", "RMSE, held-out directional (linear)", 4, "set logscale y",
             false, "lp", floor_plot(d, "rmse"));
  line_chart(c, "psnr_point_vs_k", sp, "k", "linear PSNR, held-out point lights (dB)", 5,
             budget_line(Metric::Psnr));
  c.h +=
      "<p>Mean over the held-out <b>directional</b> lights (sRGB PSNR: sRGB-encoded values "
      "clamped to [0, 1], peak 1; linear PSNR: peak = max of the truth; SSIM on sRGB luminance; "
      "relative RMSE = RMSE / RMS of the truth; hit pixels only; a light whose truth is black "
      "is left out). Budget metric: <b>" +
      metric_name(b.metric) + "</b>; dashed red on its chart: the budget (" +
      metric_str(b.metric, b.value) +
      "); dotted blue on every directional chart: the grid's floor (below).</p>\n"
      "<div class=\"row\">";
  for (const char* n : {"srgb_psnr_vs_k", "psnr_vs_k", "ssim_vs_k", "rel_rmse_vs_k", "rmse_vs_k",
                        "psnr_point_vs_k"})
    if (fs::exists(path_join(c.charts, c.prefix + n + ".svg")))
      c.h += img_tag("charts/" + c.prefix + n + ".svg", n);
  c.h +=
      "</div>\n<table><tr><th>method</th><th>k</th><th>sRGB PSNR dir (dB)</th>"
      "<th>linear PSNR dir (dB)</th><th>SSIM</th><th>rel. RMSE</th><th>RMSE</th>"
      "<th>PSNR point (dB)</th></tr>\n";
  for (auto& s : ss)
    for (auto& r : s.rows)
      c.h += fmt::format(
          "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
          "<td>{}</td></tr>\n",
          html_escape(s.title), int(r[0]), fmt_num(r[5]), fmt_num(r[1]), fmt_num(r[2], 4),
          fmt_num(r[6], 4), fmt_num(r[3], 5), fmt_num(r[4]));
  c.h += "</table>\n";
  if (by_method.size() < 2)
    c.h +=
        "<p class=\"nodata\">Only one fit method has data; run <code>make -f Makefile.assets "
        "sweep</code> for quadrature, lsq and ridge.</p>\n";
}

// ---- section 2 and 3: the models compared: rate-distortion and accuracy against speed ----
namespace {

// The floor line for the budget metric (floor_plot's names).
std::string floor_what(Metric m) {
  switch (m) {
    case Metric::Psnr:
      return "psnr";
    case Metric::SrgbPsnr:
      return "srgb_psnr";
    case Metric::RelRmse:
      return "rel_rmse";
    case Metric::Ssim:
      return "ssim";
  }
  return "";
}

// A point's label on the charts: "k16", "256x4".
std::string short_size(const MapsEval& e) {
  if (surface_basis(e.basis)) {
    const std::string b = basis_name(e.basis);
    return e.clusters > 0 ? fmt::format("{} {}x{}", b, e.clusters, e.terms) : b;
  }
  return e.basis == Basis::Cpca ? fmt::format("{}x{}", e.clusters, e.terms)
                                : fmt::format("k{}", e.k);
}

}  // namespace

// One pano-glview --verify --bench log as a paragraph and a table; returns its report.json
// entry {bench, frames, frames_verified, [max_edge_fraction]} (a traced frame's verify line
// counts the pixels over its bound: gl/verify.hpp's shadow-edge allowance).
json gl_table(ReportCtx& c, const json& log, const std::string& what) {
  json bench = json::array();
  size_t frames = 0, verified = 0;
  double edge = -1;
  std::string rows;
  for (const json& l : log) {
    if (l.contains("bench")) {
      bench.push_back(l);
      rows += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                          html_escape(l.value("path", std::string())),
                          html_escape(l.value("light", std::string())),
                          fmt_num(l.value("fps", kNaN), l.value("fps", kNaN) < 10 ? 2 : 0),
                          fmt_num(l.value("ms_per_frame", kNaN), 3),
                          html_escape(l.value("renderer", std::string())));
    } else if (l.contains("frame")) {
      ++frames;
      if (!l.contains("verify")) continue;
      ++verified;
      const json& v = l["verify"];
      if (v.contains("pixels_over") && v.contains("pixels"))
        edge = std::max(edge, v["pixels_over"].get<double>() / v["pixels"].get<double>());
    }
  }
  json j = {{"bench", bench}, {"frames", frames}, {"frames_verified", verified}};
  c.h += fmt::format(
      "<p>GL (pano-glview --verify --bench, {}): {} frames, {} verified against pano-relight's "
      "images (it exits 4 on a mismatch, so all passed){}.</p>\n",
      html_escape(what), frames, verified,
      edge >= 0 ? fmt::format("; at most {}% of a frame's pixels over the per-pixel bound "
                              "(shadow-map edges)",
                              fmt_num(100.0 * edge, 3))
                : std::string());
  if (edge >= 0) j["max_edge_fraction"] = edge;
  if (!rows.empty())
    c.h +=
        "<table><tr><th>GL path</th><th>light</th><th>frames/s</th><th>ms/frame</th>"
        "<th>renderer</th></tr>\n" +
        rows + "</table>\n";
  return j;
}

void section_rd_speed(ReportCtx& c, const OutData& d, json& sj) {
  const Budget b = report_budget(c.opt.metric, c.opt.budget);
  const Metric m = b.metric;
  c.h += "<h3>2. The models compared: held-out error against bytes on disk</h3>\n";
  // Every model of the main grid (SH fits: the main fit method only; one point per model), and
  // the packs of swept grids (OUT/sweep/grid-*/pack-*, scope "grid": a series per grid).
  std::map<std::string, Series> rd;
  std::map<std::string, std::vector<std::string>> seen;
  std::vector<std::string> rd_grids;  // the swept grids on the chart: their floors drawn too
  json jr = json::array(), jc = json::array();
  for (const MapsEval& e : d.evals) {
    const bool main_grid = e.grid.empty() || e.grid == d.grid;
    // The main grid's models, swept grids' packs, and the main bake's packs on another grid
    // (a vis model with a denser visibility grid: the recommendation's candidates).
    if (!std::isfinite(metric_value(e, m)) ||
        !(main_grid || ((e.scope == "grid" || e.scope == "sweep") && e.kind == "pack")))
      continue;
    const std::string grid = main_grid ? d.grid : e.grid;
    jc.push_back({{"dir", e.label},
                  {"folder", e.dir},
                  {"label", e.name},
                  {"basis", basis_name(e.basis)},
                  {"kind", e.kind},
                  {"format", e.format},
                  {"grid", grid},
                  {"k", e.basis == Basis::Sh ? json(e.k) : json(nullptr)},
                  {"clusters", e.clusters > 0 ? json(e.clusters) : json(nullptr)},
                  {"terms", e.clusters > 0 ? json(e.terms) : json(nullptr)},
                  {"bytes", e.bytes},
                  {"value", num_or_null(metric_value(e, m))},
                  {"srgb_psnr_directional_mean_db", num_or_null(e.srgb_psnr_dir)},
                  {"psnr_directional_mean_db", num_or_null(e.psnr_dir)},
                  {"rel_rmse_directional_mean", num_or_null(e.rel_rmse_dir)},
                  {"ssim_directional_mean", num_or_null(e.ssim_dir)},
                  {"psnr_point_mean_db", num_or_null(e.psnr_point)},
                  {"srgb_psnr_environment_mean_db", num_or_null(e.srgb_psnr_env)},
                  {"rel_rmse_environment_mean", num_or_null(e.rel_rmse_env)},
                  {"cpu_fps", num_or_null(e.fps)}});
    if (e.kind == "fit" && e.basis == Basis::Sh && d.main_fit >= 0 &&
        e.method != d.evals[d.main_fit].method)
      continue;
    const std::string f = basis_name(e.basis) + " " +
                          (e.kind == "pack" ? e.format : "float (fit)") +
                          (main_grid ? "" : " " + grid);
    if (!main_grid && std::find(rd_grids.begin(), rd_grids.end(), grid) == rd_grids.end())
      rd_grids.push_back(grid);
    const std::string id = short_size(e);
    auto& ids = seen[f];
    if (std::find(ids.begin(), ids.end(), id) != ids.end()) continue;
    ids.push_back(id);
    Series& s = rd[f];
    s.title = f;
    s.rows.push_back({double(e.bytes) / 1e6, metric_value(e, m), e.fps});
    s.labels.push_back(id);
    jr.push_back({{"format", e.kind == "pack" ? e.format : "float32 EXR (fit)"},
                  {"basis", basis_name(e.basis)},
                  {"label", e.name},
                  {"grid", grid},
                  {"k", e.k},
                  {"bytes", e.bytes},
                  {"psnr_db", e.psnr_dir},
                  {"srgb_psnr_db", num_or_null(e.srgb_psnr_dir)},
                  {"value", num_or_null(metric_value(e, m))},
                  {"cpu_fps", num_or_null(e.fps)},
                  {"dir", e.label}});
  }
  sj["rate_distortion"] = jr;
  sj["comparison"] = {{"metric", metric_name(m)},
                      {"floor",
                       [&] {
                         const FloorEval* f = main_floor(d);
                         if (!f) return json(nullptr);
                         const double v = m == Metric::Psnr       ? f->psnr
                                          : m == Metric::SrgbPsnr ? f->srgb_psnr
                                          : m == Metric::RelRmse  ? f->rel_rmse
                                                                  : f->ssim;
                         return json{{"grid", f->spec}, {"value", num_or_null(v)}};
                       }()},
                      {"models", jc}};
  // Sort each series by size, keeping the labels with their rows.
  std::vector<Series> ss;
  for (auto& entry : rd) {
    // A named reference, not a structured binding: clang 14 cannot capture a binding.
    const auto& s = entry.second;
    std::vector<size_t> o(s.rows.size());
    for (size_t i = 0; i < o.size(); ++i) o[i] = i;
    std::sort(o.begin(), o.end(), [&](size_t x, size_t y) { return s.rows[x] < s.rows[y]; });
    Series t;
    t.title = s.title;
    for (size_t i : o) {
      t.rows.push_back(s.rows[i]);
      t.labels.push_back(s.labels[i]);
    }
    ss.push_back(t);
  }
  const std::string ylab = metric_axis(m) + ", held-out directional";
  const std::string ylog = m == Metric::RelRmse ? "set logscale y\n" : "";
  const std::string budget_line = fmt::format(
      "set arrow from graph 0, first {0} to graph 1, first {0} nohead dt 2 lc rgb '#aa0000'\n",
      b.value);
  if (ss.empty()) {
    c.h += "<p class=\"nodata\">No data: no packs or fits with held-out errors.</p>\n";
  } else {
    if (line_chart(c, "rate_distortion", ss, "size on disk (MB)", ylab, 2,
                   "set logscale x\nset key below\n" + ylog + budget_line, true, "lp",
                   floor_plot(d, floor_what(m), rd_grids)))
      c.h += fmt::format(
                 "<p>Every model of the main grid, one series per basis and format, and the "
                 "packs of swept grids (OUT/sweep/grid-*/pack-*), a series per grid (labels: SH "
                 "k, CPCA clusters x terms): the budget metric ({}) against the bytes it needs "
                 "on disk (pack.json size_on_disk; for a fit, the files fit.json lists, emissive "
                 "and intersection map excluded). Dashed red: the budget ({}); dotted blue: the "
                 "main grid's floor; dash-dotted: a swept grid's floor.</p>",
                 metric_name(m), metric_str(m, b.value)) +
             img_tag("charts/" + c.prefix + "rate_distortion.svg", "rate-distortion") + "\n";
    std::string rows;
    for (const json& r : jc)
      rows += fmt::format(
          "<tr><td>{}</td><td>{}</td><td>{:.3f}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
          "<td>{}</td><td>{}</td><td>{}</td></tr>\n",
          html_escape(r["label"].get<std::string>()), html_escape(r["dir"].get<std::string>()),
          double(r["bytes"].get<uint64_t>()) / 1e6,
          fmt_num(r["srgb_psnr_directional_mean_db"].is_number()
                      ? r["srgb_psnr_directional_mean_db"].get<double>()
                      : kNaN),
          fmt_num(r["psnr_directional_mean_db"].is_number()
                      ? r["psnr_directional_mean_db"].get<double>()
                      : kNaN),
          fmt_num(r["rel_rmse_directional_mean"].is_number()
                      ? r["rel_rmse_directional_mean"].get<double>()
                      : kNaN,
                  4),
          fmt_num(r["psnr_point_mean_db"].is_number() ? r["psnr_point_mean_db"].get<double>()
                                                      : kNaN),
          fmt_num(r["srgb_psnr_environment_mean_db"].is_number()
                      ? r["srgb_psnr_environment_mean_db"].get<double>()
                      : kNaN),
          fmt_num(r["cpu_fps"].is_number() ? r["cpu_fps"].get<double>() : kNaN, 0),
          r["kind"].get<std::string>());
    c.h +=
        "<table><tr><th>model</th><th>folder</th><th>MB on disk</th><th>sRGB PSNR dir "
        "(dB)</th><th>linear PSNR dir (dB)</th><th>rel. RMSE dir</th><th>PSNR point "
        "(dB)</th><th>sRGB PSNR env (dB)</th><th>CPU frames/s</th><th>kind</th></tr>\n" +
        rows + "</table>\n";
  }

  c.h += "<h3>3. Accuracy against speed</h3>\n";
  // Speed chart: x = fps, y = the metric.
  std::vector<Series> sp;
  for (Series s : ss) {
    std::vector<size_t> o(s.rows.size());
    for (size_t i = 0; i < o.size(); ++i) o[i] = i;
    std::sort(o.begin(), o.end(), [&](size_t x, size_t y) { return s.rows[x][2] < s.rows[y][2]; });
    Series t;
    t.title = s.title;
    for (size_t i : o) {
      t.rows.push_back({s.rows[i][2], s.rows[i][1]});
      t.labels.push_back(s.labels[i]);
    }
    sp.push_back(t);
  }
  if (sp.empty()) {
    c.h += "<p class=\"nodata\">No data: nothing was relit.</p>\n";
  } else {
    if (line_chart(c, "speed", sp, "CPU relight, frames/s (one directional light)", ylab, 2,
                   "set logscale x\nset key below\n" + ylog + budget_line, true, "lp",
                   floor_plot(d, floor_what(m), rd_grids)))
      c.h += fmt::format(
                 "<p>CPU: the model's add_directional (model.hpp) for one directional light "
                 "over the {}x{} panorama, {} thread(s), every basis the same way from the "
                 "model as loaded (packs dequantised to float); the frame rate is measured by "
                 "this report (at least {} s per point).</p>",
                 d.width, d.height, c.threads, c.opt.fps_seconds) +
             img_tag("charts/" + c.prefix + "speed.svg", "speed") + "\n";
  }
  // GL: pano-glview --verify --bench (verify.jsonl), the main model's and the traced pack's.
  if (d.verify.is_null()) {
    c.h +=
        "<p class=\"nodata\">GL: no data (OUT/verify/verify.jsonl absent: pano-glview "
        "--verify did not run; make VERIFY=1).</p>\n";
    sj["gl"] = nullptr;
  } else {
    sj["gl"] = gl_table(c, d.verify, "the main model, OUT/verify/verify.jsonl");
  }
  if (!d.verify_traced.is_null()) {
    json t = gl_table(c, d.verify_traced, "the traced u8 pack, OUT/verify/traced/verify.jsonl");
    if (sj["gl"].is_null()) sj["gl"] = json::object();
    sj["gl"]["traced"] = t;
  }
}

}  // namespace pano
