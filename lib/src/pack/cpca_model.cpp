// CPCA models on disk (cpca.hpp): the fit folder's reader, the pack (quantisation, files,
// pack.json) and the pack's reader.
#include <Imath/half.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "panorelight/bake/pointlight_file.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/hash.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/fit/cpca.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/pack/pack.hpp"
#include "panorelight/pack/pack_info.hpp"

namespace fs = std::filesystem;

namespace pano {
namespace {

// Shared by the fit and pack readers: the model's identity from fit.json / pack.json (whose
// structs have checked the counts, mapping and size).
struct Header {
  Basis basis = Basis::Sh;
  int clusters = 0, terms = 0, width = 0, height = 0;
  Mapping mapping = Mapping::Equirect;
  std::string bake_hash, grid;
};

void read_header(const Header& h, const std::string& file, CpcaModel& m) {
  if (h.basis != Basis::Cpca) throw_input(file, "not a cpca model ('basis' is not \"cpca\")");
  m.clusters = h.clusters;
  m.terms = h.terms;
  m.bake_hash = h.bake_hash;
  m.pano.mapping = h.mapping;
  if (h.grid.empty()) throw_input(file, "'grid.spec' missing (the cpca grid)");
  try {
    m.grid = make_grid(h.grid);
  } catch (const Error& e) {
    throw_input(file, "{}", e.what());
  }
  m.pano.width = m.width = h.width;
  m.pano.height = m.height = h.height;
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
  const CpcaFunctionImage fi = cpca_function_image(m.grid);
  const size_t N = m.grid.size(), np = size_t(fi.np), nt = size_t(fi.nt);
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
  const CpcaFunctionImage fi = cpca_function_image(m.grid);
  const int rows = fi.nt * m.clusters * m.functions();
  if (img.width != fi.np || img.height != rows || img.nch() != 1)
    throw_input(path,
                "{}x{} with {} channels, expected {}x{} with one (Y) for {} clusters x {} "
                "functions on {}",
                img.width, img.height, img.nch(), fi.np, rows, m.clusters, m.functions(),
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

}  // namespace

CpcaModel load_cpca_fit(const std::string& dir) {
  const std::string fj = path_join(dir, "fit.json");
  const FitInfo fi = read_fit_info(dir);
  CpcaModel m;
  read_header({fi.basis, fi.clusters, fi.terms, fi.width, fi.height, fi.mapping, fi.bake_hash,
               fi.grid ? fi.grid->spec : ""},
              fj, m);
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

namespace {

// The pack's model files in write order: pack.json's "files" and their total bytes.
struct PackFiles {
  std::string dir;
  std::vector<PackFile> list;
  uint64_t total = 0;
  void record(const std::string& name) {
    const std::string path = path_join(dir, name);
    uint64_t bytes = fs::file_size(path);
    total += bytes;
    list.push_back({name, bytes, hash_file(path)});
  }
};

// half: the fit's values as IEEE half (no scale/bias), cpca.exr and bases.exr.
void write_half_pack(const CpcaModel& m, const std::string& fit_dir, const json& meta,
                     PackFiles& out) {
  const size_t P = m.npixels(), t = size_t(m.terms), F = size_t(m.functions()),
               C = size_t(m.clusters), N = m.grid.size();
  const auto [np, nt] = cpca_function_image(m.grid);
  Image px(m.width, m.height, cpca_channels(m.terms));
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
  write_image(path_join(out.dir, "cpca.exr"), px, wo);
  out.record("cpca.exr");
  write_image(path_join(out.dir, "bases.exr"), b, wo);
  out.record("bases.exr");
}

// Each pixel's coefficients as a unit vector u (times its norm, folded into the colour) and
// per cluster and term the range of u: the codes of the coefficient images.
struct UnitCoefficients {
  std::vector<float> norm, u;
  std::vector<MapCode> code;  // [c·t + j]
};

UnitCoefficients unit_coefficients(const CpcaModel& m) {
  const size_t P = m.npixels(), t = size_t(m.terms), C = size_t(m.clusters);
  UnitCoefficients r;
  r.norm.assign(P, 0.0f);
  r.u.assign(P * t, 0.0f);
  std::vector<float> lo(C * t, 1e30f), hi(C * t, -1e30f);
  for (size_t p = 0; p < P; ++p) {
    double n2 = 0;
    for (size_t k = 0; k < t; ++k) n2 += double(m.coeffs[p * t + k]) * m.coeffs[p * t + k];
    r.norm[p] = float(std::sqrt(n2));
    for (size_t k = 0; k < t; ++k) {
      float v = r.norm[p] > 0 ? m.coeffs[p * t + k] / r.norm[p] : 0.0f;
      r.u[p * t + k] = v;
      const size_t ck = size_t(m.cluster[p]) * t + k;
      lo[ck] = std::min(lo[ck], v);
      hi[ck] = std::max(hi[ck], v);
    }
  }
  r.code.resize(C * t);
  for (size_t ck = 0; ck < C * t; ++ck)
    if (lo[ck] <= hi[ck])
      r.code[ck] = {hi[ck] - lo[ck], lo[ck]};
    else
      r.code[ck] = {0.0f, 0.0f};  // an empty cluster
  return r;
}

// Coefficient images wNN.png, RGBA, terms 4·NN .. 4·NN+3 (ceil(t/4) images).
void write_coefficients(const CpcaModel& m, const UnitCoefficients& uc, uint32_t Q, int bits,
                        int png_level, PackFiles& out) {
  const size_t P = m.npixels(), t = size_t(m.terms);
  const size_t nimg = (t + 3) / 4;
  for (size_t i = 0; i < nimg; ++i) {
    std::vector<uint16_t> buf(P * 4, 0);
    for (size_t p = 0; p < P; ++p)
      for (size_t ch = 0; ch < 4 && 4 * i + ch < t; ++ch) {
        const size_t k = 4 * i + ch;
        const MapCode& code = uc.code[size_t(m.cluster[p]) * t + k];
        buf[p * 4 + ch] = uint16_t(pack_quantise(uc.u[p * t + k], code, Q));
      }
    const std::string name = fmt::format("w{:02d}.png", i);
    write_png_raw(path_join(out.dir, name), m.width, m.height, 4, bits, buf, png_level);
    out.record(name);
  }
}

// Cluster ids, cluster.png (8 or 16 bits); returns the bits.
int write_cluster_ids(const CpcaModel& m, int png_level, PackFiles& out) {
  const int cbits = m.clusters <= 256 ? 8 : 16;
  std::vector<uint16_t> buf(m.npixels());
  for (size_t p = 0; p < buf.size(); ++p) buf[p] = uint16_t(m.cluster[p]);
  write_png_raw(path_join(out.dir, "cluster.png"), m.width, m.height, 1, cbits, buf, png_level);
  out.record("cluster.png");
  return cbits;
}

// Colour a' = a·n, colour.png: u8 sRGB-encoded, u16 linear, over one global scale (recorded
// in codes with the count of negative values clamped to 0).
void write_colour(const CpcaModel& m, const UnitCoefficients& uc, uint32_t Q, int bits, bool srgb,
                  int png_level, PackFiles& out, PackCpcaCodes& codes) {
  const size_t P = m.npixels();
  float cmax = 0;
  for (size_t p = 0; p < P; ++p)
    for (int c = 0; c < 3; ++c) cmax = std::max(cmax, m.colour[p * 3 + size_t(c)] * uc.norm[p]);
  const float cscale = cmax > 0 ? cmax : 1.0f;
  size_t clamped = 0;
  std::vector<uint16_t> buf(P * 3);
  for (size_t p = 0; p < P; ++p)
    for (int c = 0; c < 3; ++c) {
      float v = m.colour[p * 3 + size_t(c)] * uc.norm[p] / cscale;
      if (v < 0) ++clamped, v = 0;
      v = std::min(v, 1.0f);
      if (srgb) v = linear_to_srgb(v);
      buf[p * 3 + size_t(c)] = uint16_t(std::lround(double(v) * Q));
    }
  write_png_raw(path_join(out.dir, "colour.png"), m.width, m.height, 3, bits, buf, png_level);
  out.record("colour.png");
  codes.colour_scale = cscale;
  codes.colour_transfer = srgb ? "srgb" : "linear";
  codes.colour_clamped = clamped;
}

// The functions with the coefficient codes folded in, quantised per function (bases.png);
// returns each function's peak M ("function_codes").
std::vector<double> write_functions(const CpcaModel& m, const UnitCoefficients& uc, int bits,
                                    int png_level, PackFiles& out) {
  const size_t t = size_t(m.terms), F = size_t(m.functions()), C = size_t(m.clusters),
               N = m.grid.size();
  const auto [np, nt] = cpca_function_image(m.grid);
  std::vector<float> folded(C * F * N, 0.0f);  // [c][j][l]
  for (size_t c = 0; c < C; ++c)
    for (size_t l = 0; l < N; ++l) {
      const float* b = &m.basis[(c * N + l) * F];
      float off = b[t];
      for (size_t k = 0; k < t; ++k) {
        const MapCode& code = uc.code[c * t + k];
        folded[(c * F + k) * N + l] = code.scale * b[k];
        off += code.bias * b[k];
      }
      folded[(c * F + t) * N + l] = off;
    }
  std::vector<double> fcodes;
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
  write_png_raw(path_join(out.dir, "bases.png"), np, nt * m.clusters * int(F), 1, bits, buf,
                png_level);
  out.record("bases.png");
  return fcodes;
}

// u8 / u16: coefficients, cluster ids, colour and functions as PNGs; returns their decode
// table.
PackCpcaCodes write_integer_pack(const CpcaModel& m, PackFormat format, int png_level,
                                 PackFiles& out) {
  const uint32_t Q = pack_format_levels(format);
  const int bits = format == PackFormat::U16 ? 16 : 8;
  const bool srgb = format == PackFormat::U8;
  const UnitCoefficients uc = unit_coefficients(m);
  write_coefficients(m, uc, Q, bits, png_level, out);
  PackCpcaCodes codes;
  codes.cluster_bits = write_cluster_ids(m, png_level, out);
  write_colour(m, uc, Q, bits, srgb, png_level, out, codes);
  codes.function_codes = write_functions(m, uc, bits, png_level, out);
  return codes;
}

}  // namespace

PackInfo pack_cpca(const std::string& fit_dir, const std::string& out_dir, PackFormat format,
                   int png_level, const std::string& tool) {
  CpcaModel m = load_cpca_fit(fit_dir);
  const FitInfo fit = read_fit_info(fit_dir);
  if (format == PackFormat::Half && m.clusters > 2048)
    throw_usage("--format half holds cluster ids up to 2048 exactly ({} clusters)", m.clusters);
  make_dirs(out_dir);
  check_writable_dir(out_dir);
  json meta = {{"bake_hash", m.bake_hash},
               {"basis", basis_name(Basis::Cpca)},
               {"format", pack_format_name(format)},
               {"clusters", m.clusters},
               {"terms", m.terms},
               {"provenance", provenance_json(tool)},
               {"conventions", fit_conventions_json(Basis::Cpca)}};
  PackInfo info = pack_info_of_fit(fit_dir, fit, format, tool);
  info.clusters = m.clusters;
  info.terms = m.terms;
  info.fit_files = {{"cpca.exr", hash_file(path_join(fit_dir, "cpca.exr"))},
                    {"bases.exr", hash_file(path_join(fit_dir, "bases.exr"))}};
  PackFiles out{out_dir};
  if (format == PackFormat::Half)
    write_half_pack(m, fit_dir, meta, out);
  else
    info.cpca_codes = write_integer_pack(m, format, png_level, out);
  info.extra_files = carry_extra_files(fit_dir, out_dir, true);
  info.files = out.list;
  info.size_on_disk = out.total;
  write_pack_info(out_dir, info);  // last: the pack is complete
  return info;
}

CpcaModel load_cpca_model(const std::string& dir) {
  return std::filesystem::exists(path_join(dir, "pack.json")) ? load_cpca_pack(dir)
                                                              : load_cpca_fit(dir);
}

CpcaModel load_cpca_pack(const std::string& dir) {
  const std::string pj = path_join(dir, "pack.json");
  const PackInfo info = read_pack_info(dir);
  CpcaModel m;
  read_header({info.basis, info.clusters, info.terms, info.width, info.height, info.mapping,
               info.bake_hash, info.grid_spec()},
              pj, m);
  const PackFormat format = info.format;
  m.source = "pack:" + pack_format_name(format);
  for (const PackFile& f : info.files) {
    const std::string path = path_join(dir, f.name);
    if (!fs::exists(path)) throw_input(pj, "lists {}, which is missing", path);
    if (hash_file(path) != f.hash) throw_input(path, "content differs from the hash in {}", pj);
  }
  const size_t P = m.npixels(), t = size_t(m.terms), F = size_t(m.functions()),
               C = size_t(m.clusters), N = m.grid.size();
  const int W = m.width, H = m.height;
  const auto [np, nt] = cpca_function_image(m.grid);
  if (format == PackFormat::Half) {
    read_pixels(path_join(dir, "cpca.exr"), m);
    const std::string bp = path_join(dir, "bases.exr");
    Image b = read_image(bp);
    check_basis_image(b, m, bp);
    set_basis(b.data, m);
  } else {
    const uint32_t Q = pack_format_levels(format);
    const int bits = format == PackFormat::U16 ? 16 : 8;
    const PackCpcaCodes& codes = *info.cpca_codes;  // read for every u8/u16 cpca pack
    const int cbits = codes.cluster_bits;
    std::vector<uint16_t> cid = read_png_raw(path_join(dir, "cluster.png"), W, H, 1, cbits);
    m.cluster.resize(P);
    for (size_t p = 0; p < P; ++p) {
      if (cid[p] >= m.clusters)
        throw_input(path_join(dir, "cluster.png"),
                    "cluster id {} at pixel ({}, {}) out of range 0..{}", cid[p], p % size_t(W),
                    p / size_t(W), m.clusters - 1);
      m.cluster[p] = cid[p];
    }
    const double cscale = codes.colour_scale;
    m.colour_scale = float(cscale);
    const bool srgb = codes.colour_transfer == "srgb";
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
    const std::vector<double>& fc = codes.function_codes;
    if (fc.size() != C * F)
      throw_input(pj, "'function_codes' must list {} peaks M (one per function)", C * F);
    const int rows = nt * m.clusters * int(F);
    std::vector<uint16_t> bq = read_png_raw(path_join(dir, "bases.png"), np, rows, 1, bits);
    std::vector<float> img(bq.size());
    for (size_t f = 0; f < C * F; ++f) {
      const float M = float(fc[f]);
      for (size_t r = 0; r < size_t(nt); ++r)
        for (size_t x = 0; x < size_t(np); ++x) {
          const size_t i = (f * size_t(nt) + r) * size_t(np) + x;
          img[i] = function_decode(bq[i], M, bits);
        }
    }
    set_basis(img, m);
  }
  (void)N;
  m.emissive = read_emissive(path_join(dir, "emissive.exr"), m.width, m.height);
  return m;
}

}  // namespace pano
