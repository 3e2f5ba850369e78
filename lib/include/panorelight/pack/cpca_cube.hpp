// panorelight — a CPCA model's functions as cube-maps (pano-ycube --model): the seed's per-pixel
// Y_i lookup (pack/ycube.hpp) for a data-adaptive basis (DESIGN.md "Bases").
//
// OUT/<dir>/cNNNN.exr, one per cluster c: an OpenEXR cube-map (s x 6s, half, zip, envmap = cube;
// texel ↔ direction as math/cubemap.hpp), channels B0 .. B<t>: the cluster's functions at the
// texel's direction, interpolated between grid lights by GridInterpolator (grid_interp.hpp),
// the rule every relighter uses (bilinear on lat-long grids, planar barycentric on Fibonacci and
// Gauss grids). A pixel's value under a unit white directional light from L is then
//   a'(p) · ( Σ_{j<t} w_j(p) B_j(L) + B_t(L) )   (cpca.hpp), B read from cluster c(p)'s map at L,
// with the model's own a', w and B: a fit's (B_t = 0), or a pack's dequantised ones (its scales
// and biases folded into B', so the cube-maps of a pack go with that pack's coefficients).
// Between texels an engine filters the cube-map; at texels the values are the model's (half
// rounding). cpca_cubes.json (written last): basis, clusters, terms, size, the grid, the model
// folder and the hash of its fit.json or pack.json, every file with bytes and hash, conventions.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "panorelight/fit/cpca.hpp"
#include "panorelight/io/image.hpp"

namespace pano {

// Cluster c's cube-map: s x 6s, channels B0 .. B<t>, float (the caller stores it as half).
Image make_cpca_cube(const CpcaModel& m, uint32_t c, int s);

struct CpcaCubeInfo {
  int size = 0, clusters = 0, terms = 0;
  std::string model_dir, model_sidecar_hash, grid;
  struct File {
    std::string name;
    uint64_t bytes = 0;
    std::string hash;
  };
  std::vector<File> files;
  uint64_t size_on_disk = 0;
};

// Reads the CPCA fit or pack in model_dir and writes its cube-maps and cpca_cubes.json into
// out_dir. Throws Error Usage (size outside 2..1024), BadInput naming the model's sidecar (not
// a cpca model, or as its loader refuses), IO.
CpcaCubeInfo write_cpca_cubes(const std::string& model_dir, const std::string& out_dir, int size,
                              const std::string& tool);

}  // namespace pano
