// The first OpenEXR header, walked without OpenEXR (exr_header.hpp). Layout (OpenEXR file
// layout document): magic 76 2f 31 01, a 4-byte version with flags, then attributes
// "name\0type\0" int32 size, value; an empty name ends the header. Little-endian throughout.
#include "exr_header.hpp"

#include <fstream>
#include <istream>
#include <streambuf>
#include <vector>

#include "panorelight/core/error.hpp"

namespace pano::exr {

namespace {

int32_t le32(const unsigned char* p) {
  return int32_t(uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 |
                 uint32_t(p[3]) << 24);
}

const char* compression_name(unsigned v) {
  static const char* names[] = {"none",  "rle", "zips", "zip",  "piz",
                                "pxr24", "b44", "b44a", "dwaa", "dwab"};
  return v < sizeof(names) / sizeof(names[0]) ? names[v] : "";
}

// chlist: { name\0, int32 pixelType (0 uint, 1 half, 2 float), uint8 pLinear, 3 reserved,
// int32 xSampling, int32 ySampling }*, \0.
void parse_channels(const std::vector<unsigned char>& v, Header& h, const std::string& file,
                    const std::string& what) {
  size_t p = 0;
  while (p < v.size() && v[p] != 0) {
    while (p < v.size() && v[p] != 0) ++p;  // the name
    if (p + 1 + 16 > v.size())
      throw_input(file, "{}corrupt EXR header: truncated channel list", what);
    const unsigned char* c = v.data() + p + 1;
    const int32_t type = le32(c), xs = le32(c + 8), ys = le32(c + 12);
    if (type < 0 || type > 2 || xs < 1 || ys < 1)
      throw_input(file, "{}corrupt EXR header: channel {} has type {}, sampling {}x{}", what,
                  h.channels, type, xs, ys);
    h.bytes_per_pixel += (type == 1 ? 2.0 : 4.0) / (double(xs) * double(ys));
    ++h.channels;
    p += 1 + 16;
  }
}

}  // namespace

Header read_header(std::istream& f, const std::string& file, const std::string& what) {
  Header h;
  unsigned char start[8];
  if (!f.read(reinterpret_cast<char*>(start), 8)) return h;
  if (!(start[0] == 0x76 && start[1] == 0x2f && start[2] == 0x31 && start[3] == 0x01)) return h;
  h.is_exr = true;
  h.deep = (start[5] & 0x08) != 0;  // bit 11
  f.seekg(0, std::ios::end);
  h.file_bytes = uint64_t(f.tellg());
  f.seekg(8);
  for (int attr = 0; attr < 100000; ++attr) {
    std::string name, type;
    char c;
    while (f.get(c) && c != 0 && name.size() < 256) name += c;
    if (!f) throw_input(file, "{}corrupt EXR header: truncated", what);
    if (name.empty()) return h;  // end of the header
    while (f.get(c) && c != 0 && type.size() < 256) type += c;
    unsigned char sz[4];
    if (!f || !f.read(reinterpret_cast<char*>(sz), 4))
      throw_input(file, "{}corrupt EXR header: truncated attribute '{}'", what, name);
    const int32_t size = le32(sz);
    const uint64_t pos = uint64_t(f.tellg());
    if (size < 0 || pos + uint64_t(size) > h.file_bytes)
      throw_input(file, "{}corrupt EXR header: attribute '{}' declares {} bytes, file has {}", what,
                  name, uint32_t(size), h.file_bytes - pos);
    const bool wanted =
        (name == "channels" && type == "chlist") || (name == "dataWindow" && type == "box2i") ||
        (name == "compression" && type == "compression") || (name == "envmap" && type == "envmap");
    if (!wanted) {
      f.seekg(std::streamoff(pos + uint64_t(size)));
      continue;
    }
    std::vector<unsigned char> v(static_cast<size_t>(size));
    if (!f.read(reinterpret_cast<char*>(v.data()), size))
      throw_input(file, "{}corrupt EXR header: truncated attribute '{}'", what, name);
    if (type == "string") {
      h.deep = h.deep || std::string(v.begin(), v.end()).rfind("deep", 0) == 0;
    } else if (type == "chlist") {
      parse_channels(v, h, file, what);
    } else if (type == "box2i") {
      if (v.size() != 16)
        throw_input(file, "{}corrupt EXR header: dataWindow is {} bytes", what, size);
      h.has_data_window = true;
      h.xmin = le32(&v[0]);
      h.ymin = le32(&v[4]);
      h.xmax = le32(&v[8]);
      h.ymax = le32(&v[12]);
    } else if (v.size() != 1) {
      throw_input(file, "{}corrupt EXR header: {} is {} bytes", what, name, size);
    } else if (type == "compression") {
      h.compression = compression_name(v[0]);
    } else {
      if (v[0] > 1) throw_input(file, "{}corrupt EXR header: envmap value {}", what, int(v[0]));
      h.envmap = v[0] == 1 ? "cube" : "latlong";
    }
  }
  throw_input(file, "{}corrupt EXR header: too many attributes", what);
}

Header read_header(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw_io(path, "cannot open");
  return read_header(f, path, "");
}

Header read_header(const unsigned char* data, size_t size, const std::string& file,
                   const std::string& what) {
  struct MemoryBuf : std::streambuf {
    MemoryBuf(const unsigned char* d, size_t n) {
      char* b = const_cast<char*>(reinterpret_cast<const char*>(d));  // read-only: get area
      setg(b, b, b + n);
    }
    pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode) override {
      char* base = dir == std::ios_base::beg   ? eback()
                   : dir == std::ios_base::cur ? gptr()
                                               : egptr();
      if (base + off < eback() || base + off > egptr()) return pos_type(off_type(-1));
      setg(eback(), base + off, egptr());
      return pos_type(gptr() - eback());
    }
    pos_type seekpos(pos_type p, std::ios_base::openmode m) override {
      return seekoff(off_type(p), std::ios_base::beg, m);
    }
  } buf(data, size);
  std::istream f(&buf);
  return read_header(f, file, what);
}

}  // namespace pano::exr
