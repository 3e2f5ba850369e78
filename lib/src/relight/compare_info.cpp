// relight/compare.json as one struct (compare_info.hpp).
#include "panorelight/relight/compare_info.hpp"

#include <cmath>
#include <filesystem>
#include <limits>

#include "panorelight/core/error.hpp"
#include "panorelight/core/metadata.hpp"

namespace fs = std::filesystem;

namespace pano {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// stats_to_json's inverse: null PSNRs are infinite (an identical image), a null relative
// RMSE is NaN (black truth).
CompareStats stats_from_json(const json& j, const std::string& file) {
  CompareStats s;
  s.pixels = optional_count(j, "pixels", file).value_or(0);
  s.rmse = optional_number(j, "rmse", file).value_or(0);
  s.rel_rmse = optional_number(j, "rel_rmse", file).value_or(std::nan(""));
  s.truth_rms = optional_number(j, "truth_rms", file).value_or(0);
  s.psnr = optional_number(j, "psnr_linear", file).value_or(kInf);
  s.peak = optional_number(j, "psnr_linear_peak", file).value_or(0);
  s.srgb_psnr = optional_number(j, "psnr_srgb", file).value_or(kInf);
  s.ssim = optional_number(j, "ssim", file).value_or(0);
  s.min_value = optional_number(j, "min_value", file).value_or(0);
  s.negative_pixels = optional_count(j, "negative_pixels", file).value_or(0);
  s.max_abs_error = optional_number(j, "max_abs_error", file).value_or(0);
  return s;
}

std::vector<CompareEntry> entries(const json& j, const char* key, const std::string& file) {
  std::vector<CompareEntry> r;
  const json* list = optional_field(j, key);
  if (!list) return r;
  if (!list->is_array()) throw_input(file, "'{}' is not an array", key);
  for (const json& e : *list) {
    if (!e.is_object()) throw_input(file, "'{}' must list objects", key);
    CompareEntry c;
    c.index = optional_count(e, "index", file).value_or(r.size());
    c.truth = optional_string(e, "truth", file).value_or("");
    c.truth_hash = optional_string(e, "truth_hash", file).value_or("");
    c.error_map = optional_string(e, "error_map", file).value_or("");
    c.stats = stats_from_json(e, file);
    r.push_back(std::move(c));
  }
  return r;
}

}  // namespace

json compare_entry_to_json(const CompareEntry& e) {
  json j = {{"index", e.index},
            {"truth", e.truth},
            {"truth_hash", e.truth_hash},
            {"error_map", e.error_map}};
  j.update(stats_to_json(e.stats));
  return j;
}

json compare_info_to_json(const CompareInfo& c) {
  json lights = json::array(), envs = json::array();
  for (const CompareEntry& e : c.lights) lights.push_back(compare_entry_to_json(e));
  for (const CompareEntry& e : c.environments) envs.push_back(compare_entry_to_json(e));
  json j = {{"provenance", provenance_json(c.tool)},
            {"conventions", conventions_json()},
            {"metrics", metrics_conventions_json()},
            {"params", c.params},
            {"inputs", c.inputs},
            {"mask", c.mask},
            {"max_rmse", c.max_rmse ? json(*c.max_rmse) : json(nullptr)},
            {"lights", lights}};
  if (!c.environments.empty()) j["environments"] = envs;
  return j;
}

CompareInfo compare_info_from_json(const json& j, const std::string& file) {
  if (!j.is_object()) throw_input(file, "not a JSON object");
  CompareInfo c;
  c.tool = optional_string(optional_object(j, "provenance", file), "tool", file).value_or("");
  c.params = optional_object(j, "params", file);
  c.inputs = optional_object(j, "inputs", file);
  c.mask = optional_string(j, "mask", file).value_or("");
  c.max_rmse = optional_number(j, "max_rmse", file);
  c.lights = entries(j, "lights", file);
  c.environments = entries(j, "environments", file);
  return c;
}

CompareInfo read_compare_info(const std::string& dir) {
  const std::string file = (fs::path(dir) / "compare.json").string();
  return compare_info_from_json(read_json_file(file), file);
}

}  // namespace pano
