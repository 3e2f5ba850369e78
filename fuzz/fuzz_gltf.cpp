// Fuzz target: the glTF loader (scene.hpp) on .gltf and .glb bytes. Any input must load or
// throw pano::Error - never crash, hang, or allocate without bound.
#include <cstddef>
#include <cstdint>

#include "fuzz_file.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/scene/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  bool glb = size >= 4 && data[0] == 'g' && data[1] == 'l' && data[2] == 'T' && data[3] == 'F';
  std::string path = fuzz_write_file(data, size, glb ? "in.glb" : "in.gltf");
  if (path.empty()) return 0;
  pano::LoadOptions opt;
  opt.max_elements = 1u << 20;  // keep fuzzing memory bounded
  try {
    pano::Scene s = pano::load_scene(path, opt);
    if (s.triangles.size() != s.triangle_material.size()) __builtin_trap();
    for (const auto& t : s.triangles)
      if (t.x >= s.positions.size() || t.y >= s.positions.size() || t.z >= s.positions.size())
        __builtin_trap();
  } catch (const pano::Error&) {
  }
  return 0;
}
