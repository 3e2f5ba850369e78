// panorelight — the report's conclusions from measured data (report.hpp): the
// recommendation (the smallest (k, grid, format) meeting the PSNR budget) and adaptive k (per
// tile the smallest k meeting it). Internal to report*.cpp.
#pragma once
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "panorelight/report_data.hpp"

namespace pano {

using json = nlohmann::ordered_json;

json eval_to_json(const MapsEval& e);

struct Recommendation {
  bool met = false;
  int eval = -1;  // index into OutData::evals of the chosen pack (when met)
  int best = -1;  // when not met: the pack closest to the budget
  std::string grid, grid_eval_label;
  size_t grid_lights = 0;
  std::string rule;
};
Recommendation recommend(const OutData& d, double budget);

struct AdaptiveK {
  std::string method;
  std::vector<int> ks;  // swept k values (empty: not enough fits)
  int tiles_x = 0, tiles_y = 0;
  std::vector<int> tile_k;
  std::vector<int> tile_met;  // 1 met, 0 not met at the largest k, 2 no hit pixel
  int tiles_not_met = 0;
  int k_uniform = 0;
  double bytes_adaptive = 0, bytes_uniform = 0;
};
AdaptiveK adaptive_k(const OutData& d, double budget);
json adaptive_to_json(const AdaptiveK& a);

}  // namespace pano
