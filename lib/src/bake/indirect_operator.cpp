// The light-independent GI operators applied to a light's B₀ (indirect_operator.hpp).
#include "panorelight/bake/indirect_operator.hpp"

#include <fmt/format.h>
#include <glm/vec3.hpp>

#include <algorithm>
#include <stdexcept>
#include <utility>

#include "panorelight/core/parallel.hpp"

namespace pano {

void CsrOperator::apply_rgb(const std::vector<float>& x, std::vector<float>& y) const {
  const size_t R = rows();
  y.resize(R * 3);  // every row is written
  parallel_blocks(R, 1024, [&](size_t b, size_t e) {
    for (size_t r = b; r < e; ++r) {
      float acc[3] = {0, 0, 0};
      for (uint32_t k = start[r]; k < start[r + 1]; ++k) {
        const float* src = &x[size_t(idx[k]) * 3];
        const float wk = w[k];
        acc[0] += wk * src[0], acc[1] += wk * src[1], acc[2] += wk * src[2];
      }
      y[r * 3] = acc[0], y[r * 3 + 1] = acc[1], y[r * 3 + 2] = acc[2];
    }
  });
}

void IndirectOperator::cache_b0(const std::vector<float>& val, const glm::vec3& col,
                                std::vector<float>& b0) const {
  const size_t C = org.size();
  if (val.size() != ls_org.size()) throw std::invalid_argument("cache_b0: sample values");
  b0.resize(C * 3);
  parallel_blocks(C, 4096, [&](size_t b, size_t e) {
    for (size_t c = b; c < e; ++c) {
      float sum = 0;
      for (uint32_t k = cell_first[c]; k < cell_first[c + 1]; ++k) sum += val[k];
      const float mean = sum / float(std::max<uint32_t>(1, cell_first[c + 1] - cell_first[c]));
      const glm::vec3 v = rho[c] * col * mean;
      b0[c * 3] = v.x, b0[c * 3 + 1] = v.y, b0[c * 3 + 2] = v.z;
    }
  });
}

std::vector<float> IndirectOperator::gather_cache(std::vector<float> b0) const {
  Work w;
  gather_cache(b0, w);
  return std::move(w.gathered);
}

const std::vector<float>& IndirectOperator::gather_cache(std::vector<float>& b0, Work& w) const {
  const size_t C = org.size();
  if (b0.size() != C * 3) throw std::invalid_argument("gather_cache: B0 size");
  // Σ_{n<N} B_n with B_{n+1}(x) = ρ(x) Σ_y T(x, y) B_n(y); b0 holds B_n.
  std::vector<float>& total = w.total;
  total = b0;
  for (int bounce = 1; bounce < bounces; ++bounce) {
    transport.apply_rgb(b0, w.next);
    parallel_blocks(C, 4096, [&](size_t b, size_t e) {
      for (size_t i = b; i < e; ++i)
        for (int c = 0; c < 3; ++c) {
          w.next[i * 3 + size_t(c)] *= rho[i][c];
          total[i * 3 + size_t(c)] += w.next[i * 3 + size_t(c)];
        }
    });
    std::swap(b0, w.next);
  }
  // Final gather at the samples, then the edge-aware à-trous levels.
  gather.apply_rgb(total, w.gathered);
  for (const CsrOperator& L : levels) {
    L.apply_rgb(w.gathered, w.tmp);
    std::swap(w.tmp, w.gathered);
  }
  return w.gathered;
}

void IndirectOperator::add_range(const std::vector<float>& gathered, size_t begin, size_t end,
                                 float* rgb) const {
  for (size_t p = begin; p < end; ++p) {
    float acc[3] = {0, 0, 0};
    for (uint32_t k = interp.start[p]; k < interp.start[p + 1]; ++k) {
      const float* src = &gathered[size_t(interp.idx[k]) * 3];
      const float wk = interp.w[k];
      acc[0] += wk * src[0], acc[1] += wk * src[1], acc[2] += wk * src[2];
    }
    float* o = rgb + 3 * (p - begin);
    for (int c = 0; c < 3; ++c) o[c] += pixel_rho[p][c] * acc[c];
  }
}

namespace {
uint64_t csr_bytes(const CsrOperator& o) {
  return (o.start.size() + o.idx.size()) * sizeof(uint32_t) + o.w.size() * sizeof(float);
}
// "" or what is wrong with operator `name` of `rows` rows over `cols` columns.
std::string check_csr(const CsrOperator& o, size_t rows, size_t cols, const char* name) {
  if (o.start.size() != rows + 1)
    return fmt::format("{}: {} row starts, expected {}", name, o.start.size(), rows + 1);
  if (o.start[0] != 0 || o.start[rows] != o.idx.size() || o.w.size() != o.idx.size())
    return fmt::format("{}: row starts do not span its {} entries", name, o.idx.size());
  for (size_t r = 0; r < rows; ++r)
    if (o.start[r + 1] < o.start[r])
      return fmt::format("{}: row {} ends before it starts", name, r);
  for (size_t k = 0; k < o.idx.size(); ++k)
    if (o.idx[k] >= cols)
      return fmt::format("{}: entry {} indexes column {} of {}", name, k, o.idx[k], cols);
  return "";
}
}  // namespace

uint64_t IndirectOperator::bytes() const {
  uint64_t b = (org.size() + n.size() + ng.size() + rho.size() + ls_org.size() + ls_n.size() +
                ls_ng.size() + pixel_rho.size()) *
                   sizeof(glm::vec3) +
               (cell_first.size() + sample_pixel.size()) * sizeof(uint32_t);
  b += csr_bytes(transport) + csr_bytes(gather) + csr_bytes(interp);
  for (const CsrOperator& L : levels) b += csr_bytes(L);
  return b;
}

std::string IndirectOperator::check() const {
  const size_t C = org.size(), S = sample_pixel.size(), P = size_t(width) * size_t(height);
  if (bounces < 1 || bounces > 16)
    return fmt::format("bounces {} (pano-bake bakes 1 to 16)", bounces);
  if (width <= 0 || height <= 0) return fmt::format("size {}x{}", width, height);
  if (n.size() != C || ng.size() != C || rho.size() != C)
    return "cache arrays of different lengths";
  if (cell_first.size() != C + 1 || cell_first[0] != 0 || cell_first[C] != ls_org.size() ||
      ls_n.size() != ls_org.size() || ls_ng.size() != ls_org.size())
    return "cell light samples do not match the cache";
  for (size_t c = 0; c < C; ++c)
    if (cell_first[c + 1] < cell_first[c]) return fmt::format("cell {}'s samples end early", c);
  for (uint32_t p : sample_pixel)
    if (p != kNone && p >= P) return fmt::format("sample pixel {} outside {} pixels", p, P);
  if (pixel_rho.size() != P) return "pixel albedo does not match the panorama";
  std::string e;
  if (bounces >= 2 && !(e = check_csr(transport, C, C, "transport")).empty()) return e;
  if (!(e = check_csr(gather, S, C, "gather")).empty()) return e;
  for (const CsrOperator& L : levels)
    if (!(e = check_csr(L, S, S, "denoise level")).empty()) return e;
  if (!(e = check_csr(interp, P, S, "interpolation")).empty()) return e;
  return "";
}

}  // namespace pano
