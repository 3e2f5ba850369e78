// bake/heldout/heldout.json as one struct (heldout_info.hpp).
#include "panorelight/bake/heldout_info.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>

#include "panorelight/core/error.hpp"
#include "panorelight/core/metadata.hpp"

namespace fs = std::filesystem;

namespace pano {
namespace {

std::string resolve(const std::string& p, const fs::path& bake) {
  return fs::path(p).is_absolute() ? p : (bake / p).string();
}

std::vector<HeldoutEnvEntry> read_environments(const json& hj, const std::string& file,
                                               const fs::path& bake) {
  std::vector<HeldoutEnvEntry> out;
  const json* envs = optional_field(hj, "environments");
  if (!envs) return out;
  if (!envs->is_array()) throw_input(file, "'environments' is not an array");
  for (size_t i = 0; i < envs->size(); ++i) {
    const json& e = (*envs)[i];
    if (!e.is_object()) throw_input(file, "environments[{}] is not an object", i);
    HeldoutEnvEntry h;
    h.entry = e;
    h.env_file = resolve(require_string(e, "env", file), bake);
    h.truth_file = resolve(require_string(e, "file", file), bake);
    h.intensity = optional_number(e, "env_intensity", file).value_or(1.0);
    if (!std::isfinite(h.intensity) || h.intensity < 0)
      throw_input(file, "environments[{}]: env_intensity must be finite and ≥ 0", i);
    const json& light = optional_object(e, "light", file);
    h.name = optional_string(light, "name", file).value_or(fmt::format("env-{}", i));
    out.push_back(std::move(h));
  }
  return out;
}

}  // namespace

HeldoutInfo read_heldout_info(const std::string& heldout_dir) {
  const std::string file = (fs::path(heldout_dir) / "heldout.json").string();
  const json hj = read_json_file(file);
  if (!hj.is_object()) throw_input(file, "not a JSON object");
  HeldoutInfo h;
  h.tool = optional_string(optional_object(hj, "provenance", file), "tool", file).value_or("");
  h.bake_hash = optional_string(hj, "bake_hash", file).value_or("");
  h.lights_hash = optional_string(hj, "lights_hash", file).value_or("");
  if (const json* lf = optional_field(hj, "lights_file")) h.lights_file = *lf;
  // A bake may hold only environments ("lights": []).
  const json* lights = optional_field(hj, "lights");
  const bool none = lights && lights->is_array() && lights->empty();
  if (!none) {
    h.lights = parse_lights(hj, file);
    h.light_entries = hj["lights"];
  }
  if (const json* files = optional_field(hj, "files")) {
    if (!files->is_array()) throw_input(file, "'files' is not an array");
    for (const json& f : *files) {
      if (!f.is_string()) throw_input(file, "'files' must list file names");
      h.files.push_back(f.get<std::string>());
    }
  }
  h.environments = read_environments(hj, file, fs::path(heldout_dir).parent_path());
  return h;
}

json heldout_info_to_json(const HeldoutInfo& h) {
  json hj;
  hj["provenance"] = provenance_json(h.tool);
  hj["bake_hash"] = h.bake_hash;
  hj["lights_file"] = h.lights_file;
  hj["lights_hash"] = h.lights_hash;
  hj["lights"] = h.light_entries;
  hj["files"] = h.files;
  hj["pixel_type"] = "float";
  if (!h.environments.empty()) {
    json envs = json::array();
    for (const HeldoutEnvEntry& e : h.environments) envs.push_back(e.entry);
    hj["environments"] = envs;
  }
  return hj;
}

}  // namespace pano
