// The report's sections 4–7: light grids and directions, stability, the recommendation and
// adaptive k (report_html.hpp).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>

#include "panorelight/core/fsutil.hpp"
#include "panorelight/relight/metrics.hpp"
#include "panorelight/report/report_analysis.hpp"
#include "panorelight/report/report_html.hpp"

namespace fs = std::filesystem;

namespace pano {

namespace {

double theta_deg(const glm::dvec3& d) {
  return std::acos(std::clamp(d.z, -1.0, 1.0)) * 180 / std::numbers::pi;
}
double phi_deg(const glm::dvec3& d) {
  return std::atan2(d.y, d.x) * 180 / std::numbers::pi;
}

// Scatter of the grid lights over (azimuth, polar angle) coloured by the relative LOO error,
// with the held-out directional lights marked and labelled by their PSNR.
void direction_map(ReportCtx& c, const std::string& name, const DirectionErrors& de,
                   const OutData& d, const MapsEval* held) {
  Series g;
  for (size_t j = 0; j < de.dirs.size(); ++j) {
    double v = std::isfinite(de.rms_loo[j]) ? de.rms_loo[j] : de.rms_residual[j];
    g.rows.push_back({phi_deg(de.dirs[j]), theta_deg(de.dirs[j]), v});
  }
  Series h;
  if (held)
    for (size_t i = 0; i < d.heldout.lights.size() && i < held->lights.size(); ++i)
      if (d.heldout.lights[i].directional()) {
        h.rows.push_back({phi_deg(d.heldout.lights[i].light.direction),
                          theta_deg(d.heldout.lights[i].light.direction)});
        h.labels.push_back(fmt::format("{:.1f} dB", held->lights[i].psnr));
      }
  std::string s = "set termoption noenhanced\n" + datablock("g", g);
  if (!h.rows.empty()) s += datablock("h", h);
  s +=
      "set xrange [-180:180]\nset yrange [180:0]\nset xtics 45\nset ytics 30\n"
      "set xlabel 'azimuth phi = atan2(y, x) (deg)'\nset ylabel 'polar angle theta from +Z (deg)'\n"
      "set cblabel 'LOO RMS error (linear)'\nset palette rgbformulae 22,13,-31\n"
      "set key below\n";
  s += "plot $g u 1:2:3 w p pt 7 ps 0.8 lc palette t 'grid lights (leave-one-out error)'";
  if (!h.rows.empty())
    s += ", $h u 1:2 w p pt 6 ps 2 lw 2 lc rgb 'black' t 'held-out directional', "
         "$h u 1:2:3 w labels offset 0,1.2 font 'sans,9' notitle";
  s += "\n";
  gnuplot_svg(c.opt.gnuplot, c.charts, c.prefix + name, s, 760, 440);
}

// Truth | main model | best other model (report_analysis.hpp best_model), then their error
// maps below the relit images; one exposure for all (0.9 / 99th percentile of the truth).
void write_triplet(ReportCtx& c, const OutData& d, size_t i, std::string& html) {
  const Image& truth = d.heldout.truth[i];
  const Image& relit = d.main_relit[i];
  const bool best = d.best_eval >= 0 && i < d.best_relit.size();
  const double e = 0.9 / p99_max_channel(truth, d.heldout.mask);
  const std::string base = fmt::format("{}light{:02d}", c.prefix, i);
  write_preview_png(path_join(c.img, base + "-truth.png"), truth, float(e));
  write_preview_png(path_join(c.img, base + "-relit.png"), relit, float(e));
  Image err = error_map(relit, truth, d.heldout.mask, "");
  write_preview_png(path_join(c.img, base + "-error.png"), err, float(4 * e));
  std::string row1 = img_tag("img/" + base + "-truth.png", "truth", "pano") +
                     img_tag("img/" + base + "-relit.png", "relit", "pano");
  std::string row2 =
      "<span class=\"pano\"></span>" + img_tag("img/" + base + "-error.png", "error", "pano");
  if (best) {
    write_preview_png(path_join(c.img, base + "-best.png"), d.best_relit[i], float(e));
    Image berr = error_map(d.best_relit[i], truth, d.heldout.mask, "");
    write_preview_png(path_join(c.img, base + "-best-error.png"), berr, float(4 * e));
    row1 += img_tag("img/" + base + "-best.png", "best model", "pano");
    row2 += img_tag("img/" + base + "-best-error.png", "best model error", "pano");
  }
  html += "<div class=\"trip\">" + row1 + "</div>\n<div class=\"trip\">" + row2 + "</div>\n";
}

}  // namespace

// ---- section 4: light grids and directions -------------------------------------------------
void section_grid(ReportCtx& c, const OutData& d, json& sj) {
  c.h += "<h3>4. Error against the light grid and against light direction</h3>\n";
  json jg = json::array();
  std::string rows;
  Series pts;
  pts.title = "grids";
  auto add = [&](const MapsEval& e, const std::string& spec, const std::string& where) {
    const json cond = num_or_null(sh_condition(e, false));
    rows += fmt::format(
        "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
        "<td>{}</td><td>{}</td></tr>\n",
        html_escape(spec), e.grid_lights, html_escape(e.method), e.k,
        cond.is_number() ? fmt::format("{:.3g}", cond.get<double>()) : "–", fmt_num(e.psnr_dir),
        fmt_num(e.psnr_point), html_escape(where));
    jg.push_back({{"grid", spec},
                  {"lights", e.grid_lights},
                  {"method", e.method},
                  {"k", e.k},
                  {"condition_number", cond},
                  {"psnr_directional_db", num_or_null(e.psnr_dir)},
                  {"psnr_point_db", num_or_null(e.psnr_point)},
                  {"dir", e.label}});
    // A model without grid lights (the traced basis: fit.json names no grid) has no x on the
    // chart's log axis.
    if (std::isfinite(e.psnr_dir) && e.grid_lights > 0) {
      pts.rows.push_back({double(e.grid_lights), e.psnr_dir});
      pts.labels.push_back(spec + " " + e.method);
    }
  };
  if (d.main_fit >= 0) add(d.evals[d.main_fit], d.grid, "fit");
  for (const GridEval& g : d.grids)
    for (const MapsEval& f : g.fits) add(f, g.spec, f.label);
  sj["grids"] = jg;
  if (d.grids.empty())
    c.h +=
        "<p class=\"nodata\">Only the main grid has data: other grids are baked by "
        "<code>make -f Makefile.assets sweep</code> (OUT/sweep/grid-*).</p>\n";
  // Each grid's floor (floor.hpp) beside its fits.
  Series floors;
  floors.title = "floor (grid samples)";
  for (const FloorEval& f : d.floors)
    if (std::isfinite(f.psnr)) {
      floors.rows.push_back({double(f.grid_lights), f.psnr});
      floors.labels.push_back("floor " + f.spec);
    }
  if (pts.rows.size() >= 1) {
    std::sort(pts.rows.begin(), pts.rows.end());
    if (line_chart(c, "grids", {pts, floors}, "grid lights", "PSNR, held-out directional (dB)", 2,
                   "set logscale x", true, "p"))
      c.h += img_tag("charts/" + c.prefix + "grids.svg", "grids");
  }
  c.h +=
      "<table><tr><th>grid</th><th>lights</th><th>method</th><th>k</th><th>cond(G)</th>"
      "<th>PSNR dir (dB)</th><th>PSNR point (dB)</th><th>folder</th></tr>\n" +
      rows + "</table>\n";

  json jd = json::array();
  auto one_map = [&](const DirectionErrors& de, const std::string& name, const MapsEval* held) {
    direction_map(c, name, de, d, held);
    c.h += fmt::format(
               "<p>Grid {} (k = {}, {}): fit error at each grid light, leave-one-out "
               "(shfit.hpp; from {} sampled pixels), over the sphere of directions.</p>",
               html_escape(de.grid), de.k, html_escape(de.method), de.pixels) +
           img_tag("charts/" + c.prefix + name + ".svg", name) + "\n";
    json l = json::array();
    for (size_t j = 0; j < de.dirs.size(); ++j)
      l.push_back({{"direction", {de.dirs[j].x, de.dirs[j].y, de.dirs[j].z}},
                   {"rms_tile", num_or_null(de.rms_tile[j])},
                   {"rms_residual", num_or_null(de.rms_residual[j])},
                   {"rms_loo", num_or_null(de.rms_loo[j])}});
    jd.push_back({{"grid", de.grid},
                  {"k", de.k},
                  {"method", de.method},
                  {"pixels", de.pixels},
                  {"lights", l}});
  };
  const MapsEval* held = d.main_pack >= 0  ? &d.evals[d.main_pack]
                         : d.main_fit >= 0 ? &d.evals[d.main_fit]
                                           : nullptr;
  if (d.dirs.empty())
    c.h += "<p class=\"nodata\">No per-direction errors (needs OUT/tiles and OUT/fit).</p>\n";
  for (const DirectionErrors& de : d.dirs) one_map(de, "directions", held);
  int gi = 0;
  for (const GridEval& g : d.grids)
    for (const DirectionErrors& de : g.dirs)
      one_map(de, fmt::format("directions-grid{}", gi++), nullptr);
  sj["directions"] = jd;
}

// ---- section 5: stability where methods fail ------------------------------------------------
namespace {

// The paragraph for a held-out light case ("kase" of the tagged light list).
std::string case_description(const std::string& kase) {
  static const std::map<std::string, std::string> what = {
      {"hard-shadow",
       "Hard shadows: a low band limit rings (negative lobes: min value, negative "
       "pixels) at shadow edges."},
      {"grazing", "Grazing light: the fit's error grows where N·L → 0 and near the horizon."},
      {"pole",
       "Lights near the SH polar axis (world ±Z), where the lat-long grid's rings "
       "crowd."},
      {"off-grid", "Directional lights between grid directions."},
      {"hdr-spike",
       "An HDR spike (intensity far above 1): absolute errors scale with it; the "
       "relative RMSE shows whether the fit holds."},
      {"point-distance",
       "Point lights at several distances (relit by the near-field model when the bake has "
       "pointlight.bin; the seed's tile lookup holds directional light from outside only: "
       "see the point-light section)."},
      {"point-near-surface",
       "Point lights near surfaces: falloff and L(p) vary fast across pixels."},
      {"point-behind-occluder",
       "Point lights behind occluders: the truth is dark where the occluder shadows; the "
       "near-field model's shadows come from the panorama's own surface and the hidden cache "
       "samples (pointlight.hpp)."}};
  auto it = what.find(kase);
  return it != what.end() ? it->second : "Held-out lights of this kind.";
}

// Which models the images show: the main build and, beside it, the best other model.
void stability_intro(ReportCtx& c, const MapsEval& held, const MapsEval* other) {
  const std::string model = held.kind == "pack" ? "pack (" + held.format + ")" : "fit";
  c.h += fmt::format(
      "<p>Main build: {} ({}, {}){}. Images, top row: truth | {}{}; below each relit image its "
      "|error|×4; same exposure (0.9 / 99th percentile of the truth), sRGB.</p>\n",
      html_escape(held.name), html_escape(model), html_escape(held.method),
      other ? fmt::format("; beside it the best other model, <b>{}</b> ({}, {:.2f} MB)",
                          html_escape(other->name), html_escape(other->label),
                          double(other->bytes) / 1e6)
            : std::string(),
      html_escape(held.name), other ? " | " + html_escape(other->name) : std::string());
}

// One case's table: each light's metrics under the main model (and the best other model).
json case_table(ReportCtx& c, const OutData& d, const MapsEval& held, const MapsEval* other,
                const std::vector<size_t>& idx) {
  c.h +=
      "<table><tr><th>light</th><th>PSNR (dB)</th><th>sRGB PSNR</th><th>SSIM</th>"
      "<th>rel RMSE</th><th>min value</th><th>negative px</th>" +
      (other ? "<th>" + html_escape(other->name) + ": sRGB PSNR</th><th>rel RMSE</th>"
             : std::string()) +
      "</tr>\n";
  json jl = json::array();
  for (size_t i : idx) {
    const CompareStats& s = held.lights[i];
    const bool ob = other && i < other->lights.size();
    c.h += fmt::format(
        "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
        "<td>{}</td>{}</tr>\n",
        html_escape(d.heldout.lights[i].name), fmt_num(s.psnr), fmt_num(s.srgb_psnr),
        fmt_num(s.ssim, 4), fmt_num(s.rel_rmse, 4), fmt_num(s.min_value, 4), s.negative_pixels,
        ob ? fmt::format("<td>{}</td><td>{}</td>", fmt_num(other->lights[i].srgb_psnr),
                         fmt_num(other->lights[i].rel_rmse, 4))
           : std::string());
    json l = stats_to_json(s);
    if (ob) l["best_model"] = stats_to_json(other->lights[i]);
    l["index"] = i;
    l["name"] = d.heldout.lights[i].name;
    jl.push_back(l);
  }
  c.h += "</table>\n";
  return jl;
}

// Per case: the lights, their metrics, truth | relit | error.
json stability_cases(ReportCtx& c, const OutData& d, const MapsEval& held, const MapsEval* other) {
  std::map<std::string, std::vector<size_t>> cases;
  for (size_t i = 0; i < d.heldout.lights.size(); ++i) cases[d.heldout.lights[i].kase].push_back(i);
  json jc = json::object();
  for (auto& [kase, idx] : cases) {
    if (kase == "sun-path") {  // a sun path's frames: the day-of-sun section (report_day.cpp)
      jc[kase] = "see day_of_sun";
      continue;
    }
    c.h +=
        "<h4>" + html_escape(kase) + "</h4>\n<p>" + html_escape(case_description(kase)) + "</p>\n";
    json jl = case_table(c, d, held, other, idx);
    for (size_t i : idx) {
      c.h += "<p class=\"cap\">" + html_escape(d.heldout.lights[i].name) + "</p>";
      write_triplet(c, d, i, c.h);
    }
    jc[kase] = jl;
  }
  return jc;
}

// Ringing against k: min value and negative pixels of the directional lights.
void ringing_chart(ReportCtx& c, const OutData& d) {
  Series mn;
  mn.title = "min relit value (directional)";
  for (const MapsEval& e : d.evals)
    if (e.kind == "fit" && e.basis == Basis::Sh && (e.grid.empty() || e.grid == d.grid) &&
        std::isfinite(e.min_value) && d.main_fit >= 0 && e.method == d.evals[d.main_fit].method) {
      bool dup = false;
      for (auto& r : mn.rows) dup = dup || int(r[0]) == e.k;
      if (!dup) mn.rows.push_back({double(e.k), e.min_value});
    }
  std::sort(mn.rows.begin(), mn.rows.end());
  c.h += "<h4>ringing against k</h4>\n";
  if (mn.rows.size() >= 2) {
    if (line_chart(c, "ringing", {mn}, "k", "min relit value over held-out directional lights", 2,
                   ""))
      c.h += img_tag("charts/" + c.prefix + "ringing.svg", "ringing");
  } else {
    c.h += "<p class=\"nodata\">No k sweep: no ringing chart.</p>";
  }
}

// Hemisphere-only grids: conditioning, coefficient norms, with and without ridge.
json hemisphere_grids(ReportCtx& c, const OutData& d) {
  c.h += "<h4>hemisphere-only grids</h4>\n";
  std::string hrows;
  json jh = json::array();
  for (const GridEval& g : d.grids) {
    if (g.spec.rfind("hemi", 0) != 0) continue;
    for (const MapsEval& f : g.fits) {
      std::string norms;
      for (double v : f.band_rms) norms += fmt::format("{:.3g} ", v);
      const json cond = num_or_null(sh_condition(f, false));
      const json fcond = num_or_null(sh_condition(f, true));
      hrows += fmt::format(
          "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
          "<td>{}</td><td>{}</td></tr>\n",
          html_escape(g.spec), html_escape(f.method), f.k,
          cond.is_number() ? fmt::format("{:.3g}", cond.get<double>()) : "–",
          fcond.is_number() ? fmt::format("{:.3g}", fcond.get<double>()) : "–", norms,
          fmt_num(f.psnr_dir));
      jh.push_back({{"grid", g.spec},
                    {"method", f.method},
                    {"k", f.k},
                    {"condition_number", cond},
                    {"fit_condition_number", fcond},
                    {"band_rms", f.band_rms},
                    {"psnr_directional_db", num_or_null(f.psnr_dir)}});
    }
  }
  if (hrows.empty())
    c.h +=
        "<p class=\"nodata\">No hemisphere grid was baked (sweep: "
        "OUT/sweep/grid-hemi-latlong-*).</p>\n";
  else
    c.h +=
        "<table><tr><th>grid</th><th>method</th><th>k</th><th>cond(G)</th>"
        "<th>cond(fit)</th><th>coefficient RMS per band l = 0..</th><th>PSNR dir (dB)</th>"
        "</tr>\n" +
        hrows + "</table>\n";
  return jh;
}

// The held-out directional PSNR of the float fit of pack e's model (basis, k or C x t, method)
// on the same grid (a swept grid's pack: that grid's fits); NaN when there is none.
double float_fit_psnr(const OutData& d, const MapsEval& e) {
  double fpsnr = kNaN;
  auto grid_of = [&](const MapsEval& x) { return x.grid.empty() ? d.grid : x.grid; };
  auto same = [&](const MapsEval& f) {
    if (f.kind == "fit" && f.basis == e.basis && f.k == e.k && f.clusters == e.clusters &&
        f.terms == e.terms && f.method == e.method && grid_of(f) == grid_of(e))
      fpsnr = f.psnr_dir;
  };
  for (const MapsEval& f : d.evals) same(f);
  if (e.scope == "grid")
    for (const GridEval& g : d.grids)
      for (const MapsEval& f : g.fits) same(f);
  return fpsnr;
}

// 8-bit quantisation: packs against the float fit of the same model (basis, k or C x t).
json quantisation_table(ReportCtx& c, const OutData& d) {
  c.h += "<h4>8-bit quantisation</h4>\n";
  std::string qrows;
  json jq = json::array();
  for (const MapsEval& e : d.evals) {
    if (e.kind != "pack") continue;
    const double fpsnr = float_fit_psnr(d, e);
    const json qe = num_or_null(
        e.info.pack && e.info.pack->quantisation ? e.info.pack->quantisation->rms_error : kNaN);
    qrows += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                         html_escape(e.format), html_escape(e.name),
                         qe.is_number() ? fmt::format("{:.3g}", qe.get<double>()) : "–",
                         fmt_num(e.psnr_dir), fmt_num(fpsnr));
    jq.push_back({{"format", e.format},
                  {"k", e.k},
                  {"basis", basis_name(e.basis)},
                  {"label", e.name},
                  {"quantisation_rms", qe},
                  {"psnr_db", num_or_null(e.psnr_dir)},
                  {"float_psnr_db", num_or_null(fpsnr)}});
  }
  if (qrows.empty())
    c.h += "<p class=\"nodata\">No packs.</p>\n";
  else
    c.h +=
        "<table><tr><th>format</th><th>model</th><th>coefficient RMS error (pack.json)</th>"
        "<th>PSNR packed (dB)</th><th>PSNR float fit (dB)</th></tr>\n" +
        qrows + "</table>\n";
  return jq;
}

}  // namespace

