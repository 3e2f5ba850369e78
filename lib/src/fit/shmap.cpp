// SH maps on disk (shmap.hpp): the OUT/fit reader; OUT/pack goes through load_packed_shmaps.
#include "panorelight/fit/shmap.hpp"

#include <fmt/format.h>

#include <filesystem>

#include "panorelight/core/error.hpp"
#include "panorelight/core/metadata.hpp"
#include "panorelight/fit/fit_info.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/sh.hpp"

namespace fs = std::filesystem;

namespace pano {

std::string shmap_channel(int i, int c) {
  static const char* names[] = {"R", "G", "B"};
  return fmt::format("c{:02d}.{}", i, names[c]);
}

std::vector<float> shmap_coefficients(const Image& img, int k, const std::string& path) {
  // Exactly the channel set c00.R .. c{k-1}.B, in any order (OpenEXR sorts channel names).
  if (img.nch() != 3 * k)
    throw_input(path, "{} channels, expected {} (c00.R .. {}) for k = {}", img.nch(), 3 * k,
                shmap_channel(k - 1, 2), k);
  std::vector<int> src(size_t(3 * k));
  for (int i = 0; i < k; ++i)
    for (int c = 0; c < 3; ++c) {
      int idx = img.channel_index(shmap_channel(i, c));
      if (idx < 0)
        throw_input(path, "channel {} missing (expected c00.R .. {} for k = {})",
                    shmap_channel(i, c), shmap_channel(k - 1, 2), k);
      src[size_t(i * 3 + c)] = idx;
    }
  const size_t np = img.npixels(), nc = size_t(3 * k);
  std::vector<float> out(np * nc);
  for (size_t p = 0; p < np; ++p) {
    const float* in = &img.data[p * nc];
    for (size_t q = 0; q < nc; ++q) out[p * nc + q] = in[src[q]];
  }
  return out;
}

namespace {

std::string meta_string(const Image& img, const char* key) {
  if (!img.meta.contains(key)) return "";
  const auto& v = img.meta[key];
  return v.is_string() ? v.get<std::string>() : v.dump();
}

}  // namespace

ShMaps load_fit_shmaps(const std::string& dir) {
  const std::string fit_json = (fs::path(dir) / "fit.json").string();
  const std::string maps_path = (fs::path(dir) / "shmaps.exr").string();
  const std::string emissive_path = (fs::path(dir) / "emissive.exr").string();
  const FitInfo fi = read_fit_info(dir);
  if (fi.basis != Basis::Sh) throw_input(fit_json, "a {} fit, not SH maps", basis_name(fi.basis));
  ShMaps m;
  m.source = "fit";
  m.k = fi.k;
  m.bake_hash = fi.bake_hash;
  m.pano.mapping = fi.mapping;
  m.pano.width = m.width = fi.width;
  m.pano.height = m.height = fi.height;

  Image img = read_image(maps_path);
  if (img.width != m.width || img.height != m.height)
    throw_input(maps_path, "size {}x{}, fit.json says {}x{}", img.width, img.height, m.width,
                m.height);
  std::string exr_hash = meta_string(img, "bake_hash");
  if (!exr_hash.empty() && exr_hash != m.bake_hash)
    throw_input(maps_path, "from bake {}, but fit.json is for bake {}", exr_hash, m.bake_hash);
  if (img.meta.contains("k") && img.meta["k"].is_number_integer() &&
      img.meta["k"].get<int>() != m.k)
    throw_input(maps_path, "k = {} in the image, {} in fit.json", img.meta["k"].get<int>(), m.k);

  m.coeffs = shmap_coefficients(img, m.k, maps_path);
  img = Image();

  m.emissive = read_emissive(emissive_path, m.width, m.height);
  return m;
}

ShMaps load_shmaps(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw_io(dir, "no such folder");
  if (fs::exists(fs::path(dir) / "fit.json", ec)) return load_fit_shmaps(dir);
  if (fs::exists(fs::path(dir) / "pack.json", ec)) return load_packed_shmaps(dir);
  throw_input(dir, "neither fit.json nor pack.json: not an SH map folder");
}

}  // namespace pano
