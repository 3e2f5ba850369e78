// The report's floor (floor.hpp): the line drawn on the error charts, the floor section, and
// the verdict in words — whether k, the basis or the grid limits the models (report_html.hpp).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "panorelight/report/report_analysis.hpp"
#include "panorelight/report/report_html.hpp"

namespace pano {

namespace {

// Within this many dB of the floor a model is limited by the grid (DESIGN.md "The floor").
constexpr double kGridLimitDb = 1.0;
// Below this gain between the two largest k, more k does not help: the basis is the limit.
constexpr double kFlatGainDb = 0.5;

double floor_metric(const FloorEval& f, Metric m) {
  switch (m) {
    case Metric::Psnr:
      return f.psnr;
    case Metric::SrgbPsnr:
      return f.srgb_psnr;
    case Metric::RelRmse:
      return f.rel_rmse;
    case Metric::Ssim:
      return f.ssim;
  }
  return kNaN;
}

bool db_metric(Metric m) {
  return m == Metric::Psnr || m == Metric::SrgbPsnr;
}

}  // namespace

const FloorEval* main_floor(const OutData& d) {
  for (size_t i = 0; i < d.floors.size(); ++i)
    if (d.floor_scope[i] == "main") return &d.floors[i];
  return nullptr;
}

std::string floor_plot(const OutData& d, const std::string& what,
                       const std::vector<std::string>& grids) {
  auto value = [&](const FloorEval& f, std::string& unit) {
    double v = kNaN;
    if (what == "srgb_psnr") v = f.srgb_psnr, unit = " dB";
    if (what == "psnr") v = f.psnr, unit = " dB";
    if (what == "ssim") v = f.ssim;
    if (what == "rel_rmse") v = f.rel_rmse;
    if (what == "rmse") v = f.rmse;
    if (!std::isfinite(v) || ((what == "rel_rmse" || what == "rmse") && !(v > 0))) return kNaN;
    return v;
  };
  std::string r;
  if (const FloorEval* f = main_floor(d)) {
    std::string unit;
    const double v = value(*f, unit);
    if (std::isfinite(v))
      r += fmt::format(
          ", {:.9g} w l dt 3 lw 2 lc rgb '#1f5fbf' t {}", v,
          gq(fmt::format("floor {}: {}{}", f->spec, fmt_num(v, unit.empty() ? 3 : 1), unit)));
  }
  // The swept grids' floors: dash-dotted, one colour each.
  static const char* kColours[] = {"#3f8f3f", "#9f5f1f", "#7f3f9f", "#3f8f8f"};
  for (size_t g = 0; g < grids.size(); ++g)
    for (size_t i = 0; i < d.floors.size(); ++i) {
      const FloorEval& f = d.floors[i];
      if (d.floor_scope[i] == "main" || f.spec != grids[g]) continue;
      std::string unit;
      const double v = value(f, unit);
      if (!std::isfinite(v)) continue;
      r += fmt::format(
          ", {:.9g} w l dt 4 lw 2 lc rgb '{}' t {}", v, kColours[g % 4],
          gq(fmt::format("floor {}: {}{}", f.spec, fmt_num(v, unit.empty() ? 3 : 1), unit)));
      break;
    }
  return r;
}

json floor_limit_json(const OutData& d, const Budget& b) {
  const FloorEval* f = main_floor(d);
  if (!f || !std::isfinite(f->srgb_psnr)) return nullptr;
  // The verdict in dB: the budget metric when it is a PSNR, else sRGB PSNR.
  const Metric m = db_metric(b.metric) ? b.metric : Metric::SrgbPsnr;
  const double fv = floor_metric(*f, m);
  json j;
  j["metric"] = metric_name(m);
  j["floor"] = num_or_null(fv);
  j["grid"] = f->spec;
  j["rule"] = fmt::format(
      "per fit method on the main grid, its largest k: within {} dB of the floor (or above it) "
      "the grid is the limit; else k is the limit when the last k step gains >= {} dB, the "
      "basis when it gains less",
      kGridLimitDb, kFlatGainDb);
  std::map<std::string, std::vector<const MapsEval*>> by_method;
  for (const MapsEval& e : d.evals)
    if (e.kind == "fit" && e.basis == Basis::Sh && (e.grid.empty() || e.grid == d.grid) &&
        std::isfinite(metric_value(e, m)))
      by_method[e.method].push_back(&e);
  json ms = json::array();
  std::string text;
  for (auto& [method, v] : by_method) {
    std::stable_sort(v.begin(), v.end(),
                     [](const MapsEval* x, const MapsEval* y) { return x->k < y->k; });
    v.erase(std::unique(v.begin(), v.end(),
                        [](const MapsEval* x, const MapsEval* y) { return x->k == y->k; }),
            v.end());
    const MapsEval& top = *v.back();
    const double val = metric_value(top, m), gap = fv - val;
    const MapsEval* prev = v.size() >= 2 ? v[v.size() - 2] : nullptr;
    const double gain = prev ? val - metric_value(*prev, m) : kNaN;
    std::string limit, t;
    if (gap <= kGridLimitDb) {
      limit = "grid";
      t = gap >= 0 ? fmt::format(
                         "{} k = {} is within {} dB of the grid's floor ({:.1f} dB below it): "
                         "the grid is the limit; a denser grid is needed.",
                         method, top.k, kGridLimitDb, gap)
                   : fmt::format(
                         "{} k = {} is {:.1f} dB above the grid's floor: the grid is the "
                         "limit; a denser grid is needed.",
                         method, top.k, -gap);
    } else if (prev && gain >= kFlatGainDb) {
      limit = "k";
      t = fmt::format(
          "{} k = {} is {:.1f} dB below the grid's floor and k = {} → {} still gains {:.1f} dB: "
          "k is the limit (more coefficients help).",
          method, top.k, gap, prev->k, top.k, gain);
    } else {
      limit = "basis";
      t = prev ? fmt::format(
                     "{} k = {} is {:.1f} dB below the grid's floor and k = {} → {} gains only "
                     "{:.1f} dB: the basis is the limit (it cannot hold what the grid's "
                     "samples hold; a data-adaptive basis is needed, not more k).",
                     method, top.k, gap, prev->k, top.k, gain)
               : fmt::format(
                     "{} k = {} is {:.1f} dB below the grid's floor: the basis or k is the "
                     "limit (one k only: sweep k to tell which).",
                     method, top.k, gap);
    }
    ms.push_back({{"method", method},
                  {"k", top.k},
                  {"value", num_or_null(val)},
                  {"below_floor_db", num_or_null(gap)},
                  {"k_prev", prev ? json(prev->k) : json(nullptr)},
                  {"gain_db", num_or_null(gain)},
                  {"limit", limit},
                  {"text", t}});
    text += (text.empty() ? "" : " ") + t;
  }
  j["methods"] = ms;
  // The best model of any basis on the main grid (fit or pack): the same rule, with "k" read
  // as the model's size within its basis (SH k, CPCA clusters x terms): the largest gain from
  // the next smaller model of the same basis and kind.
  const MapsEval* best = nullptr;
  for (const MapsEval& e : d.evals)
    if ((e.grid.empty() || e.grid == d.grid) && std::isfinite(metric_value(e, m)) &&
        (!best || metric_value(e, m) > metric_value(*best, m)))
      best = &e;
  if (best) {
    const double val = metric_value(*best, m), gap = fv - val;
    // The step to it: the largest smaller model of its basis, kind and format that differs in
    // one size parameter only (SH: k; CPCA: clusters at the same terms, else terms at the same
    // clusters).
    const MapsEval* prev = nullptr;
    for (int pass = 0; pass < 2 && !prev; ++pass)
      for (const MapsEval& e : d.evals)
        if (&e != best && e.basis == best->basis && e.kind == best->kind &&
            e.format == best->format && e.method == best->method && e.bytes < best->bytes &&
            (e.grid.empty() || e.grid == d.grid) && std::isfinite(metric_value(e, m)) &&
            (pass == 0 ? e.terms == best->terms : e.clusters == best->clusters) &&
            (!prev || e.bytes > prev->bytes))
          prev = &e;
    const double gain = prev ? val - metric_value(*prev, m) : kNaN;
    double best_sh = kNaN;
    for (const MapsEval& e : d.evals)
      if (e.basis == Basis::Sh && (e.grid.empty() || e.grid == d.grid) &&
          std::isfinite(metric_value(e, m)) && !(metric_value(e, m) <= best_sh))
        best_sh = metric_value(e, m);
    std::string limit, t;
    const std::string who = fmt::format("The best model, {} ({}),", best->name, best->label);
    if (gap <= kGridLimitDb) {
      limit = "grid";
      t = fmt::format("{} is {} the grid's floor: the grid is the limit; a denser grid is needed.",
                      who,
                      gap >= 0 ? fmt::format("within {} dB of ({:.1f} dB below)", kGridLimitDb, gap)
                               : fmt::format("{:.1f} dB above", -gap));
    } else if (prev && gain >= kFlatGainDb) {
      limit = "k";
      t = fmt::format(
          "{} is {:.1f} dB below the grid's floor and the step from {} gains {:.1f} dB: the "
          "model's size (k, clusters or terms) is the limit; a larger {} model helps.",
          who, gap, prev->name, gain, basis_name(best->basis));
    } else {
      limit = "basis";
      t = fmt::format(
          "{} is {:.1f} dB below the grid's floor{}: the basis is the limit (it does not hold "
          "what the grid's samples hold).",
          who, gap,
          prev ? fmt::format(" and the step from {} gains only {:.1f} dB", prev->name, gain)
               : std::string(" (no smaller model of its basis to tell k from the basis)"));
    }
    if (best->basis != Basis::Sh && std::isfinite(best_sh))
      t += fmt::format(" It is {:.1f} dB above the best SH model.", val - best_sh);
    j["best_model"] = {{"dir", best->label},
                       {"label", best->name},
                       {"basis", basis_name(best->basis)},
                       {"bytes", best->bytes},
                       {"value", num_or_null(val)},
                       {"below_floor_db", num_or_null(gap)},
                       {"prev", prev ? json(prev->label) : json(nullptr)},
                       {"gain_db", num_or_null(gain)},
                       {"above_best_sh_db", num_or_null(val - best_sh)},
                       {"limit", limit},
                       {"text", t}};
    text += (text.empty() ? "" : " ") + t;
  } else {
    j["best_model"] = nullptr;
  }
  // Does the grid itself meet the budget?
  const double fb = floor_metric(*f, b.metric);
  j["floor_meets_budget"] = std::isfinite(fb) ? json(meets_budget(b.metric, fb, b.value)) : json();
  if (std::isfinite(fb)) {
    text +=
        (text.empty() ? "" : " ") +
        (meets_budget(b.metric, fb, b.value)
             ? fmt::format("The floor ({}) meets the budget ({}): this grid can hold it.",
                           metric_str(b.metric, fb), metric_str(b.metric, b.value))
             : fmt::format("The floor itself ({}) does not meet the budget ({}): no model on this "
                           "grid is expected to; a denser grid is needed.",
                           metric_str(b.metric, fb), metric_str(b.metric, b.value)));
  }
  // A denser swept grid that raises the floor.
  for (size_t i = 0; i < d.floors.size(); ++i) {
    const FloorEval& g = d.floors[i];
    if (d.floor_scope[i] == "main" || g.grid_lights <= f->grid_lights) continue;
    const double gv = floor_metric(g, m);
    if (std::isfinite(gv) && gv - fv > kGridLimitDb)
      text += fmt::format(" Grid {} ({} lights) raises the floor by {:.1f} dB.", g.spec,
                          g.grid_lights, gv - fv);
  }
  j["text"] = text;
  return j;
}

std::string floor_summary(const OutData& d, const Budget& b) {
  const json j = floor_limit_json(d, b);
  if (j.is_null()) return "";
  return "<p><b>What limits the models:</b> " + html_escape(j["text"].get<std::string>()) +
         " <span class=\"small\">(floor: the grid's own samples, uncompressed and "
         "interpolated between neighbouring grid lights; see \"The grid's floor\")</span></p>\n";
}

namespace {

// The fit with the best sRGB PSNR on floor i's grid (the main evals for the main grid, that
// sweep grid's fits otherwise); nullptr when none.
const MapsEval* best_fit_on(const OutData& d, size_t i) {
  const FloorEval& f = d.floors[i];
  const MapsEval* best = nullptr;
  auto consider = [&](const MapsEval& e) {
    if (e.kind != "fit" || !std::isfinite(e.srgb_psnr_dir)) return;
    if (!best || e.srgb_psnr_dir > best->srgb_psnr_dir) best = &e;
  };
  if (d.floor_scope[i] == "main") {
    for (const MapsEval& e : d.evals)
      if (e.grid.empty() || e.grid == f.spec) consider(e);
  } else {
    for (const GridEval& g : d.grids)
      if (g.spec == f.spec)
        for (const MapsEval& e : g.fits) consider(e);
  }
  return best;
}

}  // namespace

void section_floor(ReportCtx& c, const OutData& d, json& sj) {
  c.h += "<h3>The grid's floor: what the light grid itself holds</h3>\n";
  json jf = json::array();
  for (size_t i = 0; i < d.floors.size(); ++i) {
    json e = floor_to_json(d.floors[i]);
    e["scope"] = d.floor_scope[i];
    const MapsEval* b = best_fit_on(d, i);
    e["best_fit"] =
        b ? json{{"dir", b->label},
                 {"label", b->name},
                 {"basis", basis_name(b->basis)},
                 {"method", b->method},
                 {"k", b->k},
                 {"srgb_psnr", num_or_null(b->srgb_psnr_dir)},
                 {"below_floor_db", num_or_null(d.floors[i].srgb_psnr - b->srgb_psnr_dir)}}
          : json(nullptr);
    jf.push_back(e);
  }
  sj["floor"] = jf;
  const Budget b = report_budget(c.opt.metric, c.opt.budget);
  sj["floor_limit"] = floor_limit_json(d, b);
  if (d.floors.empty()) {
    c.h +=
        "<p class=\"nodata\">No data: the floor needs the tile store (OUT/tiles; a swept grid "
        "without one: its bake, replayed) and held-out directional lights.</p>\n";
    return;
  }
  c.h +=
      "<p>The held-out directional lights relit straight from the uncompressed grid samples "
      "in the tile store (a grid baked without one, e.g. a dense grid: the grid lights it "
      "needs rendered again from its bake, rounded to half as the tile store holds them), "
      "interpolated between neighbouring grid lights (bilinear in θ, φ on "
      "lat-long grids, as GL_LINEAR would; planar barycentric over the spherical Delaunay "
      "triangulation on Fibonacci and Gauss grids; grid_interp.hpp), + emissive, against the "
      "held-out truth over hit pixels. No model on a grid can be expected to do better than its "
      "floor; one within about 1 dB of it is limited by the grid, not by its basis or k. "
      "Dotted blue on the error charts.</p>\n";
  c.h +=
      "<table><tr><th>grid</th><th>lights</th><th>sRGB PSNR (dB)</th><th>linear PSNR (dB)</th>"
      "<th>rel. RMSE</th><th>SSIM</th><th>RMSE</th><th>lights counted</th><th>folder</th>"
      "<th>best fit on the grid</th><th>its sRGB PSNR (dB)</th><th>below the floor (dB)</th>"
      "</tr>\n";
  for (size_t i = 0; i < d.floors.size(); ++i) {
    const FloorEval& f = d.floors[i];
    const MapsEval* bf = best_fit_on(d, i);
    c.h += fmt::format(
        "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
        "<td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
        html_escape(f.spec), f.grid_lights, fmt_num(f.srgb_psnr), fmt_num(f.psnr),
        fmt_num(f.rel_rmse, 3), fmt_num(f.ssim, 4), fmt_num(f.rmse, 5), f.counted(),
        html_escape((d.floor_scope[i] == "main" ? "" : d.floor_scope[i] + "/") +
                    (f.source == "replay" ? "bake (replayed)" : "tiles")),
        bf ? html_escape(fmt::format("{} ({})", bf->name, bf->label)) : "–",
        bf ? fmt_num(bf->srgb_psnr_dir) : "–",
        bf ? fmt_num(f.srgb_psnr - bf->srgb_psnr_dir, 1) : "–");
  }
  c.h += "</table>\n";
  // Per light, the main grid's floor beside the main model's error.
  const FloorEval* f = main_floor(d);
  const MapsEval* held = d.main_pack >= 0  ? &d.evals[d.main_pack]
                         : d.main_fit >= 0 ? &d.evals[d.main_fit]
                                           : nullptr;
  if (f && !f->stats.empty()) {
    c.h += fmt::format(
        "<table><tr><th>held-out light</th><th>floor {} sRGB PSNR (dB)</th><th>floor rel. "
        "RMSE</th>{}</tr>\n",
        html_escape(f->spec),
        held ? fmt::format("<th>{} sRGB PSNR (dB)</th><th>below the floor (dB)</th>",
                           html_escape(held->label))
             : std::string());
    for (size_t k = 0; k < f->stats.size(); ++k) {
      const size_t li = f->heldout[k];
      const std::string name =
          li < d.heldout.lights.size() ? d.heldout.lights[li].name : fmt::format("light-{}", li);
      std::string model;
      if (held && li < held->lights.size())
        model = fmt::format("<td>{}</td><td>{}</td>", fmt_num(held->lights[li].srgb_psnr),
                            fmt_num(f->stats[k].srgb_psnr - held->lights[li].srgb_psnr, 1));
      c.h += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td>{}</tr>\n", html_escape(name),
                         fmt_num(f->stats[k].srgb_psnr), fmt_num(f->stats[k].rel_rmse, 3), model);
    }
    c.h += "</table>\n";
  }
  c.h += floor_summary(d, b);
}

}  // namespace pano