void section_stability(ReportCtx& c, const OutData& d, json& sj) {
  c.h += "<h3>5. Stability: where the methods fail</h3>\n";
  const MapsEval* held = d.main_pack >= 0  ? &d.evals[d.main_pack]
                         : d.main_fit >= 0 ? &d.evals[d.main_fit]
                                           : nullptr;
  if (!held || d.heldout.lights.empty() || d.main_relit.size() != d.heldout.lights.size()) {
    c.h += "<p class=\"nodata\">No data: no held-out lights relit.</p>\n";
    sj["cases"] = nullptr;
    return;
  }
  const MapsEval* other =
      d.best_eval >= 0 && !d.best_relit.empty() ? &d.evals[d.best_eval] : nullptr;
  stability_intro(c, *held, other);
  sj["images_models"] = {{"main", held->label},
                         {"best", other ? json(other->label) : json(nullptr)}};
  sj["cases"] = stability_cases(c, d, *held, other);

  ringing_chart(c, d);
  c.h +=
      "<h4>glossy highlights</h4><p class=\"nodata\">Not measured separately: the bake "
      "writes no per-material mask, so glossy pixels (the attic's chrome and brass spheres "
      "on the table) are only in the whole-image figures and images above.</p>\n";
  sj["hemisphere"] = hemisphere_grids(c, d);
  sj["quantisation"] = quantisation_table(c, d);
}

