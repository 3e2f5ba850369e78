// panorelight — pack.json, the pack stage's sidecar, as one struct with its read and write.
// Every packer (pack.hpp pack_shmaps, cpca.hpp pack_cpca, vis_pack.hpp pack_vis) fills a
// PackInfo and writes it with pack_info_to_json; every reader (the loaders, the relighters,
// the report, the tools) reads its fields, never pack.json's keys.
//
// One schema for every basis, in this key order (a key of another basis is absent):
//   format            u8, u16, half
//   basis             sh, cpca, vis (absent on read = sh, the seed's packs)
//   k, band           sh: the coefficient count and its band
//   clusters, terms   cpca; vis with an indirect model. functions_per_cluster (cpca) = terms + 1
//   grid              cpca, vis: the fit's light grid (fit_info.hpp FitGridInfo; "spec" required)
//   indirect, indirect_grid   vis: the indirect cpca model's folder and grid (null: none)
//   size              [W, H]
//   mapping, bake_hash
//   layout, scale_bias        sh: rgb/rgba/exr, per-map/global/seed/none
//   encode, decode, packing   the format's formulas in words (derived from basis and format)
//   fit               {dir, fit_json_hash, files: [{name, hash}]}: the fit it was packed from
//   maps              sh: 3k maps (i, c, file, channel, scale, bias, errors; u8/u16 also
//                     error_bound = scale/2Q and clamped)
//   cluster_bits, colour_scale, colour_transfer, colour_clamped, coefficient_images,
//   function_encoding, function_codes   cpca u8/u16: the decode table of load_cpca_pack
//   files, size_on_disk       the model's files {name, bytes, hash} and their total bytes
//   extra_files       carried beside the model, not counted (emissive, points, point-light
//                     maps): {name, bytes, hash}
//   quantisation, relight     sh: the packer's own checks
//   params            sh: the options used
//   provenance, conventions
//
// Older packs are read too: SH "width"/"height" for "size", "extra_files" as bare names,
// "fit" with "<stem>_hash" keys (shmaps_hash, cpca_hash, bases_hash) for "fit.files".
#pragma once
#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "panorelight/fit/fit_info.hpp"
#include "panorelight/math/panorama.hpp"

namespace pano {

// A file of the pack (or carried beside it), by its name in the pack folder.
struct PackFile {
  std::string name;
  uint64_t bytes = 0;
  std::string hash;
  bool operator==(const PackFile&) const = default;
};

// A file of the fit a pack was packed from, by its name in the fit folder.
struct PackSourceFile {
  std::string name, hash;
  bool operator==(const PackSourceFile&) const = default;
};

// The packer's quantisation error in the model's own space (SH coefficients; cpca: none).
struct PackQuantisation {
  double rms_error = 0, max_error = 0;
  uint64_t clamped = 0;
  std::string space;  // what the error is measured in
  bool operator==(const PackQuantisation&) const = default;
};

// The packer's relight check (SH): packed against float maps at `directions` lights.
struct PackRelightCheck {
  int directions = 0;
  double rmse = 0, max_abs_error = 0, peak = 0;
  std::optional<double> psnr_db;  // null when the packed maps relight exactly
  bool operator==(const PackRelightCheck&) const = default;
};

// An SH pack's map s = 3i + c: where it is stored and how it decodes
// (c = bias + scale·q/Q, pack.hpp), with its quantisation error.
struct PackMap {
  int i = 0;
  std::string c;     // "R", "G", "B"
  std::string file;  // cNN.png, pNN.png or shmaps.exr
  int channel = 0;
  double scale = 0, bias = 0, rms_error = 0, max_error = 0;
  uint64_t clamped = 0;  // u8/u16: values clamped to 0..Q
  bool operator==(const PackMap&) const = default;
};

// A cpca u8/u16 pack's decode table (cpca.hpp's pack formulas).
struct PackCpcaCodes {
  int cluster_bits = 8;                // cluster.png: 8 or 16
  double colour_scale = 1;             // colour a' = colour_scale · decode(q/Q)
  std::string colour_transfer;         // "srgb" (u8) or "linear" (u16)
  uint64_t colour_clamped = 0;         // negative colours written as 0
  std::vector<double> function_codes;  // per function f = c·(t+1)+j its peak M_f
  bool operator==(const PackCpcaCodes&) const = default;
};

// A pack's format: u8 and u16 (PNG codes q = 0..Q, Q = pack_format_levels) or half (EXR).
enum class PackFormat { U8, U16, Half };
// "u8" | "u16" | "half". Throws Error Usage when `file_or_option` is an option ("--format"),
// else Error BadInput naming the file.
PackFormat parse_pack_format(const std::string& s, const std::string& file_or_option);
std::string pack_format_name(PackFormat f);
uint32_t pack_format_levels(PackFormat f);  // Q of an integer format: 255 (u8), 65535 (u16)

struct PackInfo {
  PackFormat format = PackFormat::U8;
  Basis basis = Basis::Sh;
  int k = 0;                            // sh
  int clusters = 0, terms = 0;          // cpca; vis with an indirect model
  std::optional<FitGridInfo> grid;      // cpca, vis
  std::string indirect, indirect_grid;  // vis: the indirect model's folder and grid; "": none
  int width = 0, height = 0;
  Mapping mapping = Mapping::Equirect;
  std::string bake_hash;
  std::string layout, scale_bias;           // sh: rgb/rgba/exr, per-map/global/seed/none
  std::string fit_dir, fit_json_hash;       // the fit it was packed from ("" when not recorded)
  std::vector<PackSourceFile> fit_files;    // that fit's model files it read
  std::vector<PackMap> maps;                // sh: 3k maps
  std::optional<PackCpcaCodes> cpca_codes;  // cpca u8/u16
  std::vector<PackFile> files;
  uint64_t size_on_disk = 0;
  std::vector<PackFile> extra_files;  // older packs: names only (bytes 0, hash "")
  std::optional<PackQuantisation> quantisation;
  std::optional<PackRelightCheck> relight;
  nlohmann::ordered_json params = nlohmann::ordered_json::object();  // sh: the options used
  std::string tool;                                                  // provenance

  bool operator==(const PackInfo&) const = default;
  // The light grid's spec ("" when the pack has none: sh).
  std::string grid_spec() const { return grid ? grid->spec : std::string(); }
};

// A pack of the fit in `fit_dir` (its fit.json `fit`) in `format`: the identity every packer
// records (basis, the grid of a cpca or vis fit, size, mapping, bake_hash, the fit's folder and
// fit.json hash, the tool); the packer adds its files and codes.
PackInfo pack_info_of_fit(const std::string& fit_dir, const FitInfo& fit, PackFormat format,
                          const std::string& tool);

// Parses pack.json's content (`file` names it in errors); reads older packs' keys too.
PackInfo pack_info_from_json(const nlohmann::ordered_json& j, const std::string& file);
// Reads DIR/pack.json. Throws Error IO when missing, BadInput when malformed.
PackInfo read_pack_info(const std::string& dir);
// pack.json's content in the schema above, with the conventions of its basis
// (fit_conventions_json) and provenance {tool, version}.
nlohmann::ordered_json pack_info_to_json(const PackInfo& p);
// Writes DIR/pack.json atomically (write it last: it marks the pack complete).
void write_pack_info(const std::string& dir, const PackInfo& p);

}  // namespace pano
