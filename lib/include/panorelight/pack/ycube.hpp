// panorelight — the Y_i basis cube-maps (pano-ycube): the seed's per-pixel lookup of the SH
// basis, in OpenEXR's cube layout (math/cubemap.hpp).
#pragma once
#include <nlohmann/json.hpp>

#include <string>

#include "panorelight/io/image.hpp"

namespace pano {

// Y_i at every texel of an s x 6s OpenEXR cube-map (one channel "Y"), evaluated in double
// at exr_cube_pixel_direction and stored as float.
Image make_ycube(int i, int s);

enum class YcubeFormat { Float, U8 };
struct YcubeOptions {
  int k = 16;
  int size = 64;
  YcubeFormat format = YcubeFormat::Float;
};
// Writes OUT/ycube: Y00.exr ... Y{k-1}.exr (float32, zip, envmap = cube), or for U8
// Y00.png ... (8-bit, one channel, same layout; q = round((Y − bias)/scale·255), bias =
// min of the map, scale = max − min (scale 0 ⇒ q = 0); decode Y = bias + scale·q/255),
// and ycube.json (k, size, format, layout, per-map scale/bias, files with bytes and
// hashes, conventions, provenance). Throws Error Usage (k, size) / IO.
nlohmann::ordered_json write_ycube(const std::string& out_dir, const YcubeOptions& opt,
                                   const std::string& tool);

}  // namespace pano
