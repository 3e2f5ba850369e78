// The light-independent GI operators applied to a light's B₀ (indirect_operator.hpp).
#include "panorelight/bake/indirect_operator.hpp"

#include <fmt/format.h>
#include <glm/vec3.hpp>

#include <immintrin.h>

#include <algorithm>
#include <stdexcept>
#include <utility>

#include "panorelight/core/parallel.hpp"

namespace pano {

namespace {

// Σ_k w[k] · x[3·idx[k] .. 3·idx[k] + 2] for k in [k0, k1) (x an RgbVector: each entry one
// 4-lane load, its fourth lane the next entry's, unused), entry k into accumulator k − k0 mod 4,
// summed
// (a0 + a1) + (a2 + a3) at the end — a fixed order, so the same bytes at any thread count, and
// four independent FMA chains instead of one (a single chain's latency bounded the products).
inline __m128 row_rgb(const uint32_t* idx, const float* w, uint32_t k0, uint32_t k1,
                      const float* x) {
  auto load = [x](uint32_t i) { return _mm_loadu_ps(x + size_t(i) * kRgbStride); };
  __m128 a[4] = {_mm_setzero_ps(), _mm_setzero_ps(), _mm_setzero_ps(), _mm_setzero_ps()};
  uint32_t k = k0;
  for (; k + 4 <= k1; k += 4)
    for (int j = 0; j < 4; ++j)
      a[j] = _mm_fmadd_ps(_mm_set1_ps(w[k + uint32_t(j)]), load(idx[k + uint32_t(j)]), a[j]);
  for (int j = 0; k < k1; ++k, ++j) a[j] = _mm_fmadd_ps(_mm_set1_ps(w[k]), load(idx[k]), a[j]);
  return _mm_add_ps(_mm_add_ps(a[0], a[1]), _mm_add_ps(a[2], a[3]));
}
// The first 3 lanes of v into y[0..2] (not y[3]: the next entry's, perhaps another task's).
inline void store_rgb(float* y, __m128 v) {
  _mm_storel_pi(reinterpret_cast<__m64*>(y), v);
  _mm_store_ss(y + 2, _mm_movehl_ps(v, v));
}

}  // namespace

void CsrOperator::apply_rgb(const RgbVector& x, RgbVector& y) const {
  const size_t R = rows();
  y.resize(rgb_size(R));  // every row is written
  parallel_blocks(R, 256, [&](size_t b, size_t e) {
    for (size_t r = b; r < e; ++r)
      store_rgb(&y[r * kRgbStride],
                row_rgb(idx.data(), w.data(), start[r], start[r + 1], x.data()));
  });
}

void IndirectOperator::plan() {
  const size_t C = org.size();
  planned = false;
  if (bounces >= 2 && transport.rows() != C) return;  // not a valid operator: no plan
  // need: the cells B_n is read at, from the last bounce back to B₀.
  std::vector<uint8_t> gcols(C, 0);
  for (uint32_t c : gather.idx) gcols[c] = 1;
  std::vector<uint8_t> need = gcols;
  auto list = [](const std::vector<uint8_t>& v) {
    std::vector<uint32_t> r;
    for (size_t i = 0; i < v.size(); ++i)
      if (v[i]) r.push_back(uint32_t(i));
    return r;
  };
  bounce_rows.assign(size_t(std::max(0, bounces - 1)), {});
  for (int bounce = bounces - 1; bounce >= 1; --bounce) {
    bounce_rows[size_t(bounce - 1)] = list(need);
    std::vector<uint8_t> prev = gcols;
    for (uint32_t r : bounce_rows[size_t(bounce - 1)])
      for (uint32_t k = transport.start[r]; k < transport.start[r + 1]; ++k)
        prev[transport.idx[k]] = 1;
    need = std::move(prev);
  }
  b0_samples.clear();
  for (size_t c = 0; c < C; ++c)
    if (need[c])
      for (uint32_t j = cell_first[c]; j < cell_first[c + 1]; ++j) b0_samples.push_back(j);
  planned = true;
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

RgbVector IndirectOperator::gather_cache(const std::vector<float>& b0) const {
  Work w;
  gather_cache(b0, w);
  return std::move(w.gathered);
}

const RgbVector& IndirectOperator::gather_cache(const std::vector<float>& b0, Work& w) const {
  const size_t C = org.size();
  if (b0.size() != C * 3) throw std::invalid_argument("gather_cache: B0 size");
  // Σ_{n<N} B_n with B_{n+1}(x) = ρ(x) Σ_y T(x, y) B_n(y); w.cur holds B_n.
  RgbVector& cur = w.cur;
  cur.assign(b0.begin(), b0.end());
  cur.push_back(0.0f);  // rgb_size(C)
  RgbVector& total = w.total;
  total = cur;
  for (int bounce = 1; bounce < bounces; ++bounce) {
    // The rows B_n is read at (plan), or all of them: B_{n+1} = ρ · (T B_n) there, added to
    // the total in the same pass (the other rows of w.next are never read).
    const std::vector<uint32_t>* rows = planned ? &bounce_rows[size_t(bounce - 1)] : nullptr;
    if (w.next.size() < rgb_size(C)) w.next.resize(rgb_size(C));
    const CsrOperator& T = transport;
    parallel_blocks(rows ? rows->size() : C, 1024, [&](size_t b, size_t e) {
      for (size_t j = b; j < e; ++j) {
        const size_t i = rows ? (*rows)[j] : j;
        alignas(16) float v[4];
        _mm_store_ps(v, row_rgb(T.idx.data(), T.w.data(), T.start[i], T.start[i + 1], cur.data()));
        for (size_t c = 0; c < 3; ++c) {
          const float next = v[c] * rho[i][int(c)];
          w.next[i * kRgbStride + c] = next;
          total[i * kRgbStride + c] += next;
        }
      }
    });
    std::swap(cur, w.next);
  }
  // Final gather at the samples, then the edge-aware à-trous levels.
  gather.apply_rgb(total, w.gathered);
  for (const CsrOperator& L : levels) {
    L.apply_rgb(w.gathered, w.tmp);
    std::swap(w.tmp, w.gathered);
  }
  return w.gathered;
}

void IndirectOperator::add_range(const RgbVector& gathered, size_t begin, size_t end, float* rgb,
                                 int lanes) const {
  const size_t L = size_t(std::max(0, lanes));
  for (size_t p = begin; p < end; ++p) {
    alignas(16) float acc[4];
    _mm_store_ps(acc, row_rgb(interp.idx.data(), interp.w.data(), interp.start[p],
                              interp.start[p + 1], gathered.data()));
    const size_t i = p - begin;
    for (size_t c = 0; c < 3; ++c)
      rgb[L ? (i / L * 3 + c) * L + i % L : 3 * i + c] += pixel_rho[p][int(c)] * acc[c];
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