// ---- section 6: the recommendation ----------------------------------------------------------
void section_recommend(ReportCtx& c, const OutData& d, json& sj) {
  c.h += "<h3>6. Recommendation</h3>\n";
  const Budget b = report_budget(c.opt.metric, c.opt.budget);
  const Recommendation r = recommend(d, b);
  json j = recommendation_json(d, b, r);
  auto figures = [&](const MapsEval& e) {
    std::string f = fmt::format(
        "sRGB PSNR {}, linear PSNR {}, SSIM {}, relative RMSE {}, <b>{:.2f} MB</b> on disk, "
        "<b>{} frames/s</b> CPU relight; point lights {} dB",
        metric_str(Metric::SrgbPsnr, e.srgb_psnr_dir), metric_str(Metric::Psnr, e.psnr_dir),
        fmt_num(e.ssim_dir, 4), fmt_num(e.rel_rmse_dir, 4), double(e.bytes) / 1e6,
        fmt_num(e.fps, 0), fmt_num(e.psnr_point));
    if (!e.envs.empty())
      f += fmt::format(
          "; environments and skies (relit from their images): sRGB PSNR {}, "
          "relative RMSE {}",
          metric_str(Metric::SrgbPsnr, e.srgb_psnr_env), fmt_num(e.rel_rmse_env, 4));
    return f;
  };
  if (r.chosen >= 0) {
    const MapsEval& e = d.evals[r.chosen];
    const std::string grid = r.met && e.basis == Basis::Sh
                                 ? fmt::format("grid {} ({} lights)", r.grid, r.grid_lights)
                                 : fmt::format("grid {}", e.grid.empty() ? d.grid : e.grid);
    c.h += fmt::format(
        "<div class=\"rec{}\"><b>{}</b>, {} ({}): held-out directional {} <b>{}</b> (budget "
        "{}{}); {}.<br>{}</div>\n",
        r.met ? "" : " fail", html_escape(e.name), html_escape(grid), html_escape(e.label),
        metric_name(b.metric), metric_str(b.metric, metric_value(e, b.metric)),
        metric_str(b.metric, b.value), r.met ? ": met" : ": not met", figures(e),
        html_escape(r.sentence));
  } else {
    c.h += "<p class=\"nodata\">No data: no packs with held-out errors.</p>\n";
  }
  c.h += "<p class=\"small\">Rule: " + html_escape(r.rule) + ".</p>\n" +
         (b.metric == Metric::Psnr ? flat_psnr_note(d) : std::string());
  sj["recommendation"] = j;
}

