// panorelight — the Y_i basis cube-maps (pano-ycube): the seed's per-pixel lookup of the SH
// basis, in OpenEXR's cube layout (math/cubemap.hpp).
#pragma once
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "panorelight/io/image.hpp"

namespace pano {

// Y_i at every texel of an s x 6s OpenEXR cube-map (one channel "Y"), evaluated in double
// at exr_cube_pixel_direction and stored as float.
Image make_ycube(int i, int s);

// The cube-maps' texels: float (OpenEXR) or u8 (PNG, a scale and bias per map). Named "float"
// and "u8" in ycube.json and on the command line (pano-ycube --format).
enum class YcubeFormat { Float, U8 };
// "float" | "u8". Throws Error Usage when `file_or_option` is an option ("--format"), else
// Error BadInput naming the file.
YcubeFormat parse_ycube_format(const std::string& s, const std::string& file_or_option);
std::string ycube_format_name(YcubeFormat f);
struct YcubeOptions {
  int k = 16;
  int size = 64;
  YcubeFormat format = YcubeFormat::Float;
};
// ycube.json: the cube-map set, one struct with its read (read_ycube_info, for the seed's GL
// path) and write (write_ycube). Required on read: k, size, format (float, u8), and per map
// its file (u8: with scale and bias).
struct YcubeMap {
  int i = 0;
  std::string file;                           // Y00.exr or Y00.png
  double scale = 0, bias = 0, max_error = 0;  // u8
};
struct YcubeFile {
  std::string name;
  uint64_t bytes = 0;
  std::string hash;
};
struct YcubeInfo {
  YcubeOptions options;
  std::vector<YcubeMap> maps;
  std::vector<YcubeFile> files;
  uint64_t size_on_disk = 0;
  std::string tool;
};
// Writes OUT/ycube: Y00.exr ... Y{k-1}.exr (float32, zip, envmap = cube), or for U8
// Y00.png ... (8-bit, one channel, same layout; q = round((Y − bias)/scale·255), bias =
// min of the map, scale = max − min (scale 0 ⇒ q = 0); decode Y = bias + scale·q/255),
// and ycube.json (YcubeInfo, with the layout, conventions and provenance). Throws Error
// Usage (k, size) / IO. Returns what it wrote to ycube.json.
YcubeInfo write_ycube(const std::string& out_dir, const YcubeOptions& opt, const std::string& tool);

YcubeInfo read_ycube_info(const std::string& dir);
nlohmann::ordered_json ycube_info_to_json(const YcubeInfo& y);

}  // namespace pano
