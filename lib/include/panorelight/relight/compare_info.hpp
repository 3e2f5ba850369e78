// panorelight — relight/compare.json (pano-relight --compare DIR): per relit image, its truth
// and the metrics of metrics.hpp, as one struct with its read and write. pano-relight writes it
// (relight_job.cpp); the report reads it to cross-check its own evaluation (report_page.cpp).
//
// On disk: {"provenance", "conventions", "metrics" (the metrics' definitions), "params",
// "inputs", "mask", "max_rmse", "lights": [entry...], "environments": [entry...] (when any)},
// entry = {"index", "truth", "truth_hash", "error_map"} + stats_to_json(stats).
#pragma once
#include <nlohmann/json.hpp>

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "panorelight/relight/metrics.hpp"

namespace pano {

struct CompareEntry {
  size_t index = 0;  // the light's (or environment's) index in its list
  std::string truth, truth_hash;
  std::string error_map;  // error/<stem>.exr, relative to the relight folder
  CompareStats stats;
};

struct CompareInfo {
  std::string tool;
  nlohmann::ordered_json params = nlohmann::ordered_json::object();  // pano-relight's options
  nlohmann::ordered_json inputs = nlohmann::ordered_json::object();  // input file hashes
  std::string mask;
  std::optional<double> max_rmse;
  std::vector<CompareEntry> lights, environments;
};

nlohmann::ordered_json compare_entry_to_json(const CompareEntry& e);
nlohmann::ordered_json compare_info_to_json(const CompareInfo& c);
CompareInfo compare_info_from_json(const nlohmann::ordered_json& j, const std::string& file);
// Reads DIR/compare.json. Throws Error IO when missing, BadInput when malformed.
CompareInfo read_compare_info(const std::string& dir);

}  // namespace pano
