// panorelight — visibility sources of direct light, written once over the lane type
// (math/lanes.hpp). A relighter's direct light is brdf_cos (shade/brdf.hpp) · light (light_at.hpp)
// · V, with V from one of:
//   - sampled on a light grid (the vis basis, direct_vis.hpp): grid_visibility below, the bits of
//     the grid lights around L interpolated with the grid's tap weights;
//   - a shadow map drawn at relight time from the panorama's own surface (the near-field model:
//     lib/src/relight/shadow_test.hpp, 0 or 1 per receiver);
//   - rays traced against the scene (the bake's references: Embree occlusion packets, 0 or 1).
// A source answers per lane; the shading code is the same for each.
#pragma once
#include "panorelight/math/lanes.hpp"

namespace pano {

// One grid tap of the interpolated visibility: the grid light's direction t, its weight w and
// whether the pixel's bit for it is set (the light reached the pixel in the bake).
template <class T>
struct GridTap {
  Vec3<T> t;
  T w;
  Mask<T> bit;
};

// V(p, L) from the grid taps of L: the facing taps' weighted mean of the bits. Taps the surface
// faces away from (N·t ≤ 0 or N_g·t ≤ 0) were never lit in the bake whatever the occluders: they
// say nothing of the visibility, and near the horizon they would darken an unshadowed pixel.
// Branch-free: a tap left out adds 0, which leaves the sums' bits as skipping it would. 0 where
// no facing tap is lit. (The caller tests the pixel's own facing, N_g·L > 0.)
template <class T>
PANO_KERNEL T grid_visibility(const Vec3<T>& n, const Vec3<T>& ng, const GridTap<T> (&tap)[4]) {
  const T zero(0.0f);
  T lit = zero, facing = zero;
  for (const GridTap<T>& k : tap) {
    const Mask<T> f = (k.w != zero) & (dot(n, k.t) > zero) & (dot(ng, k.t) > zero);
    facing = facing + keep(f, k.w);
    lit = lit + keep(f & k.bit, k.w);
  }
  return keep(lit != zero, lit / facing);
}

}  // namespace pano
