// panorelight — the light-independent operators of the bake's global illumination (gi.hpp states
// the method): all a light needs to get its N diffuse bounces at every pixel from its direct
// value at the surface cache, without the scene. IndirectLight builds it in pano-bake; the
// point-light model (pointlight.hpp) stores it so that the relighter adds the indirect light of
// point lights the bake never saw.
//
//   B₀(x) = ρ(x) · colour · mean over the cell's light samples of the light's value on white
//   B_{n+1}(x) = ρ(x) Σ_y T(x, y) B_n(y)                     (n + 1 < bounces)
//   gathered(s) = A · Σ_y G(s, y) Σ_{n<N} B_n(y)             (A: the à-trous levels, in order)
//   indirect(p) = ρ_d(p) · Σ_s W(p, s) gathered(s)
//
// Every sum runs in CSR row order over fixed blocks: the same bytes at any thread count.
#pragma once
#include <tbb/cache_aligned_allocator.h>
#include <glm/vec3.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace pano {

// The operators' RGB vectors: 3 floats per entry and one spare float at the end (rgb_size), so
// that every entry is one 4-lane load with no bounds test; cache-line aligned.
constexpr size_t kRgbStride = 3;
using RgbVector = std::vector<float, tbb::cache_aligned_allocator<float>>;
constexpr size_t rgb_size(size_t entries) {
  return entries * kRgbStride + 1;
}

// One sparse operator, compressed rows: row r's entries are [start[r], start[r + 1]).
struct CsrOperator {
  std::vector<uint32_t> start, idx;
  std::vector<float> w;
  size_t rows() const { return start.empty() ? 0 : start.size() - 1; }
  // y_r = Σ_k w_k · x[idx_k] for RgbVectors; y is resized to kRgbStride·rows.
  void apply_rgb(const RgbVector& x, RgbVector& y) const;
};

struct IndirectOperator {
  static constexpr uint32_t kNone = UINT32_MAX;
  int bounces = 0;
  int width = 0, height = 0;  // the panorama the pixels index
  double cell = 1;            // cache cell size (metres)
  // Cache points: representative shadow-ray origin, shading and geometric normal, ρ(x).
  std::vector<glm::vec3> org, n, ng, rho;
  // The surface samples that carry each cell's direct light: cell c's are
  // [cell_first[c], cell_first[c + 1]).
  std::vector<glm::vec3> ls_org, ls_n, ls_ng;
  std::vector<uint32_t> cell_first;
  CsrOperator transport;               // T: cache transport (bounces ≥ 2), weights without ρ(x)
  CsrOperator gather;                  // G: final gather: sample → cache point
  std::vector<CsrOperator> levels;     // à-trous levels over the samples
  CsrOperator interp;                  // W: pixel → sample interpolation
  std::vector<uint32_t> sample_pixel;  // sample → pixel (kNone where the pixel misses)
  std::vector<glm::vec3> pixel_rho;    // ρ_d(p)

  // What reaches the samples (plan(); derived, not stored): the light samples of the cells
  // whose B₀ is read (ascending), and per bounce n = 1..N−1 the rows of T that B_n is read at
  // — the final gather's columns and what the next bounce reads. The other cells' values never
  // reach a sample: gather_cache computes the listed rows only, and a light's B₀ is needed at
  // b0_samples only (on the attic, 2 bounces: 56% of the light samples, 83% of T's entries).
  std::vector<uint32_t> b0_samples;
  std::vector<std::vector<uint32_t>> bounce_rows;
  bool planned = false;
  void plan();

  size_t cache_size() const { return org.size(); }
  // gather_cache's work arrays: kept by a caller that relights many lights, so that each light
  // does not fault in fresh megabytes (the point-light relighter's frames).
  struct Work {
    RgbVector cur, total, next, tmp, gathered;
  };
  // B₀(x) = ρ(x) · col · mean over cell x's light samples of val (one value per sample,
  // ls_org order) into b0 (3 floats per cache point; a fixed order: same bytes always).
  void cache_b0(const std::vector<float>& val, const glm::vec3& col, std::vector<float>& b0) const;
  // B₀ (3 floats per cache point) → gathered (an RgbVector over the samples).
  RgbVector gather_cache(const std::vector<float>& b0) const;
  // The same into w.gathered.
  const RgbVector& gather_cache(const std::vector<float>& b0, Work& w) const;
  // Adds ρ_d(p)·Σ_s W(p, s)·gathered(s) to rgb for pixels [begin, end) (rgb[0] = pixel begin):
  // interleaved, rgb[3i + c] for pixel begin + i; or with lanes L > 0 in blocks of L pixels by
  // channel, rgb[(i / L · 3 + c) · L + i mod L] (RelightAccum's layout; begin a multiple of L).
  void add_range(const RgbVector& gathered, size_t begin, size_t end, float* rgb,
                 int lanes = 0) const;
  // Bytes of every array.
  uint64_t bytes() const;
  // Checks every size and index against the others; returns "" or what is wrong.
  std::string check() const;
};

}  // namespace pano
