// The report's conclusions from measured data: the recommendation and adaptive k
// (report_analysis.hpp).
#include "panorelight/report_analysis.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace pano {

json eval_to_json(const MapsEval& e) {
  json j;
  j["dir"] = e.label;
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
  j["psnr_point_mean_db"] = num_or_null(e.psnr_point);
  j["min_value_directional"] = num_or_null(e.min_value);
  j["band_rms"] = e.band_rms;
  j["black_lights"] = e.black_lights;
  json per = json::array();
  for (const CompareStats& s : e.lights) {
    json l = stats_to_json(s);
    per.push_back(l);
  }
  j["lights"] = per;
  if (e.meta.contains("condition_number")) j["condition_number"] = e.meta["condition_number"];
  if (e.meta.contains("fit_condition_number"))
    j["fit_condition_number"] = e.meta["fit_condition_number"];
  if (e.meta.contains("loo_rms_relative")) j["loo_rms_relative"] = e.meta["loo_rms_relative"];
  if (e.meta.contains("quantisation")) j["quantisation"] = e.meta["quantisation"];
  return j;
}

Recommendation recommend(const OutData& d, double budget) {
  Recommendation r;
  r.rule =
      "among the packed SH maps of the main grid (OUT/pack and OUT/sweep/pack-*), the smallest "
      "size on disk whose mean linear PSNR over the held-out directional lights is >= the budget "
      "(ties: smaller k); the grid: the one with the fewest lights among the main grid and the "
      "swept grids whose float fit at the same k also meets the budget";
  double best_psnr = -1e300;
  for (size_t i = 0; i < d.evals.size(); ++i) {
    const MapsEval& e = d.evals[i];
    if (e.kind != "pack" || !std::isfinite(e.psnr_dir) || (!e.grid.empty() && e.grid != d.grid))
      continue;
    if (e.psnr_dir >= budget) {
      if (r.eval < 0 || e.bytes < d.evals[r.eval].bytes ||
          (e.bytes == d.evals[r.eval].bytes && e.k < d.evals[r.eval].k))
        r.eval = int(i);
    } else if (e.psnr_dir > best_psnr) {
      best_psnr = e.psnr_dir;
      r.best = int(i);
    }
  }
  r.met = r.eval >= 0;
  r.grid = d.grid;
  r.grid_lights = d.manifest.contains("grid") ? d.manifest["grid"].value("count", size_t(0)) : 0;
  if (r.met) {
    const int k = d.evals[r.eval].k;
    for (const GridEval& g : d.grids)
      for (const MapsEval& f : g.fits)
        if (f.k == k && std::isfinite(f.psnr_dir) && f.psnr_dir >= budget && f.grid_lights > 0 &&
            f.grid_lights < r.grid_lights) {
          r.grid = g.spec;
          r.grid_lights = f.grid_lights;
          r.grid_eval_label = f.label;
        }
  }
  return r;
}

AdaptiveK adaptive_k(const OutData& d, double budget) {
  AdaptiveK a;
  // The fits of the main method at every k (main fit + sweep fits), one per k.
  std::string method = d.main_fit >= 0 ? d.evals[d.main_fit].method : "lsq";
  a.method = method;
  std::vector<const MapsEval*> fits;
  for (const MapsEval& e : d.evals)
    if (e.kind == "fit" && e.method == method && !e.tile_nmse.empty() &&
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
    const int tx = int(t % a.tiles_x), ty = int(t / a.tiles_x);
    const int w = std::min(h.tile_w, h.width - tx * h.tile_w);
    const int hh = std::min(h.tile_h, h.height - ty * h.tile_h);
    int k = 0;
    bool met = false, any = false;
    for (const MapsEval* f : fits) {
      const double nmse = f->tile_nmse[t];
      if (std::isnan(nmse)) continue;  // no hit pixel in the tile
      any = true;
      const double psnr = nmse > 0 ? -10 * std::log10(nmse) : INFINITY;
      if (psnr >= budget) {
        k = f->k;
        met = true;
        break;
      }
    }
    if (!any)
      k = 0;  // nothing visible: no coefficients needed
    else if (!met)
      k = fits.back()->k;
    a.tile_k[t] = k;
    a.tile_met[t] = any ? (met ? 1 : 0) : 2;
    if (any && !met) ++a.tiles_not_met;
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
              {"tiles_not_meeting_budget_at_max_k", a.tiles_not_met},
              {"k_uniform", a.k_uniform},
              {"bytes_adaptive_u8_raw", a.bytes_adaptive},
              {"bytes_uniform_u8_raw", a.bytes_uniform},
              {"saving_fraction",
               a.bytes_uniform > 0 ? json(1 - a.bytes_adaptive / a.bytes_uniform) : json(nullptr)},
              {"definition",
               "per tile, the smallest swept k whose tile PSNR = -10 log10(mean over held-out "
               "directional lights and hit pixels of MSE/peak^2) meets the budget (the largest k "
               "when none does; 0 for tiles without hit pixels); storage = sum over tiles of "
               "pixels * k * 3 bytes (u8, before PNG compression) against one k for all = the "
               "largest tile k"}};
}

}  // namespace pano
