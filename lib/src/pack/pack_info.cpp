// pack.json as one struct (pack_info.hpp): its reader and its writer.
#include "panorelight/pack/pack_info.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <string_view>
#include <tuple>

#include "panorelight/core/error.hpp"
#include "panorelight/core/hash.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/math/sh.hpp"

namespace fs = std::filesystem;

namespace pano {
namespace {

bool has_counts(const PackInfo& p) {
  return p.basis == Basis::Cpca || (surface_basis(p.basis) && !p.indirect.empty());
}

// ---- reading ---------------------------------------------------------------------------------

void read_size(const json& j, const std::string& file, PackInfo& p) {
  if (optional_field(j, "size")) {
    std::tie(p.width, p.height) = read_size_array(j, "size", file);
  } else {  // SH packs before the one schema
    p.width = require_int(j, "width", file);
    p.height = require_int(j, "height", file);
  }
  if (p.width < 1 || p.height < 1 || p.width > 16384 || p.height > 16384)
    throw_input(file, "bad size {}x{}", p.width, p.height);
}

void read_identity(const json& j, const std::string& file, PackInfo& p) {
  p.basis = parse_basis(optional_string(j, "basis", file).value_or("sh"), file);
  p.format = parse_pack_format(require_string(j, "format", file), file);
  if (surface_basis(p.basis)) {
    p.indirect = optional_string(j, "indirect", file).value_or("");
    p.indirect_grid = optional_string(j, "indirect_grid", file).value_or("");
  }
  if (p.basis == Basis::Sh) {
    p.k = require_int(j, "k", file);
    if (sh_band_for_count(p.k) < 0) throw_input(file, "k = {} is not a square 1..64", p.k);
  } else {
    // A vis pack without an indirect model ("indirect": null) has no cpca counts.
    if (has_counts(p)) {
      p.clusters = require_int(j, "clusters", file);
      p.terms = require_int(j, "terms", file);
      if (p.clusters < 1 || p.clusters > 65535)
        throw_input(file, "clusters = {} out of range 1..65535", p.clusters);
      if (p.terms < 1 || p.terms > 64) throw_input(file, "terms = {} out of range 1..64", p.terms);
    }
    // The traced basis has no grid (its visibility is traced, not sampled).
    if (p.basis != Basis::Traced) {
      p.grid = fit_grid_from_json(require(j, "grid", file), file);
      if (p.grid->spec.empty())
        throw_input(file, "'grid.spec' missing (the {} grid)", basis_name(p.basis));
    }
  }
  read_size(j, file, p);
  try {
    p.mapping = parse_mapping(require_string(j, "mapping", file));
  } catch (const Error& e) {
    if (e.code() != Exit::Usage) throw;
    throw_input(file, "unknown mapping");
  }
  p.bake_hash = require_string(j, "bake_hash", file);
}

void read_maps(const json& j, const std::string& file, PackInfo& p) {
  p.layout = optional_string(j, "layout", file).value_or("rgb");
  p.scale_bias = optional_string(j, "scale_bias", file).value_or("per-map");
  const json& maps = require(j, "maps", file);
  if (!maps.is_array() || int(maps.size()) != 3 * p.k)
    throw_input(file, "'maps' must list {} maps (3k)", 3 * p.k);
  for (const json& e : maps) {
    if (!e.is_object()) throw_input(file, "'maps' must list objects");
    PackMap m;
    m.i = int(optional_count(e, "i", file).value_or(0));
    m.c = optional_string(e, "c", file).value_or("");
    m.file = require_string(e, "file", file);
    m.channel = require_int(e, "channel", file);
    m.scale = require_number(e, "scale", file);
    m.bias = require_number(e, "bias", file);
    m.rms_error = optional_number(e, "rms_error", file).value_or(0);
    m.max_error = optional_number(e, "max_error", file).value_or(0);
    m.clamped = optional_count(e, "clamped", file).value_or(0);
    p.maps.push_back(m);
  }
}

void read_cpca_codes(const json& j, const std::string& file, PackInfo& p) {
  PackCpcaCodes c;
  c.cluster_bits = require_int(j, "cluster_bits", file);
  if (c.cluster_bits != 8 && c.cluster_bits != 16)
    throw_input(file, "cluster_bits must be 8 or 16");
  c.colour_scale = require_number(j, "colour_scale", file);
  c.colour_transfer = require_string(j, "colour_transfer", file);
  c.colour_clamped = optional_count(j, "colour_clamped", file).value_or(0);
  const json& fc = require(j, "function_codes", file);
  if (!fc.is_array()) throw_input(file, "'function_codes' must list peaks M (one per function)");
  for (size_t f = 0; f < fc.size(); ++f) {
    if (!fc[f].is_number() || !std::isfinite(fc[f].get<double>()) || fc[f].get<double>() < 0)
      throw_input(file, "function_codes[{}] is not a finite peak M >= 0", f);
    c.function_codes.push_back(fc[f].get<double>());
  }
  p.cpca_codes = c;
}

// {name, bytes, hash} objects; `names_ok`: bare names too (older packs' extra_files).
std::vector<PackFile> read_file_list(const json& j, const char* key, const std::string& file,
                                     bool names_ok) {
  std::vector<PackFile> r;
  const json* list = optional_field(j, key);
  if (!list) return r;
  if (!list->is_array()) throw_input(file, "'{}' must be an array", key);
  for (const json& f : *list) {
    if (f.is_object())
      r.push_back({require_string(f, "name", file), optional_count(f, "bytes", file).value_or(0),
                   names_ok ? optional_string(f, "hash", file).value_or("")
                            : require_string(f, "hash", file)});
    else if (names_ok && f.is_string())
      r.push_back({f.get<std::string>(), 0, ""});
    else
      throw_input(file, "'{}' must list {{name, bytes, hash}} objects", key);
  }
  return r;
}

void read_files(const json& j, const std::string& file, PackInfo& p) {
  if (!require(j, "files", file).is_array()) throw_input(file, "'files' must be an array");
  p.files = read_file_list(j, "files", file, false);
  const json& total = require(j, "size_on_disk", file);
  if (!total.is_number_integer() || total.get<int64_t>() < 0)
    throw_input(file, "'size_on_disk' is not a byte count");
  p.size_on_disk = total.get<uint64_t>();
  p.extra_files = read_file_list(j, "extra_files", file, true);
}

void read_fit(const json& j, const std::string& file, PackInfo& p) {
  const json& fit = optional_object(j, "fit", file);
  p.fit_dir = optional_string(fit, "dir", file).value_or("");
  p.fit_json_hash = optional_string(fit, "fit_json_hash", file).value_or("");
  if (const json* files = optional_field(fit, "files")) {
    if (!files->is_array()) throw_input(file, "'fit.files' must be an array");
    for (const json& f : *files) {
      if (!f.is_object()) throw_input(file, "'fit.files' must list {{name, hash}} objects");
      p.fit_files.push_back({require_string(f, "name", file), require_string(f, "hash", file)});
    }
    return;
  }
  // Packs before the one schema: "<stem>_hash" per file of the fit.
  for (const char* name : {"shmaps.exr", "cpca.exr", "bases.exr"}) {
    const std::string stem(name, std::string_view(name).find('.'));
    const std::string key = stem + "_hash";
    if (auto h = optional_string(fit, key.c_str(), file)) p.fit_files.push_back({name, *h});
  }
}

void read_checks(const json& j, const std::string& file, PackInfo& p) {
  if (optional_field(j, "quantisation")) {
    const json& q = optional_object(j, "quantisation", file);
    p.quantisation = PackQuantisation{optional_number(q, "rms_error", file).value_or(0),
                                      optional_number(q, "max_error", file).value_or(0),
                                      optional_count(q, "clamped", file).value_or(0),
                                      optional_string(q, "space", file).value_or("")};
  }
  if (optional_field(j, "relight")) {
    const json& r = optional_object(j, "relight", file);
    PackRelightCheck c;
    c.directions = int(optional_count(r, "directions", file).value_or(0));
    c.rmse = optional_number(r, "rmse", file).value_or(0);
    c.max_abs_error = optional_number(r, "max_abs_error", file).value_or(0);
    c.peak = optional_number(r, "peak", file).value_or(0);
    c.psnr_db = optional_number(r, "psnr_db", file);
    p.relight = c;
  }
}

// ---- writing ---------------------------------------------------------------------------------

// The format's encoding, decoding and file packing, in words: "encode", "decode", "packing".
void describe_format(const PackInfo& p, json& j) {
  const bool half = p.format == PackFormat::Half;
  const uint32_t Q = pack_format_levels(p.format);
  if (p.basis == Basis::Sh) {
    const std::string q = std::to_string(Q);
    j["encode"] =
        half ? std::string("h = half(c) (round to nearest even)")
             : "q = clamp(round((c - bias) / scale * " + q + "), 0, " + q + ") (scale 0: q = 0)";
    j["decode"] = half ? std::string("c = h") : "c = bias + scale * q / " + q;
    j["packing"] = half ? "one EXR shmaps.exr, channels c00.R c00.G c00.B ... (half, zip)"
                   : p.layout == "rgb"
                       ? "cNN.png per coefficient i = NN, R G B = colour channels"
                       : "scalar map s = 3i + c in pNN.png, NN = s / 4, channel s % 4 (RGBA; "
                         "unassociated, A is data)";
  } else if (p.basis == Basis::Cpca && half) {
    j["decode"] = "values as stored (half); a' = a, coefficients w, functions B";
  }
}

json maps_json(const PackInfo& p) {
  const bool integer = p.format != PackFormat::Half;
  const uint32_t Q = pack_format_levels(p.format);
  json maps = json::array();
  for (const PackMap& m : p.maps) {
    json e{{"i", m.i},
           {"c", m.c},
           {"file", m.file},
           {"channel", m.channel},
           {"scale", m.scale},
           {"bias", m.bias},
           {"rms_error", m.rms_error},
           {"max_error", m.max_error}};
    if (integer) {
      e["error_bound"] = m.scale / (2.0 * Q);
      e["clamped"] = m.clamped;
    }
    maps.push_back(e);
  }
  return maps;
}

void cpca_codes_json(const PackInfo& p, json& j) {
  const PackCpcaCodes& c = *p.cpca_codes;
  const bool srgb = c.colour_transfer == "srgb";
  j["cluster_bits"] = c.cluster_bits;
  j["colour_scale"] = c.colour_scale;
  j["colour_transfer"] = c.colour_transfer;
  j["colour_clamped"] = c.colour_clamped;
  j["coefficient_images"] = (p.terms + 3) / 4;
  j["function_encoding"] = "signed-sqrt";
  j["function_codes"] = c.function_codes;
  j["decode"] = fmt::format(
      "a' = colour_scale * {}(q/Q); coefficient j = q/Q from wNN.png channel j%4 (NN = j/4); "
      "function f = c*(t+1)+j: y = (q - h)/h, h = 2^(bits-1) - 1, B'_f = sign(y) y^2 M_f "
      "(function_codes[f] = M_f); relit = a' (sum_{{j<t}} coeff_j B'_j(L) + B'_t(L)); Q = {}",
      srgb ? "srgb_to_linear" : "", pack_format_levels(p.format));
}

json file_list_json(const std::vector<PackFile>& files) {
  json r = json::array();
  for (const PackFile& f : files)
    r.push_back({{"name", f.name}, {"bytes", f.bytes}, {"hash", f.hash}});
  return r;
}

json relight_json(const PackRelightCheck& r) {
  return {{"directions", r.directions},
          {"direction_set",
           fmt::format("fibonacci:{} rotated 0.5 rad about normalize(1,2,3)", r.directions)},
          {"relit", "I = sum_i C_i Y_i(L) per RGB channel, emissive excluded"},
          {"rmse", r.rmse},
          {"max_abs_error", r.max_abs_error},
          {"peak", r.peak},
          {"psnr_db", r.psnr_db ? json(*r.psnr_db) : json(nullptr)},
          {"psnr_peak", "max float relit value over all pixels, channels, directions"}};
}

}  // namespace

PackFormat parse_pack_format(const std::string& s, const std::string& file_or_option) {
  if (s == "u8") return PackFormat::U8;
  if (s == "u16") return PackFormat::U16;
  if (s == "half") return PackFormat::Half;
  if (file_or_option.starts_with("--"))
    throw_usage("{} '{}': must be u8, u16 or half", file_or_option, s);
  throw_input(file_or_option, "unknown format '{}' (u8, u16, half)", s);
}

std::string pack_format_name(PackFormat f) {
  return f == PackFormat::U8 ? "u8" : f == PackFormat::U16 ? "u16" : "half";
}

uint32_t pack_format_levels(PackFormat f) {
  return f == PackFormat::U16 ? 65535u : 255u;
}

PackInfo pack_info_from_json(const json& j, const std::string& file) {
  if (!j.is_object()) throw_input(file, "not a JSON object");
  PackInfo p;
  read_identity(j, file, p);
  if (p.basis == Basis::Sh) read_maps(j, file, p);
  if (p.basis == Basis::Cpca && p.format != PackFormat::Half) read_cpca_codes(j, file, p);
  read_files(j, file, p);
  read_fit(j, file, p);
  read_checks(j, file, p);
  p.params = optional_object(j, "params", file);
  p.tool = optional_string(optional_object(j, "provenance", file), "tool", file).value_or("");
  return p;
}

PackInfo read_pack_info(const std::string& dir) {
  const std::string file = (fs::path(dir) / "pack.json").string();
  return pack_info_from_json(read_json_file(file), file);
}

PackInfo pack_info_of_fit(const std::string& fit_dir, const FitInfo& fit, PackFormat format,
                          const std::string& tool) {
  PackInfo p;
  p.format = format;
  p.basis = fit.basis;
  p.k = fit.k;
  if (fit.basis != Basis::Sh) p.grid = fit.grid;
  p.width = fit.width;
  p.height = fit.height;
  p.mapping = fit.mapping;
  p.bake_hash = fit.bake_hash;
  p.fit_dir = fit_dir;
  p.fit_json_hash = hash_file((fs::path(fit_dir) / "fit.json").string());
  p.tool = tool;
  return p;
}

json pack_info_to_json(const PackInfo& p) {
  json j;
  j["format"] = pack_format_name(p.format);
  j["basis"] = basis_name(p.basis);
  if (p.basis == Basis::Sh) {
    j["k"] = p.k;
    j["band"] = sh_band_for_count(p.k);
  }
  if (has_counts(p)) {
    j["clusters"] = p.clusters;
    j["terms"] = p.terms;
  }
  if (p.basis == Basis::Cpca) j["functions_per_cluster"] = p.terms + 1;
  if (p.grid) j["grid"] = fit_grid_json(*p.grid, p.basis);
  if (surface_basis(p.basis)) {
    j["indirect"] = p.indirect.empty() ? json(nullptr) : json(p.indirect);
    j["indirect_grid"] = p.indirect_grid.empty() ? json(nullptr) : json(p.indirect_grid);
  }
  j["size"] = {p.width, p.height};
  j["mapping"] = mapping_name(p.mapping);
  j["bake_hash"] = p.bake_hash;
  if (p.basis == Basis::Sh) {
    j["layout"] = p.layout;
    j["scale_bias"] = p.scale_bias;
  }
  describe_format(p, j);
  json fit_files = json::array();
  for (const PackSourceFile& f : p.fit_files)
    fit_files.push_back({{"name", f.name}, {"hash", f.hash}});
  j["fit"] = {{"dir", p.fit_dir}, {"fit_json_hash", p.fit_json_hash}, {"files", fit_files}};
  if (p.basis == Basis::Sh) j["maps"] = maps_json(p);
  if (p.cpca_codes) cpca_codes_json(p, j);
  j["files"] = file_list_json(p.files);
  j["size_on_disk"] = p.size_on_disk;
  j["extra_files"] = file_list_json(p.extra_files);
  if (p.quantisation)
    j["quantisation"] = {{"rms_error", p.quantisation->rms_error},
                         {"max_error", p.quantisation->max_error},
                         {"clamped", p.quantisation->clamped},
                         {"space", p.quantisation->space}};
  if (p.relight) j["relight"] = relight_json(*p.relight);
  if (!p.params.empty()) j["params"] = p.params;
  j["provenance"] = provenance_json(p.tool);
  j["conventions"] = fit_conventions_json(p.basis);
  return j;
}

void write_pack_info(const std::string& dir, const PackInfo& p) {
  write_json_file((fs::path(dir) / "pack.json").string(), pack_info_to_json(p));
}

}  // namespace pano
