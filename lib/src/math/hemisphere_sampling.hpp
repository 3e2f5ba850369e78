// panorelight — deterministic hemisphere sampling shared by the bake's global illumination
// (gi.cpp) and environment truths (bake_env.cpp). Internal header.
//   mix64: splitmix64's finaliser (a counter-based hash: same inputs, same numbers, whatever
//   the thread schedule); unit01: its top 53 bits as a double in [0, 1);
//   Frame: an orthonormal frame (t, b, n) around unit n and the cosine-weighted direction of
//   (u, v) ∈ [0, 1)² (r = √u, φ = 2πv, z = √(1 − u)).
#pragma once
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace pano::sampling {

inline uint64_t mix64(uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

inline double unit01(uint64_t h) {
  return double(h >> 11) * (1.0 / 9007199254740992.0);
}

struct Frame {
  glm::vec3 t, b, n;
  explicit Frame(const glm::vec3& nn) : n(nn) {
    const glm::vec3 a = std::fabs(n.x) > 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
    t = glm::normalize(glm::cross(a, n));
    b = glm::cross(n, t);
  }
  glm::vec3 cosine_dir(double u, double v) const {
    const double r = std::sqrt(u), phi = 2.0 * 3.14159265358979323846 * v;
    const float x = float(r * std::cos(phi)), y = float(r * std::sin(phi));
    const float z = float(std::sqrt(std::max(0.0, 1.0 - u)));
    return glm::normalize(t * x + b * y + n * z);
  }
};

}  // namespace pano::sampling