// ---- section 7: adaptive k ------------------------------------------------------------------
void section_adaptive(ReportCtx& c, const OutData& d, json& sj) {
  c.h += "<h3>7. Adaptive k</h3>\n";
  const Budget b = report_budget(c.opt.metric, c.opt.budget);
  const AdaptiveK a = adaptive_k(d, b);
  json aj = adaptive_to_json(a);
  if (!aj.is_null()) aj["budget"] = budget_json(b);
  sj["adaptive_k"] = aj;
  if (a.ks.empty()) {
    c.h +=
        "<p class=\"nodata\">No data: needs fits at two or more k of the main method "
        "(OUT/sweep/fit-*).</p>\n";
    return;
  }
  // The map: the tile's k where met; -1 (grey) where the budget is not met even at the
  // largest k; 0 where the tile has no hit pixel.
  std::string m = "$m << EOD\n";
  for (int y = 0; y < a.tiles_y; ++y) {
    for (int x = 0; x < a.tiles_x; ++x) {
      const size_t t = size_t(y) * a.tiles_x + x;
      m += fmt::format("{} ", a.tile_met[t] == 0 ? -1 : a.tile_k[t]);
    }
    m += "\n";
  }
  m += "EOD\n";
  std::string ks;
  for (int k : a.ks) ks += fmt::format("{} ", k);
  const int h = std::max(200, std::min(600, 80 + 760 * a.tiles_y / std::max(1, a.tiles_x)));
  // Palette: grey at -1 (not met), black at 0 (no hit pixel), then dark to bright over k.
  const int kmax = std::max(1, a.ks.back());
  gnuplot_svg(c.opt.gnuplot, c.charts, c.prefix + "adaptive_k",
              m +
                  fmt::format("set xrange [-0.5:{1}]\nset cbrange [-1:{0}]\nset palette defined "
                              "(-1 '#bbbbbb', -0.01 "
                              "'#bbbbbb', 0 '#000000', 1 '#1a0a5e', {0} '#ffe14d')\n",
                              kmax, a.tiles_x - 0.5) +
                  "set yrange [] reverse\nset size ratio -1\nunset grid\nset xlabel 'tile x'\n"
                  "set ylabel 'tile y'\nset cblabel 'smallest k meeting the budget; grey: never'\n"
                  "plot $m matrix w image notitle\n",
              900, h);
  const double saved = a.bytes_uniform > 0 ? 100 * (1 - a.bytes_adaptive / a.bytes_uniform) : 0.0;
  c.h += fmt::format(
      "<p>Per {}x{}-pixel tile, the smallest k among {}({}) whose tile {} over the held-out "
      "directional lights meets the budget ({}). <b>{} tile(s) meet it</b>; <b>{} tile(s) never "
      "meet it</b>, even at k = {} (grey on the map).",
      d.heldout.tile_w, d.heldout.tile_h, ks, html_escape(a.method), metric_name(b.metric),
      metric_str(b.metric, b.value), a.tiles_met, a.tiles_not_met, a.ks.back());
  if (a.tiles_met > 0)
    c.h += fmt::format(
        " Storage at 8 bits (raw, 3 bytes per coefficient and pixel), counting <b>only the "
        "tiles that meet the budget</b>: adaptive <b>{:.2f} MB</b> against <b>{:.2f} MB</b> for "
        "one k = {} over those tiles: <b>{:.0f}% saved</b>.</p>",
        a.bytes_adaptive / 1e6, a.bytes_uniform / 1e6, a.k_uniform, saved);
  else
    c.h += " No tile meets the budget, so there is no saving to report.</p>";
  c.h += img_tag("charts/" + c.prefix + "adaptive_k.svg", "adaptive k", "wide") + "\n";
}

}  // namespace pano
