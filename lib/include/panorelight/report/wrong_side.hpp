// panorelight — the wrong side of a shadow: how many of the ground's pixels a relit frame puts
// on the other side of lit/shadowed from the truth, under one directional light (the report's
// day of sun, math/sun_path.hpp).
//
// The ground (ground_pixels): hit pixels whose shading normal faces up (N.y ≥ 0.99, glTF +Y up)
// and whose point lies within 2 cm of the ground's height, the median height of those
// up-facing pixels (bake/points.exr, normals.exr): a court's paving, a plane under a test's
// objects; not roofs, steps or table tops at other heights.
//
// The rule: per ground pixel p, its direct light if lit D(p) = Y(albedo(p) ⊙ colour) ·
// intensity · max(N·L, 0) (bake/albedo.exr; Y the Rec.709 luminance 0.2126 R + 0.7152 G +
// 0.0722 B; a Lambertian ground: π f_r = albedo), and an image's level q(p) = Y(image(p)) / D(p):
// about (indirect / D) where p is shadowed and 1 more where it is lit, whatever the albedo's
// texture. The truth's shadowed and lit levels s < l are the two means of 1-D 2-means (Lloyd,
// from the 1st and 99th percentiles, to convergence) over the truth's q; they are two levels
// when l − s ≥ 0.5 and the threshold is their midpoint τ = (s + l) / 2. When they are not (a
// ground all lit or all in shadow), the one level is the median m: lit when m ≥ 0.5
// (τ = m − 0.5), shadowed otherwise (τ = m + 0.5). A pixel is lit in an image when q > τ, the
// same τ (the truth's) for the truth and the relit frame; the wrong-side fraction is the share
// of ground pixels (D > 0) classed differently. Pixels with D ≤ 0 (the sun at or below the
// ground's plane) are not counted; with none left the fraction is NaN.
#pragma once
#include <glm/vec3.hpp>

#include <cstdint>
#include <vector>

#include "panorelight/io/image.hpp"
#include "panorelight/math/lights.hpp"

namespace pano {

struct GroundPixels {
  std::vector<uint32_t> index;    // pixel index y·W + x
  std::vector<glm::vec3> normal;  // per ground pixel
  std::vector<glm::vec3> albedo;
  double height = 0;  // the ground's height (m)
  int width = 0, height_px = 0;
};

// From a bake's points.exr (P.X P.Y P.Z A), normals.exr (N.X N.Y N.Z) and albedo.exr (R G B),
// all of one size (else Error BadInput naming `where`).
GroundPixels ground_pixels(const Image& points, const Image& normals, const Image& albedo,
                           const std::string& where = "");

struct WrongSide {
  size_t pixels = 0;  // ground pixels counted (D > 0)
  size_t truth_lit = 0, relit_lit = 0, wrong = 0;
  double fraction = 0;                                      // wrong / pixels (NaN when pixels = 0)
  double shadowed_level = 0, lit_level = 0, threshold = 0;  // s, l, τ (q units)
  bool two_levels = false;
};

// The rule above for `relit` against `truth` (both W x H, ≥ 3 channels) under directional `l`.
WrongSide wrong_side(const Image& truth, const Image& relit, const GroundPixels& g, const Light& l);

}  // namespace pano
