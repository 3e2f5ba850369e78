// CPCA models on disk (cpca.hpp): the fit folder's reader, the pack (quantisation, files,
// pack.json) and the pack's reader.
#include <Imath/half.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/hash.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/fit/cpca.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/pack/pack.hpp"
#include "panorelight/relight/pointlight.hpp"

namespace fs = std::filesystem;

namespace pano {
namespace {

// Shared by the fit and pack readers: size, mapping, grid, counts from fit.json/pack.json.
void read_header(const json& j, const std::string& file, CpcaModel& m) {
  if (!j.contains("basis") || !j["basis"].is_string() || j["basis"].get<std::string>() != "cpca")
    throw_input(file, "not a cpca model ('basis' is not \"cpca\")");
  m.clusters = require_int(j, "clusters", file);
  m.terms = require_int(j, "terms", file);
  if (m.clusters < 1 || m.clusters > 65535)
    throw_input(file, "clusters = {} out of range 1..65535", m.clusters);
  if (m.terms < 1 || m.terms > 64) throw_input(file, "terms = {} out of range 1..64", m.terms);
  m.bake_hash = require_string(j, "bake_hash", file);
  try {
    m.pano.mapping = parse_mapping(require_string(j, "mapping", file));
    m.grid = make_grid(require_string(require(j, "grid", file), "spec", file));
  } catch (const Error& e) {
    throw_input(file, "{}", e.what());
  }
  if (m.grid.kind != GridKind::LatLong && m.grid.kind != GridKind::HemiLatLong)
    throw_input(file, "cpca grid '{}' is not a lat-long grid", m.grid.spec());
  const json& sz = require(j, "size", file);
  if (!sz.is_array() || sz.size() != 2 || !sz[0].is_number_integer() ||
      !sz[1].is_number_integer() || sz[0].get<int>() <= 0 || sz[1].get<int>() <= 0)
    throw_input(file, "'size' is not [W, H]");
  m.pano.width = m.width = sz[0].get<int>();
  m.pano.height = m.height = sz[1].get<int>();
  m.meta = j;
}

void check_bake_stamp(const Image& img, const CpcaModel& m, const std::string& file) {
  if (!img.meta.contains("bake_hash")) return;
  const json& h = img.meta["bake_hash"];
  const std::string s = h.is_string() ? h.get<std::string>() : h.dump();
  if (s != m.bake_hash)
    throw_input(file, "from bake {}, but the model is for bake {}", s, m.bake_hash);
}

int channel(const Image& img, const std::string& name, const std::string& file) {
  int i = img.channel_index(name);
  if (i < 0) throw_input(file, "channel {} missing", name);
  return i;
}

// cpca.exr (float or half): cluster, a.R a.G a.B, w00 .. into m.
void read_pixels(const std::string& path, CpcaModel& m) {
  Image img = read_image(path);
  if (img.width != m.width || img.height != m.height)
    throw_input(path, "size {}x{}, the model is {}x{}", img.width, img.height, m.width, m.height);
  if (img.nch() != 4 + m.terms)
    throw_input(path, "{} channels, expected {} (cluster, a.R a.G a.B, w00 .. w{:02d})", img.nch(),
                4 + m.terms, m.terms - 1);
  check_bake_stamp(img, m, path);
  std::vector<int> src;
  for (const std::string& c : cpca_channels(m.terms)) src.push_back(channel(img, c, path));
  const size_t P = m.npixels(), t = size_t(m.terms);
  m.cluster.resize(P);
  m.colour.resize(P * 3);
  m.coeffs.resize(P * t);
  for (size_t p = 0; p < P; ++p) {
    const float* d = &img.data[p * size_t(img.nch())];
    const float c = d[src[0]];
    if (!(c >= 0 && c < float(m.clusters) && c == std::floor(c)))
      throw_input(path, "cluster id {} at pixel ({}, {}) out of range 0..{}", c, p % m.width,
                  p / m.width, m.clusters - 1);
    m.cluster[p] = uint32_t(c);
    for (int k = 0; k < 3; ++k) m.colour[p * 3 + size_t(k)] = d[src[size_t(1 + k)]];
    for (size_t j = 0; j < t; ++j) m.coeffs[p * t + j] = d[src[4 + j]];
  }
}

// Functions image (n_φ × n_θ·C·(t+1), values already decoded) into m.basis [c][l][j].
void set_basis(const std::vector<float>& img, CpcaModel& m) {
  const size_t N = m.grid.size(), np = size_t(m.grid.n_phi), nt = size_t(m.grid.n_theta);
  const size_t F = size_t(m.functions());
  m.basis.assign(size_t(m.clusters) * N * F, 0.0f);
  for (size_t c = 0; c < size_t(m.clusters); ++c)
    for (size_t j = 0; j < F; ++j)
      for (size_t l = 0; l < N; ++l) {
        const size_t row = (c * F + j) * nt + l / np;
        m.basis[(c * N + l) * F + j] = img[row * np + l % np];
      }
}

void check_basis_image(const Image& img, const CpcaModel& m, const std::string& path) {
  const int rows = m.grid.n_theta * m.clusters * m.functions();
  if (img.width != m.grid.n_phi || img.height != rows || img.nch() != 1)
    throw_input(path,
                "{}x{} with {} channels, expected {}x{} with one (Y) for {} clusters x {} "
                "functions on {}",
                img.width, img.height, img.nch(), m.grid.n_phi, rows, m.clusters, m.functions(),
                m.grid.spec());
  check_bake_stamp(img, m, path);
  for (float v : img.data)
    if (!std::isfinite(v)) throw_input(path, "non-finite basis value");
}

// Functions in integer packs: signed square-root companding per function, M = max |B'|:
//   y = sign(B')·√(|B'|/M),  q = round(y·h) + h,  h = 2^(bits−1) − 1  (q in [0, 2h], 0 → h);
//   decode B' = sign(y)·y²·M, y = (q − h)/h.
// A function's range is set by its peak (a sun patch), and linear 8 bits left every other
// direction an error of range/510: per-cluster blotches on the attic (28.42 dB against 28.61
// dB at half). Companding keeps small values to (1/h)²·M and costs the peak ≈ 2/h relative.
uint16_t function_encode(float v, float M, int bits) {
  const double h = double((1u << (bits - 1)) - 1);
  if (!(M > 0)) return uint16_t(h);
  const double y = std::copysign(std::sqrt(std::min(1.0, std::abs(double(v)) / M)), double(v));
  return uint16_t(std::lround(y * h) + long(h));
}

float function_decode(uint16_t q, float M, int bits) {
  const double h = double((1u << (bits - 1)) - 1), y = (double(q) - h) / h;
  return float(std::copysign(y * y, y) * M);
}

uint32_t levels_of(const std::string& format) {
  return format == "u16" ? 65535u : 255u;
}

}  // namespace

CpcaModel load_cpca_fit(const std::string& dir) {
  const std::string fj = path_join(dir, "fit.json");
  CpcaModel m;
  read_header(read_json_file(fj), fj, m);
  m.source = "fit";
  read_pixels(path_join(dir, "cpca.exr"), m);
  const std::string bp = path_join(dir, "bases.exr");
  Image b = read_image(bp);
  check_basis_image(b, m, bp);
  set_basis(b.data, m);
  m.emissive = read_emissive(path_join(dir, "emissive.exr"), m.width, m.height);
  return m;
}

// ---- pack ------------------------------------------------------------------------------------

json pack_cpca(const std::string& fit_dir, const std::string& out_dir, const std::string& format,
               int png_level, const std::string& tool) {
  if (format != "u8" && format != "u16" && format != "half")
    throw_usage("--format must be u8, u16 or half (got '{}')", format);
  CpcaModel m = load_cpca_fit(fit_dir);
  const size_t P = m.npixels(), t = size_t(m.terms), F = size_t(m.functions()),
               C = size_t(m.clusters), N = m.grid.size();
  const int W = m.width, H = m.height, np = m.grid.n_phi, nt = m.grid.n_theta;
  if (format == "half" && m.clusters > 2048)
    throw_usage("--format half holds cluster ids up to 2048 exactly ({} clusters)", m.clusters);
  make_dirs(out_dir);
  check_writable_dir(out_dir);
  json files = json::array();
  uint64_t total = 0;
  auto record = [&](const std::string& name) {
    const std::string path = path_join(out_dir, name);
    uint64_t bytes = fs::file_size(path);
    total += bytes;
    files.push_back({{"name", name}, {"bytes", bytes}, {"hash", hash_file(path)}});
  };
  json meta = {{"bake_hash", m.bake_hash},
               {"basis", "cpca"},
               {"format", format},
               {"clusters", m.clusters},
               {"terms", m.terms},
               {"provenance", provenance_json(tool)},
               {"conventions", m.meta.contains("conventions") ? m.meta["conventions"] : json()}};
  json j;
  j["format"] = format;
  j["basis"] = "cpca";
  j["provenance"] = provenance_json(tool);
  j["clusters"] = m.clusters;
  j["terms"] = m.terms;
  j["functions_per_cluster"] = F;
  j["grid"] = m.meta["grid"];
  j["size"] = {W, H};
  j["mapping"] = mapping_name(m.pano.mapping);
  j["bake_hash"] = m.bake_hash;
  j["fit"] = {{"dir", fit_dir},
              {"fit_json_hash", hash_file(path_join(fit_dir, "fit.json"))},
              {"cpca_hash", hash_file(path_join(fit_dir, "cpca.exr"))},
              {"bases_hash", hash_file(path_join(fit_dir, "bases.exr"))}};

  if (format == "half") {
    // The fit's values as IEEE half (no scale/bias).
    Image px(W, H, cpca_channels(m.terms));
    for (size_t p = 0; p < P; ++p) {
      float* d = &px.data[p * (4 + t)];
      d[0] = float(m.cluster[p]);
      for (int c = 0; c < 3; ++c) d[1 + c] = m.colour[p * 3 + size_t(c)];
      for (size_t k = 0; k < t; ++k) d[4 + k] = m.coeffs[p * t + k];
    }
    Image b(np, nt * m.clusters * int(F), {"Y"});
    for (size_t c = 0; c < C; ++c)
      for (size_t k = 0; k < F; ++k)
        for (size_t l = 0; l < N; ++l)
          b.data[((c * F + k) * size_t(nt) + l / size_t(np)) * size_t(np) + l % size_t(np)] =
              m.basis[(c * N + l) * F + k];
    for (Image* img : {&px, &b}) {
      for (float v : img->data)
        if (std::abs(v) > 65504.0f)
          throw_input(path_join(fit_dir, "cpca.exr"), "value {} beyond half's range", v);
      img->meta = meta;
    }
    const WriteOptions wo{PixelType::Half, "zip", {{"DateTime", ""}}};
    write_image(path_join(out_dir, "cpca.exr"), px, wo);
    record("cpca.exr");
    write_image(path_join(out_dir, "bases.exr"), b, wo);
    record("bases.exr");
    j["decode"] = "values as stored (half); a' = a, coefficients w, functions B";
  } else {
    const uint32_t Q = levels_of(format);
    const int bits = format == "u16" ? 16 : 8;
    // Unit coefficients and their per cluster, per term range.
    std::vector<float> norm(P, 0.0f), u(P * t, 0.0f);
    std::vector<float> lo(C * t, 1e30f), hi(C * t, -1e30f);
    for (size_t p = 0; p < P; ++p) {
      double n2 = 0;
      for (size_t k = 0; k < t; ++k) n2 += double(m.coeffs[p * t + k]) * m.coeffs[p * t + k];
      norm[p] = float(std::sqrt(n2));
      for (size_t k = 0; k < t; ++k) {
        float v = norm[p] > 0 ? m.coeffs[p * t + k] / norm[p] : 0.0f;
        u[p * t + k] = v;
        const size_t ck = size_t(m.cluster[p]) * t + k;
        lo[ck] = std::min(lo[ck], v);
        hi[ck] = std::max(hi[ck], v);
      }
    }
    std::vector<MapCode> coef_code(C * t);
    for (size_t ck = 0; ck < C * t; ++ck)
      if (lo[ck] <= hi[ck])
        coef_code[ck] = {hi[ck] - lo[ck], lo[ck]};
      else
        coef_code[ck] = {0.0f, 0.0f};  // an empty cluster
    // Coefficient images wNN.png, RGBA, terms 4·NN .. 4·NN+3.
    const size_t nimg = (t + 3) / 4;
    std::vector<float> qval(P * t);  // q/Q as a relighter reads it
    for (size_t i = 0; i < nimg; ++i) {
      std::vector<uint16_t> buf(P * 4, 0);
      for (size_t p = 0; p < P; ++p)
        for (size_t ch = 0; ch < 4 && 4 * i + ch < t; ++ch) {
          const size_t k = 4 * i + ch;
          const MapCode& code = coef_code[size_t(m.cluster[p]) * t + k];
          uint32_t q = pack_quantise(u[p * t + k], code, Q);
          buf[p * 4 + ch] = uint16_t(q);
          qval[p * t + k] = float(q) / float(Q);
        }
      const std::string name = fmt::format("w{:02d}.png", i);
      write_png_raw(path_join(out_dir, name), W, H, 4, bits, buf, png_level);
      record(name);
    }
    // Cluster ids.
    {
      const int cbits = m.clusters <= 256 ? 8 : 16;
      std::vector<uint16_t> buf(P);
      for (size_t p = 0; p < P; ++p) buf[p] = uint16_t(m.cluster[p]);
      write_png_raw(path_join(out_dir, "cluster.png"), W, H, 1, cbits, buf, png_level);
      record("cluster.png");
      j["cluster_bits"] = cbits;
    }
    // Colour a' = a·n: u8 sRGB-encoded, u16 linear, over one global scale.
    float cmax = 0;
    for (size_t p = 0; p < P; ++p)
      for (int c = 0; c < 3; ++c) cmax = std::max(cmax, m.colour[p * 3 + size_t(c)] * norm[p]);
    const float cscale = cmax > 0 ? cmax : 1.0f;
    const bool srgb = format == "u8";
    size_t clamped = 0;
    {
      std::vector<uint16_t> buf(P * 3);
      for (size_t p = 0; p < P; ++p)
        for (int c = 0; c < 3; ++c) {
          float v = m.colour[p * 3 + size_t(c)] * norm[p] / cscale;
          if (v < 0) ++clamped, v = 0;
          v = std::min(v, 1.0f);
          if (srgb) v = linear_to_srgb(v);
          buf[p * 3 + size_t(c)] = uint16_t(std::lround(double(v) * Q));
        }
      write_png_raw(path_join(out_dir, "colour.png"), W, H, 3, bits, buf, png_level);
      record("colour.png");
    }
    // Functions with the coefficient codes folded in, then quantised per function.
    std::vector<float> folded(C * F * N, 0.0f);  // [c][j][l]
    for (size_t c = 0; c < C; ++c)
      for (size_t l = 0; l < N; ++l) {
        const float* b = &m.basis[(c * N + l) * F];
        float off = b[t];
        for (size_t k = 0; k < t; ++k) {
          const MapCode& code = coef_code[c * t + k];
          folded[(c * F + k) * N + l] = code.scale * b[k];
          off += code.bias * b[k];
        }
        folded[(c * F + t) * N + l] = off;
      }
    json fcodes = json::array();
    std::vector<uint16_t> buf(C * F * N);
    for (size_t f = 0; f < C * F; ++f) {
      float M = 0;
      for (size_t l = 0; l < N; ++l) M = std::max(M, std::abs(folded[f * N + l]));
      fcodes.push_back(M);
      for (size_t l = 0; l < N; ++l) {
        const size_t c = f / F, k = f % F;
        const size_t row = (c * F + k) * size_t(nt) + l / size_t(np);
        buf[row * size_t(np) + l % size_t(np)] = function_encode(folded[f * N + l], M, bits);
      }
    }
    write_png_raw(path_join(out_dir, "bases.png"), np, nt * m.clusters * int(F), 1, bits, buf,
                  png_level);
    record("bases.png");
    j["colour_scale"] = cscale;
    j["colour_transfer"] = srgb ? "srgb" : "linear";
    j["colour_clamped"] = clamped;
    j["coefficient_images"] = nimg;
    j["function_encoding"] = "signed-sqrt";
    j["function_codes"] = fcodes;
    j["decode"] = fmt::format(
        "a' = colour_scale * {}(q/Q); coefficient j = q/Q from wNN.png channel j%4 (NN = j/4); "
        "function f = c*(t+1)+j: y = (q - h)/h, h = 2^(bits-1) - 1, B'_f = sign(y) y^2 M_f "
        "(function_codes[f] = M_f); relit = a' (sum_{{j<t}} coeff_j B'_j(L) + B'_t(L)); Q = {}",
        srgb ? "srgb_to_linear" : "", Q);
  }
  for (const char* name : {"emissive.exr", "points.exr"})
    copy_file_atomic(path_join(fit_dir, name), path_join(out_dir, name), "a pack carries it");
  j["files"] = files;
  j["size_on_disk"] = total;
  j["extra_files"] = {"emissive.exr", "points.exr"};
  if (carry_pointlight(fit_dir, out_dir)) j["extra_files"].push_back(kPointLightFile);
  j["conventions"] = meta["conventions"];
  write_json_file(path_join(out_dir, "pack.json"), j);  // last: the pack is complete
  return j;
}

CpcaModel load_cpca_pack(const std::string& dir) {
  const std::string pj = path_join(dir, "pack.json");
  const json j = read_json_file(pj);
  CpcaModel m;
  read_header(j, pj, m);
  const std::string format = require_string(j, "format", pj);
  m.source = "pack:" + format;
  const json& files = require(j, "files", pj);
  if (!files.is_array()) throw_input(pj, "'files' must be an array");
  for (const auto& f : files) {
    const std::string path = path_join(dir, require_string(f, "name", pj));
    if (!fs::exists(path)) throw_input(pj, "lists {}, which is missing", path);
    if (hash_file(path) != require_string(f, "hash", pj))
      throw_input(path, "content differs from the hash in {}", pj);
  }
  const size_t P = m.npixels(), t = size_t(m.terms), F = size_t(m.functions()),
               C = size_t(m.clusters), N = m.grid.size();
  const int W = m.width, H = m.height, np = m.grid.n_phi, nt = m.grid.n_theta;
  if (format == "half") {
    read_pixels(path_join(dir, "cpca.exr"), m);
    const std::string bp = path_join(dir, "bases.exr");
    Image b = read_image(bp);
    check_basis_image(b, m, bp);
    set_basis(b.data, m);
  } else if (format == "u8" || format == "u16") {
    const uint32_t Q = levels_of(format);
    const int bits = format == "u16" ? 16 : 8;
    const int cbits = require_int(j, "cluster_bits", pj);
    if (cbits != 8 && cbits != 16) throw_input(pj, "cluster_bits must be 8 or 16");
    std::vector<uint16_t> cid = read_png_raw(path_join(dir, "cluster.png"), W, H, 1, cbits);
    m.cluster.resize(P);
    for (size_t p = 0; p < P; ++p) {
      if (cid[p] >= m.clusters)
        throw_input(path_join(dir, "cluster.png"),
                    "cluster id {} at pixel ({}, {}) out of range 0..{}", cid[p], p % size_t(W),
                    p / size_t(W), m.clusters - 1);
      m.cluster[p] = cid[p];
    }
    const double cscale = require_number(j, "colour_scale", pj);
    const bool srgb = require_string(j, "colour_transfer", pj) == "srgb";
    std::vector<uint16_t> col = read_png_raw(path_join(dir, "colour.png"), W, H, 3, bits);
    m.colour.resize(P * 3);
    for (size_t i = 0; i < P * 3; ++i) {
      float v = float(col[i]) / float(Q);
      m.colour[i] = float(cscale) * (srgb ? srgb_to_linear(v) : v);
    }
    m.coeffs.assign(P * t, 0.0f);
    for (size_t i = 0; i < (t + 3) / 4; ++i) {
      std::vector<uint16_t> w =
          read_png_raw(path_join(dir, fmt::format("w{:02d}.png", i)), W, H, 4, bits);
      for (size_t p = 0; p < P; ++p)
        for (size_t ch = 0; ch < 4 && 4 * i + ch < t; ++ch)
          m.coeffs[p * t + 4 * i + ch] = float(w[p * 4 + ch]) / float(Q);
    }
    const json& fc = require(j, "function_codes", pj);
    if (!fc.is_array() || fc.size() != C * F)
      throw_input(pj, "'function_codes' must list {} peaks M (one per function)", C * F);
    const int rows = nt * m.clusters * int(F);
    std::vector<uint16_t> bq = read_png_raw(path_join(dir, "bases.png"), np, rows, 1, bits);
    std::vector<float> img(bq.size());
    for (size_t f = 0; f < C * F; ++f) {
      if (!fc[f].is_number() || !std::isfinite(fc[f].get<double>()) || fc[f].get<double>() < 0)
        throw_input(pj, "function_codes[{}] is not a finite peak M >= 0", f);
      const float M = fc[f].get<float>();
      for (size_t r = 0; r < size_t(nt); ++r)
        for (size_t x = 0; x < size_t(np); ++x) {
          const size_t i = (f * size_t(nt) + r) * size_t(np) + x;
          img[i] = function_decode(bq[i], M, bits);
        }
    }
    set_basis(img, m);
  } else {
    throw_input(pj, "unknown cpca pack format '{}' (u8, u16, half)", format);
  }
  (void)N;
  m.emissive = read_emissive(path_join(dir, "emissive.exr"), m.width, m.height);
  return m;
}

}  // namespace pano
