// The lat-long ring rule in GLSL (gl/grid_glsl.hpp).
#include "panorelight/gl/grid_glsl.hpp"

namespace pano::gl {

const char* grid_glsl() {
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
void ring_taps(vec3 d, bool hemi, int nphi, int ntheta, out uvec4 idx, out vec4 w) {
  vec2 st = ring_st(d, hemi);
  if (st.x < 0.0) st.x += 1.0;  // φ in [0, 2π)
  float u = st.x * float(nphi) - 0.5;
  float v = clamp(st.y * float(ntheta) - 0.5, 0.0, float(ntheta - 1));
  float fu0 = floor(u), fv0 = floor(v);
  float fu = u - fu0, fv = v - fv0;
  int i0 = int(fu0);
  if (i0 < 0) i0 += nphi;
  if (i0 >= nphi) i0 -= nphi;
  int i1 = (i0 + 1) % nphi;
  int j0 = min(int(fv0), ntheta - 1), j1 = min(j0 + 1, ntheta - 1);
  idx = uvec4(uint(j0 * nphi + i0), uint(j0 * nphi + i1), uint(j1 * nphi + i0),
              uint(j1 * nphi + i1));
  w = vec4((1.0 - fu) * (1.0 - fv), fu * (1.0 - fv), (1.0 - fu) * fv, fu * fv);
}
)";
}

}  // namespace pano::gl
