// panorelight — images and image I/O (OpenImageIO). Pixels are float, interleaved, row-major,
// row 0 at the top, pixel (x, y) centred at (x + 0.5, y + 0.5). Colour in EXR files is linear
// Rec.709; sRGB only in PNG previews. Writes are atomic (temporary name + rename).
#pragma once
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace pano {

struct Image {
  int width = 0, height = 0;
  std::vector<std::string> channels;  // e.g. {"R","G","B"} or {"P.X","P.Y","P.Z","A"}
  std::vector<float> data;            // width*height*channels.size()
  // "pano:*" metadata: key (without the prefix) -> JSON value. Written as string attributes.
  nlohmann::ordered_json meta = nlohmann::ordered_json::object();

  Image() = default;
  Image(int w, int h, std::vector<std::string> ch)
      : width(w),
        height(h),
        channels(std::move(ch)),
        data(size_t(w) * size_t(h) * channels.size(), 0.0f) {}
  int nch() const { return int(channels.size()); }
  size_t npixels() const { return size_t(width) * size_t(height); }
  float* px(int x, int y) { return &data[(size_t(y) * width + x) * channels.size()]; }
  const float* px(int x, int y) const { return &data[(size_t(y) * width + x) * channels.size()]; }
  int channel_index(const std::string& name) const;  // -1 if absent
};

enum class PixelType { Half, Float, U8, U16 };

// The lossless EXR compressions a tool may be asked for (pano-bake --compression), in the
// order --help lists them: zip (OIIO's default level), zips, piz, rle, none, zip:1..zip:9.
const std::vector<std::string>& lossless_exr_compressions();
// Throws Error Usage unless `c` is one of lossless_exr_compressions().
void check_lossless_exr_compression(const std::string& c);

struct WriteOptions {
  PixelType type = PixelType::Half;
  // EXR compression; "zip" is lossless and deterministic.
  std::string compression = "zip";
  // Extra plain string attributes (e.g. {"textureformat", "CubeFace Environment"}: OIIO then
  // writes the OpenEXR envmap attribute = cube).
  std::vector<std::pair<std::string, std::string>> attributes;
};

// Reads any OIIO-readable image as float. Throws Error BadInput (corrupt/unsupported) or IO
// (missing) naming the file. "pano:*" attributes are parsed back into Image::meta.
Image read_image(const std::string& path);
// Reads only the header: width, height, channels, meta.
Image read_image_header(const std::string& path);

// Writes an EXR (half or float) or PNG (u8/u16; values are written as given, no encoding).
void write_image(const std::string& path, const Image& img, const WriteOptions& opt = {});

// The light-independent term of a fit or pack (emissive.exr: channels R G B, W×H), as W·H·3
// interleaved floats; zeros when the file does not exist. Error BadInput naming the file for
// another size or missing channels.
std::vector<float> read_emissive(const std::string& path, int width, int height);

// sRGB transfer (IEC 61966-2-1) for previews.
float linear_to_srgb(float v);
float srgb_to_linear(float v);
// Writes an 8-bit sRGB PNG preview of the first three channels (clamped to [0,1]).
void write_preview_png(const std::string& path, const Image& img, float exposure = 1.0f);

}  // namespace pano
