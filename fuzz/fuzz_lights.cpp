// Fuzz target: light-list JSON parser (lights.hpp). Any input must give lights or pano::Error.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "panorelight/core/error.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/math/lights.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  try {
    auto lights = pano::parse_lights(pano::parse_json(text, "fuzz.json"), "fuzz.json");
    for (const auto& l : lights)
      if (!std::isfinite(l.direction.x + l.direction.y + l.direction.z + l.intensity))
        __builtin_trap();  // the parser must refuse non-finite values
  } catch (const pano::Error&) {
  }
  return 0;
}
