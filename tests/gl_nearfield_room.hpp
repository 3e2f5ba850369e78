// A baked room for the near-field GL tests (test_gl_nearfield.cpp, test_gl_cli.cpp): two
// bounces, 256x128 equirect; a floating slab (hard shadows), a ball by a wall (cache samples the
// eye cannot see), a glossy metal back wall (the BRDF's specular lobe).
#pragma once
#include <filesystem>
#include <fstream>
#include <string>

#include "bake_testscenes.hpp"
#include "panorelight/bake/bake.hpp"
#include "panorelight/core/progress.hpp"
#include "testutil.hpp"

namespace gltest {

inline pano::Scene nearfield_room_scene() {
  using namespace pano;
  using namespace pano::test;
  Scene s;
  const uint32_t m = add_material(s, lambert(glm::vec3(0.6f, 0.5f, 0.4f), true));
  Material metal = lambert(glm::vec3(0.9f, 0.7f, 0.5f), true);
  metal.metallic_factor = 1.0f;
  metal.roughness_factor = 0.35f;
  const uint32_t g = add_material(s, metal);
  add_quad(s, {-2, 0, 2}, {4, 0, 0}, {0, 0, -4}, m);  // floor
  add_quad(s, {-2, 3, -2}, {4, 0, 0}, {0, 0, 4}, m);  // ceiling
  add_quad(s, {-2, 0, -2}, {4, 0, 0}, {0, 3, 0}, g);  // back wall: glossy metal
  add_quad(s, {2, 0, 2}, {-4, 0, 0}, {0, 3, 0}, m);
  add_quad(s, {-2, 0, 2}, {0, 0, -4}, {0, 3, 0}, m);
  add_quad(s, {2, 0, -2}, {0, 0, 4}, {0, 3, 0}, m);
  add_quad(s, {-0.3f, 1.0f, 0.3f}, {0.8f, 0, 0}, {0, 0, -0.8f}, m);  // a floating slab
  add_sphere(s, {1.2f, 0.5f, -1.2f}, 0.4f, 12, 24, m);               // a ball by the wall
  finish(s, "gl-nearfield-room");
  return s;
}

// Bakes the room once per process into a temporary folder; returns the folder (OUT, with
// OUT/bake/pointlight.bin).
inline const std::string& nearfield_room() {
  static std::string dir;
  if (!dir.empty()) return dir;
  dir = pano::test::temp_dir("gl-nearfield-room");
  std::filesystem::create_directories(dir);
  pano::BakeOptions o;
  o.pano.mapping = pano::Mapping::Equirect;
  o.pano.width = 256;
  o.pano.height = 128;
  o.grid = "latlong:2x4";
  o.eye = glm::dvec3(-1.1, 1.6, 1.2);
  o.write_ref = false;
  o.gi.bounces = 2;
  pano::Progress p;
  pano::bake_scene(nearfield_room_scene(), "room.gltf", dir + "/bake", o, "pano-bake", p, nullptr);
  return dir;
}

}  // namespace gltest
