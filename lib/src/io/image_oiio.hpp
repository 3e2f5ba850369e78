// panorelight — reading pixels through OpenImageIO with bounded memory, shared by image.cpp
// and gltf_material.cpp. Not a public header.
//
// Two things OIIO 2.4 does not guard against (both found by fuzz_artifacts):
// - A header may declare any size: a 2 KB EXR saying 3801104x8 made us allocate its pixels
//   before the read failed. check_declared_size refuses a declared size the file's bytes
//   cannot hold in its compression, before anything is allocated (for OpenEXR, image.cpp
//   applies the rule to exr_header.hpp's walk before OIIO even opens the file).
// - ImageInput::read_image/read_scanlines, asked for another pixel type than the file's,
//   convert through a buffer of max(256, 64 MiB / row) rows of the file's width whatever the
//   image's height (imageinput.cpp), so that 8-row image made it allocate 3.9 GB.
//   read_pixels reads native rows in strips of at most 16 MiB and converts them itself (OIIO's
//   own convert functions: the same values as OIIO's conversion path).
#pragma once
#include <OpenImageIO/imageio.h>

#include <cstdint>
#include <string>
#include <vector>

namespace pano::oiio {

// Upper bound on uncompressed bytes per stored byte for a file of OIIO format `format_name`
// and, for OpenEXR, `compression` (OIIO's / OpenEXR's name, any ":level" suffix ignored):
// none 1, rle 64 (a 128-byte run in 2 bytes), zip / zips / piz 1100 (deflate's 1032; PIZ's
// Huffman run codes ~450), pxr24 1400 (deflate after 32 → 24 bits), b44 / b44a 16 (float
// channels are stored raw; a flat half block is 3 bytes for 32), dwaa / dwab and any other
// 65536 (a zlib'd DC value and an end-of-block code per 8x8 block of halves: ~33000). PNG:
// 65536 (deflate 1032 x the expansion of 1-bit palette indices to RGBA8, 32). HDR, Targa:
// 4096 (RGBE and Targa RLE: ≤ 256 with their expansion to float or RGBA). Other formats,
// JPEG among them (arithmetic-coded JPEG has no useful bound): 1 << 20.
double max_compression_ratio(const std::string& format_name, const std::string& compression);

// Throws Error BadInput naming `file` ("<what>declares WxH pixels x C channels (N bytes) but
// a B-byte file (<format>, <compression>) holds at most M") when raw_bytes exceed
// file_bytes x max_compression_ratio.
void check_declared_bytes(const std::string& file, const std::string& what, int64_t width,
                          int64_t height, int channels, double raw_bytes, uint64_t file_bytes,
                          const std::string& format_name, const std::string& compression);

// The same rule for an opened image other than OpenEXR (its native pixel bytes; OpenEXR files
// are checked from their header before opening, below), and: the image must be 2-D, and a
// tile no larger than both the image and 16 MiB.
void check_declared_size(OIIO::ImageInput& in, uint64_t file_bytes, const std::string& file,
                         const std::string& what = "");

// For an OpenEXR file (else nothing): walks its first header (exr_header.hpp) and applies
// check_declared_bytes to its data window and channels. Call before OIIO or OpenEXR opens the
// file: OpenEXR allocates line buffers for the declared width when it opens one.
void check_exr_header(const std::string& path);
// The same for an image in memory (a glTF texture); errors name `file`, prefixed by `what`.
void check_exr_bytes(const unsigned char* data, size_t size, const std::string& file,
                     const std::string& what);

// Reads every channel of subimage 0 as float, interleaved, row 0 at the top of the data
// window: width x height x nchannels values. Images of more than 256 MiB decode their last
// strip before the whole buffer is allocated, so a truncated or corrupt file fails first.
// Throws Error BadInput naming `file` ("<what>corrupt image: ...") on a read failure.
std::vector<float> read_pixels(OIIO::ImageInput& in, const std::string& file,
                               const std::string& what = "");

}  // namespace pano::oiio
