// Fuzz target: the occluder proxy reader (occluders.bin: blob.hpp's zstd frames, then
// meshoptimizer's vertex and index decoders and read_occluders' checks). The input is the file.
// Any input: a proxy whose indices, materials and masks are in range, or pano::Error. A proxy
// whose arrays declare more than 256 MB decoded is only read to its header.
#include "fuzz_file.hpp"
#include "panorelight/bake/occluders.hpp"
#include "panorelight/core/blob.hpp"
#include "panorelight/core/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const std::string path = fuzz_write_file(data, size, "occluders.bin");
    if (path.empty()) return 0;
    const pano::Blob b = pano::Blob::read(path, "PANOOC01");
    if (b.decoded_bytes() > (uint64_t(256) << 20)) return 0;
    const pano::OccluderProxy p = pano::read_occluders(path);
    for (uint32_t i : p.indices)
      if (i >= p.positions.size()) __builtin_trap();
    for (size_t t = 0; t < p.masked_triangles(); ++t) {
      for (int k = 0; k < 3; ++k)
        if (p.masked_indices[t * 3 + size_t(k)] >= p.masked_vertices.size()) __builtin_trap();
      (void)p.masked_alpha(t, 0.25f, 0.25f);  // every mask and material it names exists
    }
  } catch (const pano::Error&) {
  }
  return 0;
}
