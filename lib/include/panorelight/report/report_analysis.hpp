// panorelight — the report's conclusions from measured data (report.hpp): the
// recommendation (the smallest packed model of any basis, fewest bytes on disk, meeting the
// budget in the chosen metric; when none does, the best one within the bytes of the SH k=16 u8
// pack; candidates: the packs of the main grid and those of the swept grids, OUT/sweep/grid-*/
// pack-*, e.g. a dense grid's) and adaptive k (per tile the smallest SH k meeting it). Internal to
// report*.cpp.
//
// Budget metrics (ReportOptions::metric), each the MEAN over the held-out directional lights
// with a non-black truth (report.hpp), per-light values as metrics.hpp defines them:
//   psnr       linear PSNR, peak = max of the truth, dB, higher is better;
//   srgb-psnr  PSNR of sRGB-encoded values clamped to [0, 1], peak 1, dB, higher is better;
//   rel-rmse   rmse / rms(truth), lower is better;
//   ssim       SSIM of the sRGB luminance, higher is better.
// "Meets the budget": value >= budget (lower-is-better metrics: value <= budget). Per tile
// (adaptive k) the same metric over the tile's hit pixels, pooled over the lights:
//   psnr -10·log10(mean of se/peak²), srgb-psnr -10·log10(mean sRGB se), rel-rmse
//   sqrt(Σ se / Σ truth²), ssim the mean of the SSIM map (se: squared error per channel).
#pragma once
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "panorelight/report/report_data.hpp"

namespace pano {

using json = nlohmann::ordered_json;

json eval_to_json(const MapsEval& e);

enum class Metric { Psnr, SrgbPsnr, RelRmse, Ssim };
// "psnr" | "srgb-psnr" | "rel-rmse" | "ssim"; throws Error Usage otherwise.
Metric parse_metric(const std::string& name);
std::string metric_name(Metric m);
std::string metric_unit(Metric m);  // "dB" or ""
bool metric_higher_is_better(Metric m);
// Checks that `budget` is a finite value the metric can take; throws Error Usage otherwise.
void check_budget(Metric m, double budget);
// The evaluation's mean over directional lights in `m` (NaN when none).
double metric_value(const MapsEval& e, Metric m);
// Tile t's value in `m` (NaN when the tile has no hit pixel or no data).
double tile_metric(const MapsEval& e, Metric m, size_t t);
bool meets_budget(Metric m, double value, double budget);
// "30.0 dB", "0.900" — a value with the metric's unit, for the page.
std::string metric_str(Metric m, double v);

struct Budget {
  Metric metric = Metric::SrgbPsnr;
  double value = 30;
};
// The options' metric and budget, checked (throws Error Usage).
Budget report_budget(const std::string& metric, double budget);
// {"metric", "budget", "unit", "higher_is_better"} for report.json.
json budget_json(const Budget& b);

struct Recommendation {
  bool met = false;
  int eval = -1;  // index into OutData::evals of the chosen pack (when met)
  int best = -1;  // when not met: the pack closest to the budget (best in the metric)
  // The reference size: the SH k=16 u8 pack of the main grid (else the main pack; -1: none).
  int reference = -1;
  // When not met: the best pack in the metric whose bytes are at most the reference's.
  int within = -1;
  // The pack the recommendation names (report.json recommendation.folder): eval when met,
  // else within, else best; -1 when no pack has held-out errors.
  int chosen = -1;
  std::string sentence;  // the recommendation in words
  std::string grid, grid_eval_label;
  size_t grid_lights = 0;
  std::string rule;
};
Recommendation recommend(const OutData& d, const Budget& b);
// The recommendation as report.json "recommendation" (keys of the SH-only report kept: metric,
// budget, unit, higher_is_better, rule, met, and k/format/grid/... or best).
json recommendation_json(const OutData& d, const Budget& b, const Recommendation& r);
// The model shown beside the main one in the images: the recommendation's pack, or when that
// is the main model itself (or none), the best other pack or fit of the main grid (or pack of
// a swept grid) in the metric; -1 when there is none.
int best_model(const OutData& d, const Budget& b);
// The metric's name for a chart axis: "sRGB PSNR (dB)", "relative RMSE", ...
std::string metric_axis(Metric m);

struct AdaptiveK {
  std::string method;
  std::vector<int> ks;  // swept k values (empty: not enough fits)
  int tiles_x = 0, tiles_y = 0;
  std::vector<int> tile_k;
  std::vector<int> tile_met;  // 1 met, 0 not met at the largest k, 2 no hit pixel
  int tiles_not_met = 0, tiles_met = 0;
  int k_uniform = 0;  // the largest k of the tiles that meet the budget
  double bytes_adaptive = 0, bytes_uniform = 0;
};
AdaptiveK adaptive_k(const OutData& d, const Budget& b);
json adaptive_to_json(const AdaptiveK& a);

}  // namespace pano
