// Ring coordinates in GLSL (gl/grid_glsl.hpp).
#include "panorelight/gl/grid_glsl.hpp"

namespace pano::gl {

const char* ring_st_glsl() {
  return R"(
vec2 ring_st(vec3 d, bool hemi) {
  const float pi = 3.14159265358979;
  float phi = (d.x == 0.0 && d.y == 0.0) ? 0.0 : atan(d.y, d.x);
  float t;
  if (hemi) {
    if (d.z < 0.0) {
      t = 1.0;
    } else {
      float omz = dot(d.xy, d.xy) / (1.0 + d.z);
      t = 2.0 * atan(sqrt(omz), sqrt(d.z)) / pi;
    }
  } else {
    t = atan(length(d.xy), d.z) / pi;
  }
  return vec2(phi / (2.0 * pi), t);
}
)";
}

}  // namespace pano::gl
