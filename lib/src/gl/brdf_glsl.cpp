// The bake's BRDF in GLSL (gl/brdf_glsl.hpp).
#include "panorelight/gl/brdf_glsl.hpp"

namespace pano::gl {

const char* brdf_glsl() {
  return R"(
const float kPi = 3.14159265358979323846;
// shading.hpp brdf_cos: π f_r(L, V) (N·L) of the pixel's glTF BRDF.
vec3 brdf_cos_of(vec3 base, vec3 f0, float specular, float metallic, float a2, vec3 n, vec3 v,
                 vec3 l) {
  float nl = dot(n, l);
  if (!(nl > 0.0)) return vec3(0.0);
  vec3 diffuse = base;
  if (specular == 0.0 && metallic == 0.0) return diffuse * nl;
  vec3 h = l + v;
  float hl = length(h);
  float spec = 0.0, vh = 0.0;
  if (hl > 0.0) {
    h /= hl;
    float nh = dot(n, h);
    vh = abs(dot(v, h));
    if (nh > 0.0) {
      float dd = nh * nh * (a2 - 1.0) + 1.0;
      float d = a2 / (kPi * dd * dd);
      float nv = abs(dot(n, v));
      float gL = nl + sqrt(a2 + (1.0 - a2) * nl * nl);
      float gV = nv + sqrt(a2 + (1.0 - a2) * nv * nv);
      spec = d / (gL * gV);
    }
  }
  float s = 1.0 - vh;
  float s5 = (s * s) * (s * s) * s;
  vec3 fr = f0 + (vec3(1.0) - f0) * s5;
  float frmax = max(fr.x, max(fr.y, fr.z));
  vec3 dielectric = (1.0 - specular * frmax) * (diffuse / kPi) + specular * fr * spec;
  vec3 metal = spec * (base + (vec3(1.0) - base) * s5);
  vec3 f = dielectric + (metal - dielectric) * metallic;
  return kPi * f * nl;
}
)";
}

}  // namespace pano::gl
