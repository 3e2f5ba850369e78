// The Y_i basis cube-maps of pano-ycube (ycube.hpp).
#include "panorelight/pack/ycube.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/hash.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/math/cubemap.hpp"
#include "panorelight/math/sh.hpp"
#include "panorelight/pack/pack.hpp"

namespace pano {

namespace {

// All k basis values at every texel: out[(y·s + x)·k + i].
std::vector<double> ycube_values(int k, int s) {
  std::vector<double> v(size_t(s) * 6 * s * k);
  for (int y = 0; y < 6 * s; ++y)
    for (int x = 0; x < s; ++x)
      sh_eval(exr_cube_pixel_direction(s, x, y), k, &v[(size_t(y) * s + x) * k]);
  return v;
}

json ycube_meta(const YcubeOptions& o, const std::string& tool) {
  return json{{"provenance", provenance_json(tool)},
              {"conventions", conventions_json()},
              {"params", {{"k", o.k}, {"size", o.size}, {"format", ycube_format_name(o.format)}}},
              {"layout",
               "OpenEXR envmap cube: s x 6s, faces +X,-X,+Y,-Y,+Z,-Z top to bottom; "
               "texel i at 2i/(s-1)-1 (ImfEnvmap CubeMap::direction)"}};
}

}  // namespace

YcubeFormat parse_ycube_format(const std::string& s, const std::string& file_or_option) {
  if (s == "float") return YcubeFormat::Float;
  if (s == "u8") return YcubeFormat::U8;
  if (file_or_option.starts_with("--"))
    throw_usage("{} {}: expected float or u8", file_or_option, s);
  throw_input(file_or_option, "unknown format '{}' (this reader knows float and u8)", s);
}

std::string ycube_format_name(YcubeFormat f) {
  return f == YcubeFormat::Float ? "float" : "u8";
}

Image make_ycube(int i, int s) {
  if (i < 0 || i >= kMaxCoeffs) throw_usage("SH index {} out of range 0..{}", i, kMaxCoeffs - 1);
  if (s < 1) throw_usage("cube face size must be >= 1");
  std::vector<double> v = ycube_values(i + 1, s);
  Image img(s, 6 * s, {"Y"});
  for (size_t p = 0; p < img.npixels(); ++p) img.data[p] = float(v[p * (i + 1) + i]);
  return img;
}

YcubeInfo write_ycube(const std::string& out_dir, const YcubeOptions& o, const std::string& tool) {
  if (sh_band_for_count(o.k) < 0) throw_usage("-k {}: k must be a square 1..64", o.k);
  if (o.size < 2 || o.size > 4096) throw_usage("--size {}: must be 2..4096", o.size);
  make_dirs(out_dir);
  check_writable_dir(out_dir);
  const int s = o.size, k = o.k;
  std::vector<double> v = ycube_values(k, s);
  const size_t npx = size_t(s) * 6 * s;
  YcubeInfo info;
  info.options = o;
  info.tool = tool;
  for (int i = 0; i < k; ++i) {
    std::string name = fmt::format("Y{:02d}.{}", i, o.format == YcubeFormat::Float ? "exr" : "png");
    std::string path = path_join(out_dir, name);
    YcubeMap m{i, name};
    if (o.format == YcubeFormat::Float) {
      Image img(s, 6 * s, {"Y"});
      for (size_t p = 0; p < npx; ++p) img.data[p] = float(v[p * k + i]);
      img.meta = ycube_meta(o, tool);
      img.meta["sh_index"] = i;
      // An empty DateTime keeps OIIO from stamping the wall-clock time (same inputs, same bytes).
      WriteOptions wo{
          PixelType::Float, "zip", {{"textureformat", "CubeFace Environment"}, {"DateTime", ""}}};
      write_image(path, img, wo);
    } else {
      double lo = 1e300, hi = -1e300;
      for (size_t p = 0; p < npx; ++p) {
        lo = std::min(lo, v[p * k + i]);
        hi = std::max(hi, v[p * k + i]);
      }
      MapCode code{float(hi - lo), float(lo)};
      std::vector<uint16_t> q(npx);
      double maxerr = 0;
      for (size_t p = 0; p < npx; ++p) {
        q[p] = uint16_t(pack_quantise(float(v[p * k + i]), code, 255));
        maxerr =
            std::max(maxerr, std::abs(double(pack_dequantise(q[p], code, 255)) - v[p * k + i]));
      }
      write_png_raw(path, s, 6 * s, 1, 8, q, 9);
      m.scale = code.scale;
      m.bias = code.bias;
      m.max_error = maxerr;
    }
    uint64_t bytes = std::filesystem::file_size(path);
    info.size_on_disk += bytes;
    info.files.push_back({name, bytes, hash_file(path)});
    info.maps.push_back(m);
  }
  write_json_file(path_join(out_dir, "ycube.json"), ycube_info_to_json(info));
  return info;
}

json ycube_info_to_json(const YcubeInfo& y) {
  const YcubeOptions& o = y.options;
  const bool u8 = o.format == YcubeFormat::U8;
  json maps = json::array(), files = json::array();
  for (const YcubeMap& m : y.maps) {
    json e{{"i", m.i}, {"file", m.file}};
    if (u8) {
      // float, as written since the first ycube.json (MapCode holds floats)
      e["scale"] = float(m.scale);
      e["bias"] = float(m.bias);
      e["max_error"] = m.max_error;
    }
    maps.push_back(e);
  }
  for (const YcubeFile& f : y.files)
    files.push_back({{"name", f.name}, {"bytes", f.bytes}, {"hash", f.hash}});
  json j = ycube_meta(o, y.tool);
  j["k"] = o.k;
  j["size"] = o.size;
  j["image_size"] = {o.size, 6 * o.size};
  j["format"] = ycube_format_name(o.format);
  j["envmap"] =
      u8 ? "cube layout (PNG carries no envmap attribute)" : "cube (EXR header attribute envmap)";
  j["texel"] = "Y_i(normalize(CubeMap::direction(face, (a, b)))), sh.hpp conventions";
  if (u8) j["decode"] = "Y = bias + scale * q / 255 (per map; q = round((Y - bias)/scale * 255))";
  j["maps"] = maps;
  j["files"] = files;
  j["size_on_disk"] = y.size_on_disk;
  return j;
}

YcubeInfo read_ycube_info(const std::string& dir) {
  const std::string jf = path_join(dir, "ycube.json");
  const json j = read_json_file(jf);
  if (!j.is_object()) throw_input(jf, "not a JSON object");
  YcubeInfo y;
  y.options.k = require_int(j, "k", jf);
  y.options.size = require_int(j, "size", jf);
  const std::string format = require_string(j, "format", jf);
  y.options.format = parse_ycube_format(format, jf);
  if (y.options.size < 2 || y.options.size > 4096) throw_input(jf, "bad size {}", y.options.size);
  const json& maps = require(j, "maps", jf);
  if (!maps.is_array()) throw_input(jf, "'maps' is not an array");
  for (const json& m : maps) {
    if (!m.is_object()) throw_input(jf, "'maps' must list objects");
    YcubeMap e;
    e.i = int(optional_count(m, "i", jf).value_or(y.maps.size()));
    e.file = require_string(m, "file", jf);
    if (y.options.format == YcubeFormat::U8) {
      e.scale = require_number(m, "scale", jf);
      e.bias = require_number(m, "bias", jf);
    }
    e.max_error = optional_number(m, "max_error", jf).value_or(0);
    y.maps.push_back(e);
  }
  if (const json* files = optional_field(j, "files")) {
    if (!files->is_array()) throw_input(jf, "'files' is not an array");
    for (const json& f : *files) {
      if (!f.is_object()) throw_input(jf, "'files' must list objects");
      y.files.push_back({require_string(f, "name", jf), optional_count(f, "bytes", jf).value_or(0),
                         optional_string(f, "hash", jf).value_or("")});
    }
  }
  y.size_on_disk = optional_count(j, "size_on_disk", jf).value_or(0);
  y.tool = optional_string(optional_object(j, "provenance", jf), "tool", jf).value_or("");
  return y;
}

}  // namespace pano
