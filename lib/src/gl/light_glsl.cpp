// The light's parameters in GLSL (gl/light_glsl.hpp).
#include "panorelight/gl/light_glsl.hpp"

namespace pano::gl {

const char* light_glsl() {
  return R"(
uniform int uPoint;  // 0 directional, 1 point or spot
uniform vec3 uColor;
uniform float uIntensity;
uniform vec3 uLightPos;
uniform int uFalloff;
uniform float uRange;
uniform int uSpot;
uniform vec3 uSpotAxis;
uniform float uSpotScale;
uniform float uSpotOffset;
uniform int uRect;
uniform vec3 uRectU;
uniform vec3 uRectV;
// Light::scale_toward's rectangle (lights.hpp): L·W, W = ½ Σ θ_k Γ_k over its edges seen from
// P = S − to; 0 where P is not in front of it.
float rect_factor(vec3 to, float d) {
  if (!(dot(cross(uRectU, uRectV), to) < 0.0)) return 0.0;
  vec3 p[4];
  p[0] = to - 0.5 * uRectU - 0.5 * uRectV;
  p[1] = to + 0.5 * uRectU - 0.5 * uRectV;
  p[2] = to + 0.5 * uRectU + 0.5 * uRectV;
  p[3] = to - 0.5 * uRectU + 0.5 * uRectV;
  vec3 w = vec3(0.0);
  for (int k = 0; k < 4; ++k) {
    vec3 c = cross(p[(k + 1) % 4], p[k]);
    float s = length(c);
    if (s > 0.0) w += (atan(s, dot(p[k], p[(k + 1) % 4])) / s) * c;
  }
  return max(0.0, 0.5 * dot(w, to) / d);
}
float falloff(float d, int kind, vec3 L) {
  float s = 1.0;
  if (uRect != 0) s = rect_factor(L * d, d);
  else if (kind == 0) s = 1.0 / (d * d);
  else if (kind == 1) s = 1.0 / d;
  if (uRange > 0.0) {
    float r = d / uRange;
    float w = clamp(1.0 - r * r * r * r, 0.0, 1.0);
    s *= w * w;
  }
  if (uSpot != 0) {
    float a = clamp(-dot(uSpotAxis, L) * uSpotScale + uSpotOffset, 0.0, 1.0);
    s *= a * a;
  }
  return s;
}
bool point_light_at(vec3 P, float min_dist, out vec3 l, out float dist, out float scale) {
  vec3 to = uLightPos - P;
  dist = length(to);
  if (!(dist > min_dist)) return false;
  l = to / dist;
  scale = uIntensity * falloff(dist, uFalloff, l);
  return true;
}
bool faces_light(vec3 n, vec3 ng, vec3 l) { return dot(n, l) > 0.0 && dot(ng, l) > 0.0; }
)";
}

int falloff_code(Falloff f) {
  switch (f) {
    case Falloff::InverseSquare:
      return 0;
    case Falloff::Inverse:
      return 1;
    case Falloff::None:
      return 2;
  }
  return 0;
}

}  // namespace pano::gl
