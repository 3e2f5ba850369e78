// panorelight — bake/heldout/heldout.json: the held-out lights and environment truths a bake
// rendered (ground truth for pano-relight --compare, the floor and the report), as one struct
// with its read and write. pano-bake writes it (bake.cpp); pano-relight, the floor and the
// report read it here, so the three read it the same way.
//
// On disk: {"provenance", "bake_hash", "lights_file", "lights_hash", "lights": [light list
// entries (lights.hpp), with "name" where the list or scene named it], "files": [NNNN.exr],
// "pixel_type", "environments": [{"env", "file", "env_intensity", "light", ...}] when any}.
// "lights" may be empty (a bake of environments only). Environment paths are relative to the
// bake folder (heldout/..) unless absolute.
#pragma once
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "panorelight/math/lights.hpp"

namespace pano {

struct HeldoutEnvEntry {
  std::string env_file, truth_file;  // resolved against the bake folder
  double intensity = 1;              // "env_intensity", finite and >= 0
  std::string name;                  // "light.name", or "env-<i>"
  nlohmann::ordered_json entry;      // the entry as written
};

struct HeldoutInfo {
  std::string tool, bake_hash, lights_hash;
  nlohmann::ordered_json lights_file;  // the list(s) the lights came from
  std::vector<Light> lights;
  nlohmann::ordered_json light_entries = nlohmann::ordered_json::array();  // with their names
  std::vector<std::string> files;                                          // per light
  std::vector<HeldoutEnvEntry> environments;
};

// Reads DIR/heldout.json (DIR: a bake's heldout/ folder). Throws Error IO when missing,
// BadInput when malformed (a bad light list entry, an environment without env or file, a
// negative or non-finite env_intensity).
HeldoutInfo read_heldout_info(const std::string& heldout_dir);
nlohmann::ordered_json heldout_info_to_json(const HeldoutInfo& h);

}  // namespace pano
