// The visibility sources in GLSL (gl/visibility_glsl.hpp).
#include "panorelight/gl/visibility_glsl.hpp"

namespace pano::gl {

const char* grid_visibility_glsl() {
  return R"(
float grid_visibility(ivec2 p, vec3 n, vec3 ng, vec3 L, uvec4 idx, vec4 w) {
  if (!(ng.x * L.x + ng.y * L.y + ng.z * L.z > 0.0)) return 0.0;
  float lit = 0.0, facing = 0.0;
  for (int k = 0; k < 4; ++k) {
    vec3 t = grid_dir(idx[k]);
    bool f = w[k] != 0.0 && n.x * t.x + n.y * t.y + n.z * t.z > 0.0 &&
             ng.x * t.x + ng.y * t.y + ng.z * t.z > 0.0;
    bool on = f && lit_bit(p, idx[k]);
    facing += f ? w[k] : 0.0;
    lit += on ? w[k] : 0.0;
  }
  if (lit == 0.0) return 0.0;
  return lit / facing;
}
)";
}

std::string vis_grid_glsl() {
  return R"(
layout(binding = 1) uniform usampler2DArray uBits;
layout(std430, binding = 0) readonly buffer Dirs { vec4 uDir[]; };
bool lit_bit(ivec2 p, uint l) {
  uvec4 t = texelFetch(uBits, ivec3(p, int(l >> 7u)), 0);
  return ((t[(l >> 5u) & 3u] >> (l & 31u)) & 1u) != 0u;
}
vec3 grid_dir(uint l) { return uDir[l].xyz; }
)" + std::string(grid_visibility_glsl());
}

const char* shadow_cube_glsl() {
  return R"(
const uint kNone = 0xFFFFFFFFu;
const uint kSample = 0x80000000u;
uniform int uR;
uniform float uBoxR;
int face_of(vec3 d) {
  float ax = abs(d.x), ay = abs(d.y), az = abs(d.z);
  int a = ax >= ay && ax >= az ? 0 : (ay >= az ? 1 : 2);
  return 2 * a + (d[a] < 0.0 ? 1 : 0);
}
bool face_uv(vec3 d, int f, out float u, out float v) {
  int a = f / 2;
  precise float m = (f & 1) != 0 ? -d[a] : d[a];
  u = 0.0;
  v = 0.0;
  if (!(m > 1e-6 * (abs(d.x) + abs(d.y) + abs(d.z)))) return false;
  int a1 = a == 0 ? 1 : 0, a2 = a == 2 ? 1 : 2;
  u = d[a1] / m;
  v = d[a2] / m;
  return true;
}
int tx(float w) {
  precise float t = (clamp(w, -1.0, 1.0) + 1.0) * 0.5 * float(uR);
  return clamp(int(floor(t)), 0, uR - 1);
}
uint texel(vec3 d) {
  int f = face_of(d);
  float u, v;
  face_uv(d, f, u, v);
  return uint((f * uR + tx(v)) * uR + tx(u));
}
)";
}

const char* shadow_test_glsl() {
  return R"(
uniform int uW;
uniform vec3 uEye;
layout(std430, binding = 0) readonly buffer Depth { uint depth[]; };
layout(std430, binding = 1) readonly buffer Ids { uint ids[]; };
layout(std430, binding = 2) readonly buffer Px { float px[]; };
layout(std430, binding = 3) readonly buffer Ls { float ls[]; };
vec3 px3(uint p, int o) { uint b = p * uint(PS) + uint(o); return vec3(px[b], px[b + 1u], px[b + 2u]); }
vec3 ls3(uint s, int o) { uint b = s * uint(LS) + uint(o); return vec3(ls[b], ls[b + 1u], ls[b + 2u]); }
bool entry_leaves_lit(uint t, vec3 x, vec3 ng, float dist, float slack) {
  uint q = ids[t];
  if (q == kNone) return true;
  bool is_sample = (q & kSample) != 0u;
  vec3 y = is_sample ? ls3(q & ~kSample, 0) : px3(q, 0);
  float extra = is_sample ? uBoxR : 0.0;
  precise vec3 xy = y - x;
  precise float plane = 0.02 * length(xy) + slack + extra;
  if (abs(dot(ng, xy)) <= plane) return true;
  precise float lim = dist * (1.0 - 1e-3) - slack - extra;
  return uintBitsToFloat(depth[t]) >= lim;
}
bool pixel_lit(uint p, vec3 S) {
  vec3 P = px3(p, 0);
  precise vec3 d = P - S;
  uint t = texel(d);
  uint q = ids[t];
  if (q == kNone) return true;
  if ((q & kSample) == 0u) {
    int W = uW;
    int pxx = int(p % uint(W)), py = int(p / uint(W));
    int qx = int(q % uint(W)), qy = int(q / uint(W));
    int dx = abs(pxx - qx);
    dx = min(dx, W - dx);
    if (dx <= 2 && abs(py - qy) <= 2) return true;
  }
  precise float fp = length(P - uEye) * 6.2831853 / float(uW);
  return entry_leaves_lit(t, P, px3(p, 9), length(d), 2.0 * fp);
}
bool point_lit(vec3 x, vec3 ng, float slack, vec3 S) {
  precise vec3 d = x - S;
  return entry_leaves_lit(texel(d), x, ng, length(d), slack);
}
)";
}

