// Fuzz target: grid, size, mapping and vec3 spec parsers. Any input: a value or pano::Error.
#include <cstddef>
#include <cstdint>
#include <string>

#include "panorelight/core/error.hpp"
#include "panorelight/core/parse.hpp"
#include "panorelight/math/lightgrid.hpp"
#include "panorelight/math/panorama.hpp"
#include "panorelight/scene/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string s(reinterpret_cast<const char*>(data), size);
  try {
    pano::LightGrid g = pano::make_grid(s);
    if (g.dirs.size() != g.weights.size()) __builtin_trap();
  } catch (const pano::Error&) {
  }
  try {
    int w = 0, h = 0;
    pano::parse_size(s, w, h);
    if (w < 1 || h < 1) __builtin_trap();
  } catch (const pano::Error&) {
  }
  try {
    pano::parse_mapping(s);
  } catch (const pano::Error&) {
  }
  try {
    pano::parse_vec3(s);
  } catch (const pano::Error&) {
  }
  return 0;
}
