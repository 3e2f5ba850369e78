// panorelight — the compact bright sources of an environment (a sky's sun disc, a studio lamp in
// an HDR), split off as directional lights, so that a relighter that traces its shadows (the
// traced basis) gives them the sun's hard shadow instead of splatting them onto a grid.
//
// A texel is a peak when its luminance (Rec.709: 0.2126 R + 0.7152 G + 0.0722 B) is above
// kEnvPeakRatio times the environment's mean luminance (Σ L ΔΩ / 4π). Peak texels are grouped
// greedily in row-major order: a texel joins the first group whose energy-weighted mean
// direction is within kEnvPeakRadius of it, else starts a group (at most kEnvPeakGroups; the
// texels past them stay in the rest). A group is a directional light toward its energy-weighted
// mean direction (normalised), white, with colour · intensity = Σ E ΔΩ / π per channel (a white
// Lambertian surface facing it gets the group's irradiance / π, the light convention); the rest
// is the environment with the peak texels set to 0. Σ over groups + rest = the environment.
#pragma once
#include <vector>

#include "panorelight/math/envmap.hpp"
#include "panorelight/math/lights.hpp"

namespace pano {

inline constexpr double kEnvPeakRatio = 100.0;
inline constexpr double kEnvPeakRadius = 0.05;  // radians (~2.9°; the sun disc is 0.53°)
inline constexpr int kEnvPeakGroups = 8;

struct EnvPeaks {
  std::vector<Light> lights;  // directional
  EnvImage rest;
  size_t texels = 0;  // peak texels moved into `lights`
};

EnvPeaks split_env_peaks(const EnvImage& env);

}  // namespace pano
