// panorelight — the first header of an OpenEXR file, walked without OpenEXR, shared by
// image.cpp (checks before OpenImageIO opens the file) and cubemap.cpp (the envmap
// attribute). Not a public header.
//
// OpenEXR 3.1 trusts a header too far for files from many hands (both found by fuzzing):
// it allocates each attribute's declared size before reading it (a corrupt size: gigabytes
// cleared), and opening a scan-line file allocates line buffers for the declared width (a
// 2 KB file declaring 3801104 pixels a row: 243 MB per buffer, seconds per open). This walk
// bounds every attribute by the file and reports what the size check needs.
#pragma once
#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <string>

namespace pano::exr {

// Of a multi-part file, the first part's.
struct Header {
  bool is_exr = false;  // the file starts with OpenEXR's magic number
  bool deep = false;    // bit 11 or a "deep..." type: sample counts, no fixed size
  bool has_data_window = false;
  int32_t xmin = 0, ymin = 0, xmax = -1, ymax = -1;  // dataWindow (inclusive)
  double bytes_per_pixel = 0;                        // Σ channel bytes / (xSampling · ySampling)
  int channels = 0;
  std::string compression;  // "none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a",
                            // "dwaa", "dwab"; "" when absent or unknown
  std::string envmap;       // "latlong", "cube", or "" (no envmap attribute)
  uint64_t file_bytes = 0;
};

// Reads the header of `path` (no pixel data). A file that is not OpenEXR gives is_exr = false.
// Throws Error BadInput naming the file ("corrupt EXR header: ...") when an attribute is
// truncated or declares more bytes than the file has left, or a known attribute has the
// wrong size or value; Error IO when the file cannot be opened.
Header read_header(const std::string& path);
// The same over an open stream or bytes in memory (a glTF texture): errors name `file`,
// their message prefixed by `what`.
Header read_header(std::istream& in, const std::string& file, const std::string& what);
Header read_header(const unsigned char* data, size_t size, const std::string& file,
                   const std::string& what);

}  // namespace pano::exr
