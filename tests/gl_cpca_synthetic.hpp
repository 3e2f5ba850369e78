// A synthetic CPCA model (cpca.hpp) for the GL tests: W×H pixels of gl_synthetic.hpp's
// panorama and intersection map, C clusters in diagonal bands, t coefficients in [−1, 1],
// positive colours, an emissive patch, and functions whose grid samples are pseudo-random in
// [0.05, 1] (neighbouring grid lights differ by up to the whole range, so any departure from
// grid_interp.hpp's rule — half-texel offset, seam, pole rows — shows far above the
// tolerances). Also writes it as an OUT/fit folder (cpca.exr, bases.exr, fit.json,
// emissive.exr, points.exr) for pano-pack / pano-relight / pano-glview.
#pragma once
#include <string>

#include "gl_synthetic.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/fit/cpca.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/lightgrid.hpp"

namespace gltest {

struct SyntheticCpca {
  pano::CpcaModel model;
  pano::Image points;
};

inline float unit_hash(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return float(x & 0xffffff) / float(0x1000000);
}

inline SyntheticCpca make_synthetic_cpca(int w, int h, const std::string& grid, int clusters,
                                         int terms) {
  SyntheticCpca s;
  Synthetic base = make_synthetic(w, h, 1);
  s.points = base.points;
  pano::CpcaModel& m = s.model;
  m.width = w;
  m.height = h;
  m.clusters = clusters;
  m.terms = terms;
  m.grid = pano::make_grid(grid);
  m.pano = base.maps.pano;
  m.bake_hash = base.maps.bake_hash;
  m.source = "fit";
  const size_t P = m.npixels(), T = size_t(terms), F = size_t(m.functions()), N = m.grid.size();
  m.cluster.resize(P);
  m.colour.resize(P * 3);
  m.coeffs.resize(P * T);
  m.emissive = base.maps.emissive;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t p = size_t(y) * w + x;
      m.cluster[p] = uint32_t(((x + 2 * y) / 9) % clusters);
      m.colour[p * 3 + 0] = 0.8f;
      m.colour[p * 3 + 1] = 0.5f + 0.3f * float(std::sin(0.1 * x));
      m.colour[p * 3 + 2] = 0.3f + 0.2f * float(std::cos(0.2 * y));
      for (size_t j = 0; j < T; ++j)
        m.coeffs[p * T + j] = 2.0f * unit_hash(uint32_t(p * 7 + j * 131 + 5)) - 1.0f;
    }
  m.basis.resize(size_t(clusters) * N * F);
  for (size_t c = 0; c < size_t(clusters); ++c)
    for (size_t l = 0; l < N; ++l)
      for (size_t j = 0; j < F; ++j)
        m.basis[(c * N + l) * F + j] =
            0.05f + 0.95f * unit_hash(uint32_t((c * 1000 + l) * 17 + j * 3 + 1));
  return s;
}

// OUT/fit as fit_cpca writes it (cpca.hpp "Fit folder").
inline void write_cpca_fit(const SyntheticCpca& s, const std::string& dir) {
  const pano::CpcaModel& m = s.model;
  std::filesystem::create_directories(dir);
  const size_t P = m.npixels(), T = size_t(m.terms), F = size_t(m.functions()), N = m.grid.size();
  pano::Image px(m.width, m.height, pano::cpca_channels(m.terms));
  for (size_t p = 0; p < P; ++p) {
    float* d = &px.data[p * (4 + T)];
    d[0] = float(m.cluster[p]);
    for (int c = 0; c < 3; ++c) d[1 + c] = m.colour[p * 3 + size_t(c)];
    for (size_t j = 0; j < T; ++j) d[4 + j] = m.coeffs[p * T + j];
  }
  px.meta["bake_hash"] = m.bake_hash;
  pano::write_image(dir + "/cpca.exr", px, pano::WriteOptions{pano::PixelType::Float});
  const size_t np = size_t(m.grid.n_phi), nt = size_t(m.grid.n_theta);
  pano::Image b(int(np), int(nt * size_t(m.clusters) * F), {"Y"});
  for (size_t c = 0; c < size_t(m.clusters); ++c)
    for (size_t j = 0; j < F; ++j)
      for (size_t l = 0; l < N; ++l)
        b.data[((c * F + j) * nt + l / np) * np + l % np] = m.basis[(c * N + l) * F + j];
  b.meta["bake_hash"] = m.bake_hash;
  pano::write_image(dir + "/bases.exr", b, pano::WriteOptions{pano::PixelType::Float});
  pano::Image e(m.width, m.height, {"R", "G", "B"});
  e.data = m.emissive;
  pano::write_image(dir + "/emissive.exr", e, pano::WriteOptions{pano::PixelType::Float});
  pano::write_image(dir + "/points.exr", s.points, pano::WriteOptions{pano::PixelType::Float});
  pano::FitInfo fi;  // the identity a reader needs (fit_info.hpp)
  fi.basis = pano::Basis::Cpca;
  fi.clusters = m.clusters;
  fi.terms = m.terms;
  fi.bake_hash = m.bake_hash;
  fi.mapping = m.pano.mapping;
  fi.width = m.width;
  fi.height = m.height;
  fi.grid = pano::FitGridInfo{m.grid.spec(), m.grid.size()};
  fi.grid->n_theta = m.grid.n_theta;
  fi.grid->n_phi = m.grid.n_phi;
  fi.files = {{"pixels", "cpca.exr"},
              {"bases", "bases.exr"},
              {"emissive", "emissive.exr"},
              {"points", "points.exr"}};
  pano::write_fit_info(dir, fi);
}

}  // namespace gltest
