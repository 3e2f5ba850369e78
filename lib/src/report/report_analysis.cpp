// The report's conclusions from measured data: the recommendation and adaptive k
// (report_analysis.hpp).
#include "panorelight/report/report_analysis.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "panorelight/core/error.hpp"

namespace pano {

json eval_to_json(const MapsEval& e) {
  json j;
  j["dir"] = e.label;
  j["label"] = e.name;
  j["basis"] = basis_name(e.basis);
  if (e.basis == Basis::Cpca) {
    j["clusters"] = e.clusters;
    j["terms"] = e.terms;
  }
  j["kind"] = e.kind;
  j["scope"] = e.scope;
  j["k"] = e.k;
  j["method"] = e.method;
  j["format"] = e.format;
  j["grid"] = e.grid;
  j["grid_lights"] = e.grid_lights;
  j["bytes"] = e.bytes;
  j["cpu_fps"] = num_or_null(e.fps);
  j["psnr_directional_mean_db"] = num_or_null(e.psnr_dir);
  j["ssim_directional_mean"] = num_or_null(e.ssim_dir);
  j["rmse_directional_mean"] = num_or_null(e.rmse_dir);
  j["srgb_psnr_directional_mean_db"] = num_or_null(e.srgb_psnr_dir);
  j["rel_rmse_directional_mean"] = num_or_null(e.rel_rmse_dir);
  j["psnr_point_mean_db"] = num_or_null(e.psnr_point);
  j["min_value_directional"] = num_or_null(e.min_value);
  j["band_rms"] = e.band_rms;
  j["black_lights"] = e.black_lights;
  json per = json::array();
  for (size_t i = 0; i < e.lights.size(); ++i) {
    json l = stats_to_json(e.lights[i]);
    if (i < e.wrong_side.size() && std::isfinite(e.wrong_side[i]))
      l["wrong_side_fraction"] = e.wrong_side[i];  // a sun-path frame (wrong_side.hpp)
    per.push_back(l);
  }
  j["lights"] = per;
  if (!e.envs.empty()) {  // environment and sky truths (heldout.json "environments")
    json pe = json::array();
    for (const CompareStats& s : e.envs) pe.push_back(stats_to_json(s));
    j["environments"] = pe;
    j["srgb_psnr_environment_mean_db"] = num_or_null(e.srgb_psnr_env);
    j["rel_rmse_environment_mean"] = num_or_null(e.rel_rmse_env);
  }
  if (e.info.fit && e.info.fit->basis == Basis::Sh) {  // the SH fit's conditioning (fit.json)
    j["condition_number"] = num_or_null(sh_condition(e, false));
    j["fit_condition_number"] = num_or_null(sh_condition(e, true));
    j["loo_rms_relative"] = num_or_null(e.info.fit->sh.loo_rms_relative.value_or(kNaN));
  }
  if (e.info.pack && e.info.pack->quantisation) {
    const PackQuantisation& q = *e.info.pack->quantisation;
    j["quantisation"] = {{"rms_error", q.rms_error},
                         {"max_error", q.max_error},
                         {"clamped", q.clamped},
                         {"space", q.space}};
  }
  return j;
}

Metric parse_metric(const std::string& name) {
  if (name == "psnr") return Metric::Psnr;
  if (name == "srgb-psnr") return Metric::SrgbPsnr;
  if (name == "rel-rmse") return Metric::RelRmse;
  if (name == "ssim") return Metric::Ssim;
  throw_usage("--metric must be psnr, srgb-psnr, rel-rmse or ssim, not '{}'", name);
}

std::string metric_name(Metric m) {
  switch (m) {
    case Metric::Psnr:
      return "psnr";
    case Metric::SrgbPsnr:
      return "srgb-psnr";
    case Metric::RelRmse:
      return "rel-rmse";
    case Metric::Ssim:
      return "ssim";
  }
  return "?";
}

std::string metric_unit(Metric m) {
  return m == Metric::Psnr || m == Metric::SrgbPsnr ? "dB" : "";
}

bool metric_higher_is_better(Metric m) {
  return m != Metric::RelRmse;
}

void check_budget(Metric m, double budget) {
  if (!std::isfinite(budget)) throw_usage("--budget must be finite");
  if (m == Metric::RelRmse && !(budget > 0))
    throw_usage("--budget for rel-rmse must be > 0 (a relative RMS error), not {}", budget);
  if (m == Metric::Ssim && !(budget > -1 && budget <= 1))
    throw_usage("--budget for ssim must be in (-1, 1], not {}", budget);
}

double metric_value(const MapsEval& e, Metric m) {
  switch (m) {
    case Metric::Psnr:
      return e.psnr_dir;
    case Metric::SrgbPsnr:
      return e.srgb_psnr_dir;
    case Metric::RelRmse:
      return e.rel_rmse_dir;
    case Metric::Ssim:
      return e.ssim_dir;
  }
  return kNaN;
}

double tile_metric(const MapsEval& e, Metric m, size_t t) {
  auto at = [t](const std::vector<double>& v) { return t < v.size() ? v[t] : kNaN; };
  auto db = [](double mse) {
    return std::isnan(mse) ? kNaN : mse > 0 ? -10 * std::log10(mse) : INFINITY;
  };
  switch (m) {
    case Metric::Psnr:
      return db(at(e.tile_nmse));
    case Metric::SrgbPsnr:
      return db(at(e.tile_srgb_mse));
    case Metric::RelRmse:
      return at(e.tile_rel_rmse);
    case Metric::Ssim:
      return at(e.tile_ssim);
  }
  return kNaN;
}

bool meets_budget(Metric m, double value, double budget) {
  if (std::isnan(value)) return false;
  return metric_higher_is_better(m) ? value >= budget : value <= budget;
}

std::string metric_axis(Metric m) {
  switch (m) {
    case Metric::Psnr:
      return "linear PSNR (dB)";
    case Metric::SrgbPsnr:
      return "sRGB PSNR (dB)";
    case Metric::RelRmse:
      return "relative RMSE";
    case Metric::Ssim:
      return "SSIM";
  }
  return "?";
}

std::string metric_str(Metric m, double v) {
  if (m == Metric::Psnr || m == Metric::SrgbPsnr) return fmt_num(v, 2) + " dB";
  return fmt_num(v, 4);
}

Budget report_budget(const std::string& metric, double budget) {
  Budget b;
  b.metric = parse_metric(metric);
  b.value = budget;
  check_budget(b.metric, budget);
  return b;
}

json budget_json(const Budget& b) {
  return json{{"metric", metric_name(b.metric)},
              {"budget", b.value},
              {"unit", metric_unit(b.metric)},
              {"higher_is_better", metric_higher_is_better(b.metric)}};
}

namespace {
// a is better than b in the metric (NaN is worst).
bool better(Metric m, double a, double b) {
  if (std::isnan(a)) return false;
  if (std::isnan(b)) return true;
  return metric_higher_is_better(m) ? a > b : a < b;
}
}  // namespace

namespace {

bool on_main_grid(const OutData& d, const MapsEval& e) {
  return e.grid.empty() || e.grid == d.grid;
}

// A pack the recommendation may name: one of the main grid, a swept grid's
// (OUT/sweep/grid-*/pack-*, scope "grid": e.g. a dense grid's, baked without a tile store), or
// one of the main bake's on another grid (OUT/sweep/pack-*: a vis model whose visibility the
// fit traced on a denser grid, --vis-grid).
bool candidate_pack(const OutData& d, const MapsEval& e) {
  return e.kind == "pack" && (on_main_grid(d, e) || e.scope == "grid" || e.scope == "sweep");
}

// The reference size: the SH k=16 u8 pack of the main grid, else the main pack.
int reference_pack(const OutData& d) {
  for (size_t i = 0; i < d.evals.size(); ++i) {
    const MapsEval& e = d.evals[i];
    if (e.kind == "pack" && e.basis == Basis::Sh && e.k == 16 && e.format == "u8" &&
        on_main_grid(d, e))
      return int(i);
  }
  return d.main_pack;
}

std::string model_size(const MapsEval& e) {
  return fmt::format("{:.2f} MB", double(e.bytes) / 1e6);
}

}  // namespace

Recommendation recommend(const OutData& d, const Budget& b) {
  Recommendation r;
  r.rule = fmt::format(
      "among the packed models of every basis on the main bake (OUT/pack and "
      "OUT/sweep/pack-*: SH maps, CPCA, vis on any visibility grid) and on the swept grids "
      "(OUT/sweep/grid-*/pack-*), "
      "the one with the fewest bytes on disk whose mean {} over the held-out directional "
      "lights {} the budget {} (ties: the better value, then "
      "smaller k); for SH, the grid: the one with the fewest lights among the main grid and the "
      "swept grids whose float fit at the same k also meets the budget; when none meets it, "
      "none meets the budget and the best one within the bytes of the SH k=16 u8 pack (else "
      "the main pack) is named instead",
      metric_name(b.metric),
      metric_higher_is_better(b.metric) ? "is >=" : "is <=", metric_str(b.metric, b.value));
  for (size_t i = 0; i < d.evals.size(); ++i) {
    const MapsEval& e = d.evals[i];
    const double v = metric_value(e, b.metric);
    if (!candidate_pack(d, e) || std::isnan(v)) continue;
    if (meets_budget(b.metric, v, b.value)) {
      const MapsEval* c = r.eval >= 0 ? &d.evals[r.eval] : nullptr;
      if (!c || e.bytes < c->bytes ||
          (e.bytes == c->bytes && (better(b.metric, v, metric_value(*c, b.metric)) ||
                                   (v == metric_value(*c, b.metric) && e.k < c->k))))
        r.eval = int(i);
    } else if (r.best < 0 || better(b.metric, v, metric_value(d.evals[r.best], b.metric))) {
      r.best = int(i);
    }
  }
  r.met = r.eval >= 0;
  r.reference = reference_pack(d);
  if (!r.met && r.reference >= 0) {
    const uint64_t cap = d.evals[r.reference].bytes;
    for (size_t i = 0; i < d.evals.size(); ++i) {
      const MapsEval& e = d.evals[i];
      const double v = metric_value(e, b.metric);
      if (!candidate_pack(d, e) || std::isnan(v) || e.bytes > cap) continue;
      if (r.within < 0 || better(b.metric, v, metric_value(d.evals[r.within], b.metric)))
        r.within = int(i);
    }
  }
  r.chosen = r.met ? r.eval : r.within >= 0 ? r.within : r.best;
  r.grid = d.grid;
  r.grid_lights = d.manifest.contains("grid") ? d.manifest["grid"].value("count", size_t(0)) : 0;
  if (r.met && !on_main_grid(d, d.evals[r.eval])) {  // a swept grid's pack: its grid
    r.grid = d.evals[r.eval].grid;
    r.grid_lights = d.evals[r.eval].grid_lights;
  }
  if (r.met && d.evals[r.eval].basis == Basis::Sh) {
    const int k = d.evals[r.eval].k;
    for (const GridEval& g : d.grids)
      for (const MapsEval& f : g.fits)
        if (f.basis == Basis::Sh && f.k == k &&
            meets_budget(b.metric, metric_value(f, b.metric), b.value) && f.grid_lights > 0 &&
            f.grid_lights < r.grid_lights) {
          r.grid = g.spec;
          r.grid_lights = f.grid_lights;
          r.grid_eval_label = f.label;
        }
  }
  if (r.chosen >= 0) {
    const MapsEval& e = d.evals[r.chosen];
    const std::string what =
        fmt::format("{} ({}, {} on disk, {} {})", e.name, e.label, model_size(e),
                    metric_name(b.metric), metric_str(b.metric, metric_value(e, b.metric)));
    if (r.met) {
      r.sentence = fmt::format("{} is the smallest model that meets the budget ({} {}).", what,
                               metric_name(b.metric), metric_str(b.metric, b.value));
    } else if (r.within >= 0) {
      const MapsEval& ref = d.evals[r.reference];
      r.sentence = fmt::format(
          "No model meets the budget ({} {}); the best within the bytes of {} ({}) is {}{}.",
          metric_name(b.metric), metric_str(b.metric, b.value), ref.name, model_size(ref), what,
          r.within == r.reference
              ? ""
              : fmt::format(", against {} for {}",
                            metric_str(b.metric, metric_value(ref, b.metric)), ref.name));
    } else {
      r.sentence = fmt::format(
          "No model meets the budget ({} {}) and there is no SH k=16 u8 pack to size against; "
          "the best measured is {}.",
          metric_name(b.metric), metric_str(b.metric, b.value), what);
    }
  }
  return r;
}

json recommendation_json(const OutData& d, const Budget& b, const Recommendation& r) {
  json j = budget_json(b);
  j["rule"] = r.rule;
  j["met"] = r.met;
  if (r.met) {
    const MapsEval& e = d.evals[r.eval];
    j["k"] = e.k;
    j["format"] = e.format;
    j["grid"] = r.grid;
    j["grid_lights"] = r.grid_lights;
    j["method"] = e.method;
    j["value"] = num_or_null(metric_value(e, b.metric));
    j["psnr_db"] = num_or_null(e.psnr_dir);
    j["srgb_psnr_db"] = num_or_null(e.srgb_psnr_dir);
    j["rel_rmse"] = num_or_null(e.rel_rmse_dir);
    j["ssim"] = num_or_null(e.ssim_dir);
    j["bytes"] = e.bytes;
    j["cpu_fps"] = num_or_null(e.fps);
    j["psnr_point_db"] = num_or_null(e.psnr_point);
    j["dir"] = e.label;
  } else if (r.best >= 0) {
    j["best"] = eval_to_json(d.evals[r.best]);
  }
  j["meets_budget"] = r.met;
  if (r.chosen < 0) {
    j["folder"] = nullptr;
    j["sentence"] = "No packed model with held-out errors: nothing to recommend.";
    return j;
  }
  const MapsEval& e = d.evals[r.chosen];
  j["folder"] = e.dir;
  j["label"] = e.name;
  j["basis"] = basis_name(e.basis);
  if (e.basis == Basis::Cpca) {
    j["clusters"] = e.clusters;
    j["terms"] = e.terms;
  } else {
    j["k"] = e.k;
  }
  j["format"] = e.format;
  j["grid"] = r.met ? r.grid : (e.grid.empty() ? d.grid : e.grid);
  j["bytes"] = e.bytes;
  j["value"] = num_or_null(metric_value(e, b.metric));
  j["heldout"] = {{"srgb_psnr_directional_mean_db", num_or_null(e.srgb_psnr_dir)},
                  {"psnr_directional_mean_db", num_or_null(e.psnr_dir)},
                  {"rel_rmse_directional_mean", num_or_null(e.rel_rmse_dir)},
                  {"ssim_directional_mean", num_or_null(e.ssim_dir)},
                  {"psnr_point_mean_db", num_or_null(e.psnr_point)},
                  {"srgb_psnr_environment_mean_db", num_or_null(e.srgb_psnr_env)},
                  {"rel_rmse_environment_mean", num_or_null(e.rel_rmse_env)}};
  j["cpu_fps"] = num_or_null(e.fps);
  j["choice"] = r.met           ? "smallest meeting the budget"
                : r.within >= 0 ? "best within the SH k=16 u8 pack's bytes"
                                : "best measured";
  if (r.reference >= 0)
    j["reference"] = {{"folder", d.evals[r.reference].dir},
                      {"label", d.evals[r.reference].name},
                      {"bytes", d.evals[r.reference].bytes},
                      {"value", num_or_null(metric_value(d.evals[r.reference], b.metric))}};
  j["sentence"] = r.sentence;
  return j;
}

int best_model(const OutData& d, const Budget& b) {
  const Recommendation r = recommend(d, b);
  const int main = d.main_pack >= 0 ? d.main_pack : d.main_fit;
  if (r.chosen >= 0 && r.chosen != main) return r.chosen;
  int best = -1;
  for (size_t i = 0; i < d.evals.size(); ++i) {
    const MapsEval& e = d.evals[i];
    if (int(i) == main || !(on_main_grid(d, e) || candidate_pack(d, e)) ||
        std::isnan(metric_value(e, b.metric)))
      continue;
    if (best < 0 ||
        better(b.metric, metric_value(e, b.metric), metric_value(d.evals[best], b.metric)))
      best = int(i);
  }
  return best;
}

AdaptiveK adaptive_k(const OutData& d, const Budget& b) {
  AdaptiveK a;
  // The fits of the main method at every k (main fit + sweep fits), one per k.
  std::string method = d.main_fit >= 0 ? d.evals[d.main_fit].method : "lsq";
  a.method = method;
  std::vector<const MapsEval*> fits;
  for (const MapsEval& e : d.evals)
    if (e.kind == "fit" && e.basis == Basis::Sh && e.method == method && !e.tile_nmse.empty() &&
        (e.grid.empty() || e.grid == d.grid)) {
      bool dup = false;
      for (const MapsEval* f : fits) dup = dup || f->k == e.k;
      if (!dup) fits.push_back(&e);
    }
  std::sort(fits.begin(), fits.end(), [](auto* x, auto* y) { return x->k < y->k; });
  if (fits.size() < 2) return a;
  for (const MapsEval* f : fits) a.ks.push_back(f->k);
  const HeldoutSet& h = d.heldout;
  a.tiles_x = h.tiles_x();
  a.tiles_y = h.tiles_y();
  const size_t nt = size_t(a.tiles_x) * a.tiles_y;
  a.tile_k.assign(nt, 0);
  a.tile_met.assign(nt, 0);
  double adaptive = 0, pixels = 0;
  for (size_t t = 0; t < nt; ++t) {
    int k = 0;
    bool met = false, any = false;
    for (const MapsEval* f : fits) {
      const double v = tile_metric(*f, b.metric, t);
      if (std::isnan(v)) continue;  // no hit pixel in the tile
      any = true;
      if (meets_budget(b.metric, v, b.value)) {
        k = f->k;
        met = true;
        break;
      }
    }
    a.tile_k[t] = met ? k : 0;  // not met: shown apart (tile_met 0), no k
    a.tile_met[t] = any ? (met ? 1 : 0) : 2;
    if (any && !met) ++a.tiles_not_met;
    if (!met) continue;  // the savings count only the tiles that meet the budget
    ++a.tiles_met;
    const int tx = int(t % a.tiles_x), ty = int(t / a.tiles_x);
    const int w = std::min(h.tile_w, h.width - tx * h.tile_w);
    const int hh = std::min(h.tile_h, h.height - ty * h.tile_h);
    adaptive += double(w) * hh * k;
    pixels += double(w) * hh;
    a.k_uniform = std::max(a.k_uniform, k);
  }
  // Storage at 8 bits per coefficient and channel (3 bytes per coefficient per pixel), raw.
  a.bytes_adaptive = adaptive * 3;
  a.bytes_uniform = pixels * a.k_uniform * 3;
  return a;
}

json adaptive_to_json(const AdaptiveK& a) {
  if (a.ks.empty()) return nullptr;
  return json{{"method", a.method},
              {"k_values", a.ks},
              {"tiles", {a.tiles_x, a.tiles_y}},
              {"tile_k", a.tile_k},
              {"tile_met", a.tile_met},
              {"tiles_meeting_budget", a.tiles_met},
              {"tiles_not_meeting_budget_at_max_k", a.tiles_not_met},
              {"k_uniform", a.k_uniform},
              {"bytes_adaptive_u8_raw", a.bytes_adaptive},
              {"bytes_uniform_u8_raw", a.bytes_uniform},
              {"saving_fraction",
               a.bytes_uniform > 0 ? json(1 - a.bytes_adaptive / a.bytes_uniform) : json(nullptr)},
              {"definition",
               "per tile, the smallest swept k whose tile value of the budget metric (over the "
               "tile's hit pixels and the held-out directional lights, report_analysis.hpp) "
               "meets the budget; tile_met: 1 met, 0 not met even at the largest k (tile_k 0), "
               "2 no hit pixel (tile_k 0); storage counts ONLY the tiles that meet the budget: "
               "sum over them of pixels * k * 3 bytes (u8, before PNG compression) against one "
               "k for all of them = their largest k"}};
}

}  // namespace pano
