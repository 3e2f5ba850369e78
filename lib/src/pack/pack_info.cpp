// pack.json as one struct (pack_info.hpp): its reader.
#include "panorelight/pack/pack_info.hpp"

#include <filesystem>

#include "panorelight/core/error.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/fit/fit_info.hpp"
#include "panorelight/math/sh.hpp"

namespace fs = std::filesystem;

namespace pano {
namespace {

void read_identity(const json& j, const std::string& file, PackInfo& p) {
  p.basis = optional_string(j, "basis", file).value_or("sh");
  if (p.basis != "sh" && p.basis != "cpca" && p.basis != "vis")
    throw_input(file, "unknown basis '{}' (this reader knows sh, cpca and vis)", p.basis);
  p.format = require_string(j, "format", file);
  if (p.format != "u8" && p.format != "u16" && p.format != "half")
    throw_input(file, "unknown format '{}' (u8, u16, half)", p.format);
  if (p.basis == "cpca" || p.basis == "vis") {
    // A vis pack without an indirect model ("indirect": null) has no cpca counts.
    if (p.basis == "cpca" || !j.value("indirect", json()).is_null()) {
      p.clusters = require_int(j, "clusters", file);
      p.terms = require_int(j, "terms", file);
      if (p.clusters < 1 || p.clusters > 65535)
        throw_input(file, "clusters = {} out of range 1..65535", p.clusters);
      if (p.terms < 1 || p.terms > 64) throw_input(file, "terms = {} out of range 1..64", p.terms);
    }
    p.grid = require_string(require(j, "grid", file), "spec", file);
    std::tie(p.width, p.height) = read_size_array(j, "size", file);
  } else {
    p.k = require_int(j, "k", file);
    if (sh_band_for_count(p.k) < 0) throw_input(file, "k = {} is not a square 1..64", p.k);
    p.width = require_int(j, "width", file);
    p.height = require_int(j, "height", file);
    if (p.width < 1 || p.height < 1 || p.width > 16384 || p.height > 16384)
      throw_input(file, "bad size {}x{}", p.width, p.height);
  }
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
    p.maps.push_back(m);
  }
}

void read_files(const json& j, const std::string& file, PackInfo& p) {
  const json& files = require(j, "files", file);
  if (!files.is_array()) throw_input(file, "'files' must be an array");
  for (const json& f : files) {
    if (!f.is_object()) throw_input(file, "'files' must list {{name, bytes, hash}} objects");
    p.files.push_back({require_string(f, "name", file),
                       optional_count(f, "bytes", file).value_or(0),
                       require_string(f, "hash", file)});
  }
  const json& total = require(j, "size_on_disk", file);
  if (!total.is_number_integer() || total.get<int64_t>() < 0)
    throw_input(file, "'size_on_disk' is not a byte count");
  p.size_on_disk = total.get<uint64_t>();
  if (const json* extra = optional_field(j, "extra_files")) {
    // SH packs list {name, bytes, hash} objects, cpca packs the names.
    if (!extra->is_array()) throw_input(file, "'extra_files' must be an array");
    for (const json& n : *extra) {
      if (n.is_object())
        p.extra_files.push_back(require_string(n, "name", file));
      else if (n.is_string())
        p.extra_files.push_back(n.get<std::string>());
      else
        throw_input(file, "'extra_files' must list file names");
    }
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
  p.colour_scale = optional_number(j, "colour_scale", file);
}

}  // namespace

PackInfo pack_info_from_json(const json& j, const std::string& file) {
  if (!j.is_object()) throw_input(file, "not a JSON object");
  PackInfo p;
  read_identity(j, file, p);
  if (p.basis == "sh") read_maps(j, file, p);
  read_files(j, file, p);
  const json& fit = optional_object(j, "fit", file);
  p.fit_dir = optional_string(fit, "dir", file).value_or("");
  p.fit_json_hash = optional_string(fit, "fit_json_hash", file).value_or("");
  read_checks(j, file, p);
  p.tool = optional_string(optional_object(j, "provenance", file), "tool", file).value_or("");
  return p;
}

PackInfo read_pack_info(const std::string& dir) {
  const std::string file = (fs::path(dir) / "pack.json").string();
  return pack_info_from_json(read_json_file(file), file);
}

}  // namespace pano