const char* proxy_shadow_glsl() {
  return R"(
// The occluder proxy's shadow maps (gl/visibility_glsl.hpp proxy_shadow_glsl).
uniform mat4 uSunMat;       // world -> the sun map's clip space (orthographic)
uniform float uSunTexel;    // the sun map's texel, metres
uniform float uSunDepth;    // metres per unit of its depth (the fitted depth range)
uniform float uCubeTexel;   // the cube's texel at distance 1 (2 / face size)
uniform float uNormalOffset;  // texels along N_g
uniform float uDepthBias;     // texels along the light's ray
bool sun_lit(sampler2D map, vec3 o, vec3 ng) {
  vec3 q = o + ng * (uNormalOffset * uSunTexel);
  vec4 c = uSunMat * vec4(q, 1.0);
  vec2 uv = c.xy * 0.5 + 0.5;
  if (!(uv.x >= 0.0 && uv.x < 1.0 && uv.y >= 0.0 && uv.y < 1.0)) return true;
  ivec2 sz = textureSize(map, 0);
  ivec2 t = clamp(ivec2(uv * vec2(sz)), ivec2(0), sz - 1);
  float zmap = texelFetch(map, t, 0).r;
  float zref = c.z * 0.5 + 0.5;
  return zref - uDepthBias * uSunTexel / uSunDepth <= zmap;
}
uniform mat4 uSpotMat;     // world -> the spot map's clip space (perspective along the axis)
uniform float uSpotTexel;  // the spot map's centre texel at distance 1
bool spot_lit(sampler2D map, vec3 o, vec3 ng, vec3 S) {
  float tex = uSpotTexel * length(o - S);
  vec3 q = o + ng * (uNormalOffset * tex);
  vec4 c = uSpotMat * vec4(q, 1.0);
  if (!(c.w > 0.0)) return true;
  vec2 uv = c.xy / c.w * 0.5 + 0.5;
  if (!(uv.x >= 0.0 && uv.x < 1.0 && uv.y >= 0.0 && uv.y < 1.0)) return true;
  ivec2 sz = textureSize(map, 0);
  ivec2 t = clamp(ivec2(uv * vec2(sz)), ivec2(0), sz - 1);
  return length(q - S) - uDepthBias * tex <= texelFetch(map, t, 0).r;
}
bool cube_lit(samplerCube map, vec3 o, vec3 ng, vec3 S) {
  float tex = uCubeTexel * length(o - S);
  vec3 d = o + ng * (uNormalOffset * tex) - S;
  float r = length(d);
  return r - uDepthBias * tex <= texture(map, d).r;
}
)";
}

const char* proxy_caster_glsl() {
  return R"(
// The occluder proxy rasterised into a shadow map (gl/visibility_glsl.hpp proxy_caster_glsl).
uniform int uMasked;     // 1: an alpha-masked triangle (vUvA: its UV and vertex alpha)
uniform int uHasMask;    // 1: alpha times uMask at the UV
uniform float uCutoff;
uniform vec3 uCasterFrom;  // the point light (cube maps: the distance written)
bool caster_discards(sampler2D mask, vec3 uva) {
  if (uMasked == 0) return false;
  float a = uva.z;
  if (uHasMask != 0) a *= texture(mask, uva.xy).r;
  return a < uCutoff;
}
)";
}

}  // namespace pano::gl
