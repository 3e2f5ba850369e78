// Fuzz target: artifact readers - the bake manifest (JSON), EXR images with pano metadata,
// environment maps (load_env: OIIO, then OpenEXR's own header reader for the envmap
// attribute, then the layout's size rules), the point-light model (pointlight.bin: blob.hpp's
// zstd frames, then read_pointlight's checks) and the vis basis's direct part (direct.bin,
// read_direct_visibility). The first byte selects the reader (bit 0: manifest; else bit 1:
// environment; else bit 2: point-light model; else bit 3: direct visibility; else image); the
// rest is the file. Any input: a value or pano::Error. A model whose arrays declare more than 256
// MB decoded is only read to its header (the reader allows 4 GiB an array; the fuzzer 2 GB).
#include <filesystem>

#include "fuzz_file.hpp"
#include "panorelight/bake/manifest.hpp"
#include "panorelight/core/blob.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/fit/direct_vis.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/envmap.hpp"
#include "panorelight/relight/pointlight.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  try {
    if (data[0] & 1) {
      std::string path = fuzz_write_file(data + 1, size - 1, "manifest.json");
      if (path.empty()) return 0;
      pano::BakeManifest m = pano::read_manifest(std::filesystem::path(path).parent_path());
      if (m.grid.dirs.size() != m.grid.weights.size()) __builtin_trap();
    } else if (data[0] & 2) {
      std::string path = fuzz_write_file(data + 1, size - 1, "env.exr");
      if (path.empty()) return 0;
      pano::EnvCoeffs e = pano::load_env(path, 9);
      if (e.e.size() != 27) __builtin_trap();
    } else if (data[0] & 4) {
      std::string path = fuzz_write_file(data + 1, size - 1, "pointlight.bin");
      if (path.empty()) return 0;
      const pano::Blob b = pano::Blob::read(path, "PANOPL02");
      if (b.decoded_bytes() <= (uint64_t(256) << 20)) {
        pano::PointLightMaps m = pano::read_pointlight(path);
        if (m.pos.size() != m.count()) __builtin_trap();
      }
    } else if (data[0] & 8) {
      std::string path = fuzz_write_file(data + 1, size - 1, "direct.bin");
      if (path.empty()) return 0;
      const pano::Blob b = pano::Blob::read(path, "PANOVS01");
      if (b.decoded_bytes() <= (uint64_t(256) << 20)) {
        pano::DirectVisibility d = pano::read_direct_visibility(path);
        if (d.bits.size() != d.count() * d.bytes_per_pixel || d.v.size() != d.count())
          __builtin_trap();
      }
    } else {
      std::string path = fuzz_write_file(data + 1, size - 1, "image.exr");
      if (path.empty()) return 0;
      pano::Image img = pano::read_image(path);
      if (img.data.size() != img.npixels() * img.channels.size()) __builtin_trap();
    }
  } catch (const pano::Error&) {
  }
  return 0;
}
