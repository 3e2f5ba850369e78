// Packed SH maps: quantisation, PNG/EXR output, pack.json, and the pack branch of
// load_shmaps (pack.hpp).
#include "panorelight/pack/pack.hpp"

#include <Imath/half.h>
#include <OpenImageIO/imageio.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "../io/image_oiio.hpp"
#include "panorelight/bake/pointlight_file.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/hash.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/core/parallel.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/lightgrid.hpp"
#include "panorelight/math/sh.hpp"

namespace fs = std::filesystem;

namespace pano {

namespace {

constexpr const char* kRGBA = "RGBA";

std::vector<std::string> expected_channels(int k) {
  std::vector<std::string> ch;
  for (int i = 0; i < k; ++i)
    for (int c = 0; c < 3; ++c) ch.push_back(shmap_channel(i, c));
  return ch;
}

// The relight check's directions: spherical Fibonacci rotated off every grid.
std::vector<glm::dvec3> relight_dirs(int n) {
  LightGrid g = make_grid(fmt::format("fibonacci:{}", n));
  const glm::dvec3 a = glm::normalize(glm::dvec3(1, 2, 3));
  const double th = 0.5, c = std::cos(th), s = std::sin(th);
  std::vector<glm::dvec3> out;
  for (const auto& d : g.dirs)  // Rodrigues' rotation about a by th
    out.push_back(glm::normalize(d * c + glm::cross(a, d) * s + a * glm::dot(a, d) * (1 - c)));
  return out;
}

struct RelightErr {
  double sse = 0, peak = 0, maxabs = 0;
  size_t n = 0;
};

// Relit RGB with the float and the dequantised maps over `dirs` (emissive excluded).
RelightErr relight_error(const ShMaps& ref, const std::vector<float>& deq,
                         const std::vector<glm::dvec3>& dirs) {
  const int k = ref.k;
  std::vector<float> Y(dirs.size() * k);
  for (size_t d = 0; d < dirs.size(); ++d) sh_eval(glm::vec3(dirs[d]), k, &Y[d * k]);
  const size_t np = size_t(ref.width) * ref.height, grain = 4096;
  const size_t nb = (np + grain - 1) / grain;
  std::vector<RelightErr> part(nb);
  parallel_blocks(np, grain, [&](size_t b, size_t e) {
    RelightErr r;
    for (size_t p = b; p < e; ++p) {
      const float* a = &ref.coeffs[p * k * 3];
      const float* q = &deq[p * k * 3];
      for (size_t d = 0; d < dirs.size(); ++d) {
        const float* y = &Y[d * k];
        for (int c = 0; c < 3; ++c) {
          float ia = 0, iq = 0;
          for (int i = 0; i < k; ++i) {
            ia += a[i * 3 + c] * y[i];
            iq += q[i * 3 + c] * y[i];
          }
          double err = double(iq) - double(ia);
          r.sse += err * err;
          r.peak = std::max(r.peak, double(ia));
          r.maxabs = std::max(r.maxabs, std::abs(err));
          ++r.n;
        }
      }
    }
    part[b / grain] = r;
  });
  RelightErr tot;
  for (const auto& r : part) {  // fixed order: same bytes at any thread count
    tot.sse += r.sse;
    tot.peak = std::max(tot.peak, r.peak);
    tot.maxabs = std::max(tot.maxabs, r.maxabs);
    tot.n += r.n;
  }
  return tot;
}

// File name and channel of scalar map s = 3i + c.
std::pair<std::string, int> map_file(PackFormat f, PackLayout l, int s) {
  if (f == PackFormat::Half) return {"shmaps.exr", s};
  if (l == PackLayout::RGB) return {fmt::format("c{:02d}.png", s / 3), s % 3};
  return {fmt::format("p{:02d}.png", s / 4), s % 4};
}

}  // namespace

// ---- names ---------------------------------------------------------------------------------

PackScaleBias parse_pack_scale_bias(const std::string& s) {
  if (s == "per-map") return PackScaleBias::PerMap;
  if (s == "global") return PackScaleBias::Global;
  if (s == "seed") return PackScaleBias::Seed;
  throw_usage("--scale-bias '{}': must be per-map, global or seed", s);
}
PackLayout parse_pack_layout(const std::string& s) {
  if (s == "rgb") return PackLayout::RGB;
  if (s == "rgba") return PackLayout::RGBA;
  throw_usage("--layout '{}': must be rgb or rgba", s);
}
std::string pack_scale_bias_name(PackScaleBias m) {
  return m == PackScaleBias::PerMap ? "per-map" : m == PackScaleBias::Global ? "global" : "seed";
}
std::string pack_layout_name(PackLayout l) {
  return l == PackLayout::RGB ? "rgb" : "rgba";
}

// ---- quantisation --------------------------------------------------------------------------

std::vector<MapCode> pack_codes(const ShMaps& m, PackFormat f, PackScaleBias mode) {
  const int ns = m.k * 3;
  std::vector<MapCode> codes(ns);
  if (f == PackFormat::Half) return codes;  // scale 1, bias 0
  if (mode == PackScaleBias::Seed) {
    for (auto& c : codes) c = MapCode{2.0f, -1.0f};
    return codes;
  }
  std::vector<float> lo(ns, std::numeric_limits<float>::infinity()), hi(ns, -lo[0]);
  const size_t np = size_t(m.width) * m.height;
  for (size_t p = 0; p < np; ++p)
    for (int s = 0; s < ns; ++s) {
      float v = m.coeffs[p * ns + s];
      lo[s] = std::min(lo[s], v);
      hi[s] = std::max(hi[s], v);
    }
  if (mode == PackScaleBias::Global) {
    float glo = *std::min_element(lo.begin(), lo.end());
    float ghi = *std::max_element(hi.begin(), hi.end());
    std::fill(lo.begin(), lo.end(), glo);
    std::fill(hi.begin(), hi.end(), ghi);
  }
  for (int s = 0; s < ns; ++s) codes[s] = MapCode{hi[s] - lo[s], lo[s]};
  return codes;
}

uint32_t pack_quantise(float v, const MapCode& code, uint32_t Q, size_t* clamped) {
  if (!(code.scale > 0)) return 0;
  double t = std::round((double(v) - code.bias) / code.scale * Q);
  if (t < 0 || t > Q) {
    if (clamped) ++*clamped;
    t = std::clamp(t, 0.0, double(Q));
  }
  return uint32_t(t);
}

// ---- raw PNG -------------------------------------------------------------------------------

void write_png_raw(const std::string& path, int w, int h, int nch, int bits,
                   const std::vector<uint16_t>& data, int level) {
  if (size_t(w) * h * nch != data.size()) throw_io(path, "internal: PNG buffer size");
  OIIO::TypeDesc t = bits == 8 ? OIIO::TypeUInt8 : OIIO::TypeUInt16;
  OIIO::ImageSpec spec(w, h, nch, t);
  spec.attribute("png:compressionLevel", level);
  spec.attribute("oiio:UnassociatedAlpha", 1);  // A is data: never (un)premultiply
  std::vector<uint8_t> b8;
  const void* px = data.data();
  if (bits == 8) {
    b8.assign(data.begin(), data.end());
    px = b8.data();
  }
  AtomicFile af(path);
  auto out = OIIO::ImageOutput::create(path);
  if (!out) throw_io(path, "no PNG writer: {}", OIIO::geterror());
  if (!out->open(af.tmp_path(), spec))
    throw_io(path, "cannot open for writing: {}", out->geterror());
  if (!out->write_image(t, px)) throw_io(path, "write failed: {}", out->geterror());
  if (!out->close()) throw_io(path, "write failed (disk full?): {}", out->geterror());
  out.reset();
  af.commit();
}

std::vector<uint16_t> read_png_raw(const std::string& path, int w, int h, int nch, int bits) {
  if (!fs::exists(path)) throw_io(path, "no such file");
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::open(path, &config);
  if (!in) throw_input(path, "cannot read PNG: {}", OIIO::geterror());
  const OIIO::ImageSpec& s = in->spec();
  int fbits = s.format == OIIO::TypeUInt8 ? 8 : s.format == OIIO::TypeUInt16 ? 16 : 0;
  if (s.width != w || s.height != h || s.nchannels != nch || fbits != bits)
    throw_input(path, "is {}x{} x{} channels {}-bit, pack.json says {}x{} x{} {}-bit", s.width,
                s.height, s.nchannels, fbits, w, h, nch, bits);
  std::error_code ec;
  oiio::check_declared_size(*in, uint64_t(fs::file_size(path, ec)), path);
  std::vector<uint16_t> out(size_t(w) * h * nch);
  bool ok;
  if (bits == 8) {
    std::vector<uint8_t> b(out.size());
    ok = in->read_image(0, 0, 0, nch, OIIO::TypeUInt8, b.data());
    std::copy(b.begin(), b.end(), out.begin());
  } else {
    ok = in->read_image(0, 0, 0, nch, OIIO::TypeUInt16, out.data());
  }
  if (!ok) throw_input(path, "corrupt PNG: {}", in->geterror());
  in->close();
  return out;
}

// ---- reading the fit -----------------------------------------------------------------------

ShMaps read_fit_for_pack(const std::string& fit_dir) {
  // fit.json (k, bake_hash, mapping, size), the exact channel set, bake_hash agreement and
  // emissive.exr are checked by the fit branch of load_shmaps (shmap.cpp); packing also
  // requires the EXR to name its bake and finite coefficients.
  ShMaps m = load_fit_shmaps(fit_dir);
  const std::string epath = path_join(fit_dir, "shmaps.exr");
  Image h = read_image_header(epath);
  if (!h.meta.contains("bake_hash") || !h.meta["bake_hash"].is_string() ||
      h.meta["bake_hash"].get<std::string>().empty())
    throw_input(epath, "no pano:bake_hash attribute (cannot tell which bake it is from)");
  for (float v : m.coeffs)
    if (!std::isfinite(v)) throw_input(epath, "non-finite coefficient");
  return m;
}

// ---- packing -------------------------------------------------------------------------------

namespace {

// The maps quantised as the format stores them: per map s its code, the integer values
// q[p·ns + s] (u8/u16), what a reader decodes (deq, same layout as the coefficients) and how
// many values were clamped.
struct Quantised {
  std::vector<MapCode> codes;
  std::vector<float> deq;
  std::vector<uint16_t> q;
  std::vector<size_t> clamped;
};

Quantised quantise_maps(const ShMaps& m, const PackOptions& o, const std::string& fit_dir) {
  const int ns = 3 * m.k;
  const size_t np = size_t(m.width) * m.height;
  const uint32_t Q = pack_format_levels(o.format);
  Quantised r;
  r.codes = pack_codes(m, o.format, o.scale_bias);
  r.deq.resize(m.coeffs.size());
  r.clamped.assign(size_t(ns), 0);
  if (o.format == PackFormat::Half) {
    for (size_t j = 0; j < m.coeffs.size(); ++j) {
      if (std::abs(m.coeffs[j]) > 65504.0f)
        throw_input(path_join(fit_dir, "shmaps.exr"), "coefficient {} exceeds half's range",
                    m.coeffs[j]);
      r.deq[j] = float(Imath::half(m.coeffs[j]));
    }
    return r;
  }
  r.q.resize(m.coeffs.size());
  for (size_t p = 0; p < np; ++p)
    for (int s = 0; s < ns; ++s) {
      size_t j = p * ns + s;
      r.q[j] = uint16_t(pack_quantise(m.coeffs[j], r.codes[s], Q, &r.clamped[s]));
      r.deq[j] = pack_dequantise(r.q[j], r.codes[s], Q);
    }
  return r;
}

// pack.json's entry of a file written to out_dir: {name, bytes, hash}.
PackFile file_entry(const std::string& out_dir, const std::string& name) {
  const std::string path = path_join(out_dir, name);
  return {name, fs::file_size(path), hash_file(path)};
}

// The model's files (shmaps.exr for half; cNN.png or pNN.png): pack.json's "files".
std::vector<PackFile> write_map_files(const std::string& out_dir, const ShMaps& m,
                                      const PackOptions& o, const Quantised& qz,
                                      const std::string& tool) {
  const int k = m.k, ns = 3 * k, W = m.width, H = m.height;
  const size_t np = size_t(W) * H;
  std::vector<PackFile> files;
  if (o.format == PackFormat::Half) {
    Image img(W, H, expected_channels(k));
    img.data = qz.deq;
    img.meta = {{"provenance", provenance_json(tool)},
                {"conventions", conventions_json()},
                {"bake_hash", m.bake_hash}};
    img.meta["k"] = k;
    img.meta["format"] = "half";
    img.meta["mapping"] = mapping_name(m.pano.mapping);
    // An empty DateTime keeps OIIO from stamping the wall-clock time (same inputs, same bytes).
    write_image(path_join(out_dir, "shmaps.exr"), img,
                WriteOptions{PixelType::Half, "zip", {{"DateTime", ""}}});
    files.push_back(file_entry(out_dir, "shmaps.exr"));
    return files;
  }
  const int bits = o.format == PackFormat::U16 ? 16 : 8;
  const int per = o.layout == PackLayout::RGB ? 3 : 4;
  const int nimg = (ns + per - 1) / per;
  std::vector<uint16_t> buf(np * per);
  for (int n = 0; n < nimg; ++n) {
    std::fill(buf.begin(), buf.end(), 0);
    for (int ch = 0; ch < per; ++ch) {
      int s = n * per + ch;
      if (s >= ns) break;
      for (size_t p = 0; p < np; ++p) buf[p * per + ch] = qz.q[p * ns + s];
    }
    std::string name = map_file(o.format, o.layout, n * per).first;
    write_png_raw(path_join(out_dir, name), W, H, per, bits, buf, o.png_level);
    files.push_back(file_entry(out_dir, name));
  }
  return files;
}

// Per map its code and error in coefficient space ("maps"), and over all maps
// ("quantisation").
void map_errors(const ShMaps& m, const PackOptions& o, const Quantised& qz, PackInfo& info) {
  const int ns = 3 * m.k;
  const size_t np = size_t(m.width) * m.height;
  double sse_all = 0, max_all = 0;
  size_t clamped_all = 0;
  for (int s = 0; s < ns; ++s) {
    double sse = 0, mx = 0;
    for (size_t p = 0; p < np; ++p) {
      double e = double(qz.deq[p * ns + s]) - double(m.coeffs[p * ns + s]);
      sse += e * e;
      mx = std::max(mx, std::abs(e));
    }
    sse_all += sse;
    max_all = std::max(max_all, mx);
    clamped_all += qz.clamped[s];
    auto [file, channel] = map_file(o.format, o.layout, s);
    PackMap e;
    e.i = s / 3;
    e.c = std::string(1, kRGBA[s % 3]);
    e.file = file;
    e.channel = channel;
    e.scale = qz.codes[s].scale;
    e.bias = qz.codes[s].bias;
    e.rms_error = std::sqrt(sse / double(np));
    e.max_error = mx;
    e.clamped = o.format != PackFormat::Half ? qz.clamped[s] : 0;
    info.maps.push_back(e);
  }
  info.quantisation = PackQuantisation{std::sqrt(sse_all / (double(np) * ns)), max_all, clamped_all,
                                       "SH coefficients, all maps"};
}

// The packed maps relit against the float ones at off-grid directions ("relight").
PackRelightCheck relight_check(const ShMaps& m, const PackOptions& o, const Quantised& qz) {
  RelightErr re = relight_error(m, qz.deq, relight_dirs(o.relight_dirs));
  double rmse = std::sqrt(re.sse / double(std::max<size_t>(re.n, 1)));
  PackRelightCheck c;
  c.directions = o.relight_dirs;
  c.rmse = rmse;
  c.max_abs_error = re.maxabs;
  c.peak = re.peak;
  if (rmse > 0 && re.peak > 0) c.psnr_db = 20 * std::log10(re.peak / rmse);
  return c;
}

}  // namespace

std::vector<PackFile> carry_extra_files(const std::string& fit_dir, const std::string& out_dir,
                                        bool required) {
  std::vector<PackFile> extra;
  for (const char* name : {"emissive.exr", "points.exr"}) {
    std::string src = path_join(fit_dir, name);
    if (!required && !fs::exists(src)) continue;
    copy_file_atomic(src, path_join(out_dir, name), "a pack carries it");
    extra.push_back(file_entry(out_dir, name));
  }
  if (carry_pointlight(fit_dir, out_dir)) extra.push_back(file_entry(out_dir, kPointLightFile));
  return extra;
}

PackInfo pack_shmaps(const std::string& fit_dir, const std::string& out_dir, const PackOptions& o,
                     const std::string& tool) {
  if (o.format == PackFormat::Half && o.layout != PackLayout::RGB)
    throw_usage("--layout rgba applies to u8/u16 PNGs only (half is one multi-channel EXR)");
  if (o.png_level < 0 || o.png_level > 9) throw_usage("PNG level must be 0..9");
  if (o.relight_dirs < 1) throw_usage("relight check needs at least one direction");
  ShMaps m = read_fit_for_pack(fit_dir);
  make_dirs(out_dir);
  check_writable_dir(out_dir);

  const Quantised qz = quantise_maps(m, o, fit_dir);
  PackInfo info = pack_info_of_fit(fit_dir, read_fit_info(fit_dir), o.format, tool);
  info.layout = o.format == PackFormat::Half ? "exr" : pack_layout_name(o.layout);
  info.scale_bias = o.format == PackFormat::Half ? "none" : pack_scale_bias_name(o.scale_bias);
  info.fit_files = {{"shmaps.exr", hash_file(path_join(fit_dir, "shmaps.exr"))}};
  info.files = write_map_files(out_dir, m, o, qz, tool);
  for (const PackFile& f : info.files) info.size_on_disk += f.bytes;
  info.extra_files = carry_extra_files(fit_dir, out_dir, false);
  map_errors(m, o, qz, info);
  info.relight = relight_check(m, o, qz);
  info.params = {{"format", pack_format_name(o.format)},
                 {"scale_bias", pack_scale_bias_name(o.scale_bias)},
                 {"layout", pack_layout_name(o.layout)},
                 {"png_level", o.png_level},
                 {"relight_dirs", o.relight_dirs}};
  write_pack_info(out_dir, info);  // last: the pack is complete
  return info;
}

// ---- loading -------------------------------------------------------------------------------

ShMaps load_packed_shmaps(const std::string& dir) {
  const std::string jpath = path_join(dir, "pack.json");
  const PackInfo info = read_pack_info(dir);
  if (info.basis != Basis::Sh) throw_input(jpath, "a {} pack, not SH maps", basis_name(info.basis));
  const PackFormat f = info.format;
  const int k = info.k, W = info.width, H = info.height;
  if (sh_band_for_count(k) < 0) throw_input(jpath, "k = {} is not a square 1..64", k);
  const int ns = 3 * k;
  for (const PackFile& fl : info.files) {
    const std::string path = path_join(dir, fl.name);
    if (!fs::exists(path)) throw_io(path, "no such file (listed in pack.json)");
    if (hash_file(path) != fl.hash)
      throw_input(path, "content hash differs from pack.json's (stale or replaced file)");
  }
  ShMaps m;
  m.width = W;
  m.height = H;
  m.k = k;
  m.pano.mapping = info.mapping;
  m.pano.width = W;
  m.pano.height = H;
  m.bake_hash = info.bake_hash;
  m.source = "pack:" + pack_format_name(f);
  m.coeffs.assign(size_t(W) * H * ns, 0.0f);
  const size_t np = size_t(W) * H;
  if (f == PackFormat::Half) {
    std::string path = path_join(dir, "shmaps.exr");
    Image img = read_image(path);
    if (img.width != W || img.height != H)
      throw_input(path, "size {}x{}, pack.json says {}x{}", img.width, img.height, W, H);
    m.coeffs = shmap_coefficients(img, k, path);
  } else {
    const uint32_t Q = pack_format_levels(f);
    const int bits = f == PackFormat::U16 ? 16 : 8;
    const int nch = info.layout == "rgba" ? 4 : 3;
    std::string cur;
    std::vector<uint16_t> q;
    for (int s = 0; s < ns; ++s) {
      const PackMap& e = info.maps[size_t(s)];
      const std::string& file = e.file;
      const int ch = e.channel;
      MapCode code{float(e.scale), float(e.bias)};
      if (file != cur) {
        q = read_png_raw(path_join(dir, file), W, H, nch, bits);
        cur = file;
      }
      if (ch < 0 || ch >= nch) throw_input(jpath, "map {} channel {} out of range", s, ch);
      for (size_t p = 0; p < np; ++p)
        m.coeffs[p * ns + s] = pack_dequantise(q[p * nch + ch], code, Q);
    }
  }
  m.emissive = read_emissive(path_join(dir, "emissive.exr"), m.width, m.height);
  return m;
}

}  // namespace pano
