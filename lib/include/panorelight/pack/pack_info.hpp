// panorelight — pack.json, the pack stage's sidecar: the struct every reader outside the pack
// loaders uses (the relighters, the report, the tools), so none of them reads pack.json's keys.
//
// Read: "format" (u8, u16, half), "basis" (absent = sh), SH "k", "width", "height", or cpca
// "clusters", "terms", "size", "grid.spec"; "mapping", "bake_hash", "files" [{name, bytes, hash}]
// and "size_on_disk" (every byte of the model) are required; "fit" {dir, fit_json_hash},
// "extra_files" (carried beside the model, not counted: emissive, points, point-light maps),
// "quantisation" and "relight" (the packer's own checks) and "colour_scale" (cpca u8/u16) are
// read when present.
//
// SH packs: "layout", "scale_bias" and "maps" (per map: file, channel, scale, bias). Written
// by the packers (pack.hpp pack_shmaps, cpca.hpp pack_cpca), each of which returns the
// PackInfo of what it wrote; cpca's decode tables ("function_codes", "cluster_bits",
// "colour_transfer") are read only by its loader beside the packer (load_cpca_pack).
#pragma once
#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "panorelight/math/panorama.hpp"

namespace pano {

struct PackFile {
  std::string name;
  uint64_t bytes = 0;
  std::string hash;
};

// The packer's quantisation error in the model's own space (SH coefficients; cpca: none).
struct PackQuantisation {
  double rms_error = 0, max_error = 0;
  uint64_t clamped = 0;
  std::string space;  // what the error is measured in
};

// The packer's relight check (SH): packed against float maps at `directions` lights.
struct PackRelightCheck {
  int directions = 0;
  double rmse = 0, max_abs_error = 0, peak = 0;
  std::optional<double> psnr_db;  // null when the packed maps relight exactly
};

// An SH pack's map s = 3i + c: where it is stored and how it decodes
// (c = bias + scale·q/Q, pack.hpp), with its quantisation error.
struct PackMap {
  int i = 0;
  std::string c;     // "R", "G", "B"
  std::string file;  // cNN.png, pNN.png or shmaps.exr
  int channel = 0;
  double scale = 0, bias = 0, rms_error = 0, max_error = 0;
};

struct PackInfo {
  std::string format;  // "u8", "u16", "half"
  std::string basis = "sh";
  int k = 0;                    // sh
  int clusters = 0, terms = 0;  // cpca
  std::string grid;             // cpca: the light grid's spec ("grid.spec")
  int width = 0, height = 0;
  Mapping mapping = Mapping::Equirect;
  std::string bake_hash;
  std::string layout, scale_bias;      // sh: rgb/rgba/exr, per-map/global/seed/none
  std::vector<PackMap> maps;           // sh: 3k maps
  std::string fit_dir, fit_json_hash;  // the fit it was packed from ("" when not recorded)
  std::vector<PackFile> files;
  uint64_t size_on_disk = 0;
  std::vector<std::string> extra_files;
  std::optional<PackQuantisation> quantisation;
  std::optional<PackRelightCheck> relight;
  std::optional<double> colour_scale;
  std::string tool;  // provenance
};

PackInfo pack_info_from_json(const nlohmann::ordered_json& j, const std::string& file);
// Reads DIR/pack.json. Throws Error IO when missing, BadInput when malformed.
PackInfo read_pack_info(const std::string& dir);

}  // namespace pano
