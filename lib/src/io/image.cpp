// Image I/O through OpenImageIO (image.hpp).
#include "panorelight/io/image.hpp"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>

#include "image_oiio.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"
#include "panorelight/core/metadata.hpp"

namespace pano {

const std::vector<std::string>& lossless_exr_compressions() {
  static const std::vector<std::string> all = {"zip",   "zips",  "piz",   "rle",   "none",
                                               "zip:1", "zip:2", "zip:3", "zip:4", "zip:5",
                                               "zip:6", "zip:7", "zip:8", "zip:9"};
  return all;
}

void check_lossless_exr_compression(const std::string& c) {
  for (const std::string& k : lossless_exr_compressions())
    if (c == k) return;
  throw_usage("EXR compression '{}' is not one of the lossless zip[:level], zips, piz, rle, none",
              c);
}

int Image::channel_index(const std::string& name) const {
  for (size_t i = 0; i < channels.size(); ++i)
    if (channels[i] == name) return int(i);
  return -1;
}

namespace {

Image header_from_spec(const OIIO::ImageSpec& spec, const std::string& path) {
  Image img;
  img.width = spec.width;
  img.height = spec.height;
  for (int c = 0; c < spec.nchannels; ++c) img.channels.push_back(spec.channel_name(c));
  for (const auto& p : spec.extra_attribs) {
    std::string name = p.name().string();
    if (name.rfind("pano:", 0) != 0 || p.type() != OIIO::TypeString) continue;
    std::string v = p.get_string();
    check_json_depth(v, path);  // a deeper value is bad input, not a plain string
    try {
      img.meta[name.substr(5)] = nlohmann::ordered_json::parse(v);
    } catch (...) {
      img.meta[name.substr(5)] = v;
    }
  }
  return img;
}

std::unique_ptr<OIIO::ImageInput> open_input(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw_io(path, "no such file");
  oiio::check_exr_header(path);
  // Alpha is data here (masks, packed coefficients): never let OIIO premultiply it.
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::open(path, &config);
  if (!in) {
    std::string err = OIIO::geterror();
    throw_input(path, "cannot read image: {}", err.empty() ? "unknown format" : err);
  }
  return in;
}

}  // namespace

Image read_image_header(const std::string& path) {
  auto in = open_input(path);
  Image img = header_from_spec(in->spec(), path);
  in->close();
  return img;
}

Image read_image(const std::string& path) {
  auto in = open_input(path);
  const OIIO::ImageSpec& spec = in->spec();
  std::error_code ec;
  oiio::check_declared_size(*in, uint64_t(std::filesystem::file_size(path, ec)), path);
  if (uint64_t(spec.width) * spec.height * spec.nchannels > (uint64_t(1) << 31))
    throw_input(path, "image too large ({}x{}x{})", spec.width, spec.height, spec.nchannels);
  Image img = header_from_spec(spec, path);
  img.data = oiio::read_pixels(*in, path);
  in->close();
  return img;
}

void write_image(const std::string& path, const Image& img, const WriteOptions& opt) {
  if (img.width <= 0 || img.height <= 0 || img.channels.empty() ||
      img.data.size() != img.npixels() * img.channels.size())
    throw_io(path, "internal: inconsistent image buffer");
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  OIIO::TypeDesc fmt = OIIO::TypeHalf;
  switch (opt.type) {
    case PixelType::Half:
      fmt = OIIO::TypeHalf;
      break;
    case PixelType::Float:
      fmt = OIIO::TypeFloat;
      break;
    case PixelType::U8:
      fmt = OIIO::TypeUInt8;
      break;
    case PixelType::U16:
      fmt = OIIO::TypeUInt16;
      break;
  }
  OIIO::ImageSpec spec(img.width, img.height, img.nch(), fmt);
  spec.channelnames = img.channels;
  spec.alpha_channel = -1;
  if (ext == ".exr") {
    spec.attribute("compression", opt.compression);
    spec.attribute("openexr:lineOrder", "increasingY");
  }
  spec.attribute("oiio:ColorSpace", ext == ".png" ? "sRGB" : "Linear");
  for (auto it = img.meta.begin(); it != img.meta.end(); ++it) {
    std::string v = it.value().is_string() ? it.value().get<std::string>() : it.value().dump();
    spec.attribute("pano:" + it.key(), v);
  }
  // Same inputs, same bytes: OIIO would otherwise stamp the wall-clock time.
  spec.attribute("DateTime", "");
  for (const auto& [k, v] : opt.attributes) spec.attribute(k, v);
  AtomicFile af(path);  // the writer is chosen from `path`; bytes go to the temporary
  auto out = OIIO::ImageOutput::create(path);
  if (!out) throw_io(path, "no writer for this file type: {}", OIIO::geterror());
  if (!out->open(af.tmp_path(), spec))
    throw_io(path, "cannot open for writing: {}", out->geterror());
  if (!out->write_image(OIIO::TypeFloat, img.data.data()))
    throw_io(path, "write failed: {}", out->geterror());
  if (!out->close()) throw_io(path, "write failed (disk full?): {}", out->geterror());
  out.reset();
  af.commit();
}

std::vector<float> read_emissive(const std::string& path, int width, int height) {
  std::vector<float> out(size_t(width) * size_t(height) * 3, 0.0f);
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return out;
  Image e = read_image(path);
  if (e.width != width || e.height != height)
    throw_input(path, "size {}x{}, the maps are {}x{}", e.width, e.height, width, height);
  const int ci[3] = {e.channel_index("R"), e.channel_index("G"), e.channel_index("B")};
  if (ci[0] < 0 || ci[1] < 0 || ci[2] < 0) throw_input(path, "needs channels R G B");
  for (size_t p = 0; p < e.npixels(); ++p)
    for (int c = 0; c < 3; ++c)
      out[p * 3 + size_t(c)] = e.data[p * size_t(e.nch()) + size_t(ci[c])];
  return out;
}

float linear_to_srgb(float v) {
  if (!(v > 0.0f)) return 0.0f;
  if (v <= 0.0031308f) return 12.92f * v;
  return 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

float srgb_to_linear(float v) {
  if (v <= 0.04045f) return v / 12.92f;
  return std::pow((v + 0.055f) / 1.055f, 2.4f);
}

void write_preview_png(const std::string& path, const Image& img, float exposure) {
  Image out(img.width, img.height, {"R", "G", "B"});
  out.meta = img.meta;
  int nc = img.nch();
  for (size_t i = 0; i < img.npixels(); ++i)
    for (int c = 0; c < 3; ++c) {
      float v = img.data[i * nc + std::min(c, nc - 1)] * exposure;
      out.data[i * 3 + c] = std::clamp(linear_to_srgb(v), 0.0f, 1.0f);
    }
  write_image(path, out, WriteOptions{PixelType::U8});
}

}  // namespace pano
