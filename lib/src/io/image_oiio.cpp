// Bounded-memory pixel reads through OpenImageIO (image_oiio.hpp).
#include "image_oiio.hpp"

#include <algorithm>
#include <cctype>
#include <cstddef>

#include "exr_header.hpp"
#include "panorelight/core/error.hpp"

namespace pano::oiio {

namespace {

constexpr uint64_t kStripBytes = uint64_t(16) << 20;   // native bytes per strip read
constexpr uint64_t kProbeBytes = uint64_t(256) << 20;  // above: decode the last strip first

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// Rows per read: one row of tiles, or as many scanlines as fit in kStripBytes.
int strip_rows(const OIIO::ImageSpec& s) {
  if (s.tile_width > 0) return std::max(s.tile_height, 1);
  const uint64_t row_bytes = uint64_t(s.width) * s.pixel_bytes(true);
  return int(std::max<uint64_t>(1, kStripBytes / std::max<uint64_t>(row_bytes, 1)));
}

// Converts `rows` native rows (OIIO's native layout: channels interleaved, each in its own
// type when the file has per-channel types) to interleaved float.
bool convert_rows(const OIIO::ImageSpec& s, const std::byte* native, int rows, float* out) {
  const size_t nch = size_t(s.nchannels), W = size_t(s.width);
  if (s.channelformats.empty())
    return OIIO::convert_pixel_values(s.format, native, OIIO::TypeFloat, out,
                                      int(size_t(rows) * W * nch));
  const size_t pixel_bytes = s.pixel_bytes(true);
  size_t offset = 0;
  for (size_t c = 0; c < nch; ++c) {
    const OIIO::TypeDesc f = s.channelformats[c];
    if (!OIIO::convert_image(1, s.width, rows, 1, native + offset, f, OIIO::stride_t(pixel_bytes),
                             OIIO::stride_t(W * pixel_bytes), OIIO::AutoStride, out + c,
                             OIIO::TypeFloat, OIIO::stride_t(nch * sizeof(float)),
                             OIIO::stride_t(W * nch * sizeof(float)), OIIO::AutoStride))
      return false;
    offset += f.size();
  }
  return true;
}

// Reads rows [y0, y1) (data-window coordinates; y0 on a strip boundary) of every channel as
// float into `dst`, a strip at a time; false on a read failure.
bool read_rows(OIIO::ImageInput& in, int y0, int y1, std::vector<std::byte>& strip, float* dst) {
  const OIIO::ImageSpec& s = in.spec();
  const size_t W = size_t(s.width), nch = size_t(s.nchannels);
  const int step = strip_rows(s);
  const bool in_place = s.channelformats.empty() && s.format == OIIO::TypeFloat;
  for (int y = y0; y < y1; y += step) {
    const int ye = std::min(y1, y + step), rows = ye - y;
    float* out = dst + size_t(y - y0) * W * nch;
    void* buf = out;  // the file's own type: OIIO reads straight into place
    if (!in_place) {
      strip.resize(size_t(rows) * W * s.pixel_bytes(true));
      buf = strip.data();
    }
    const bool ok = s.tile_width > 0
                        ? in.read_tiles(0, 0, s.x, s.x + s.width, y, ye, s.z, s.z + 1, 0,
                                        s.nchannels, OIIO::TypeUnknown, buf)
                        : in.read_scanlines(0, 0, y, ye, 0, 0, s.nchannels, OIIO::TypeUnknown, buf);
    if (!ok || (!in_place && !convert_rows(s, strip.data(), rows, out))) return false;
  }
  return true;
}

[[noreturn]] void throw_read(OIIO::ImageInput& in, const std::string& file,
                             const std::string& what) {
  std::string err = in.geterror();
  std::replace(err.begin(), err.end(), '\n', ' ');  // OIIO joins several messages by newlines
  throw_input(file, "{}corrupt image: {}", what, err.empty() ? "read failed" : err);
}

}  // namespace

double max_compression_ratio(const std::string& format_name, const std::string& compression) {
  if (lower(format_name) == "openexr") {
    std::string c = lower(compression);
    c = c.substr(0, c.find(':'));  // "dwaa:45", "zip:4"
    if (c == "none") return 1;
    if (c == "rle") return 64;
    if (c == "zip" || c == "zips" || c == "piz") return 1100;
    if (c == "pxr24") return 1400;
    if (c == "b44" || c == "b44a") return 16;
    return 65536;
  }
  const std::string f = lower(format_name);
  if (f == "png") return 65536;
  if (f == "hdr" || f == "targa") return 4096;
  return double(1 << 20);
}

void check_declared_bytes(const std::string& file, const std::string& what, int64_t width,
                          int64_t height, int channels, double raw_bytes, uint64_t file_bytes,
                          const std::string& format_name, const std::string& compression) {
  const double ratio = max_compression_ratio(format_name, compression);
  const double limit = double(file_bytes) * ratio;
  if (raw_bytes <= limit) return;
  std::string how = format_name;
  if (lower(format_name) == "openexr") how += ", " + (compression.empty() ? "none" : compression);
  throw_input(file,
              "{}declares {}x{} pixels x {} channels ({:.0f} bytes) but a {}-byte file ({}) "
              "holds at most {:.0f} ({:.0f} per byte)",
              what, width, height, channels, raw_bytes, file_bytes, how, limit, ratio);
}

void check_declared_size(OIIO::ImageInput& in, uint64_t file_bytes, const std::string& file,
                         const std::string& what) {
  const OIIO::ImageSpec& s = in.spec();
  if (s.width <= 0 || s.height <= 0 || s.nchannels <= 0 || s.depth != 1)
    throw_input(file, "{}unsupported image dimensions {}x{}x{}, {} channels", what, s.width,
                s.height, s.depth, s.nchannels);
  const double raw = double(s.width) * double(s.height) * double(s.pixel_bytes(true));
  // OpenEXR: checked from the header walk before opening (check_exr_header / _bytes), which
  // counts subsampled channels as stored; OIIO's native size counts them at full resolution.
  if (std::string(in.format_name()) != "openexr")
    check_declared_bytes(file, what, s.width, s.height, s.nchannels, raw, file_bytes,
                         std::string(in.format_name()), "");
  if (s.tile_width > 0) {
    const double tile = double(s.tile_width) * double(std::max(s.tile_height, 1)) *
                        double(std::max(s.tile_depth, 1)) * double(s.pixel_bytes(true));
    if (tile > std::max(raw, double(kStripBytes)))
      throw_input(file, "{}tile {}x{} is larger than the image and 16 MiB", what, s.tile_width,
                  s.tile_height);
  }
}

std::vector<float> read_pixels(OIIO::ImageInput& in, const std::string& file,
                               const std::string& what) {
  const OIIO::ImageSpec& s = in.spec();
  const size_t n = size_t(s.width) * size_t(s.height) * size_t(s.nchannels);
  const int y_end = s.y + s.height;
  std::vector<std::byte> strip;
  if (n * sizeof(float) > kProbeBytes) {  // the last strip first
    const int step = strip_rows(s), y_last = s.y + (s.height - 1) / step * step;
    std::vector<float> last(size_t(y_end - y_last) * size_t(s.width) * size_t(s.nchannels));
    if (!read_rows(in, y_last, y_end, strip, last.data())) throw_read(in, file, what);
  }
  std::vector<float> px(n);
  if (!read_rows(in, s.y, y_end, strip, px.data())) throw_read(in, file, what);
  return px;
}

namespace {

void check_exr(const exr::Header& h, const std::string& file, const std::string& what) {
  if (!h.is_exr || h.deep || !h.has_data_window) return;
  const int64_t w = int64_t(h.xmax) - h.xmin + 1, ht = int64_t(h.ymax) - h.ymin + 1;
  if (w <= 0 || ht <= 0)
    throw_input(file, "{}corrupt EXR header: dataWindow ({}, {}) - ({}, {}) is empty", what, h.xmin,
                h.ymin, h.xmax, h.ymax);
  check_declared_bytes(file, what, w, ht, h.channels, double(w) * double(ht) * h.bytes_per_pixel,
                       h.file_bytes, "openexr", h.compression);
}

}  // namespace

void check_exr_header(const std::string& path) {
  check_exr(exr::read_header(path), path, "");
}

void check_exr_bytes(const unsigned char* data, size_t size, const std::string& file,
                     const std::string& what) {
  check_exr(exr::read_header(data, size, file, what), file, what);
}

}  // namespace pano::oiio
