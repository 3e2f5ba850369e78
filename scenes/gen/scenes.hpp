// pano-scenegen — the project's generated scenes. Each function writes one glTF 2.0 file
// (.gltf + .bin + textures, or .glb) atomically and returns its triangle count; same options
// -> same bytes. World frame: glTF's (right-handed, +Y up, metres). Cameras are nodes named
// "viewpoint" (the pipeline's default eye). Errors: pano::Error Usage for bad options, IO
// for unwritable outputs.
#pragma once
#include <glm/vec3.hpp>

#include <cstdint>
#include <optional>
#include <string>

namespace scenegen {

using glm::dvec3;

struct SurfaceOptions {
  dvec3 albedo{0.8, 0.8, 0.8};  // baseColorFactor RGB (linear)
  double roughness = 1.0, metallic = 0.0;
  // KHR_materials_specular specularFactor = 0: no specular lobe at all, a pure Lambertian
  // BRDF albedo/pi (a glTF dielectric with roughness 1 still has GGX with F0 = 0.04).
  bool lambert = false;
};

struct SphereOptions {
  std::string out;
  double radius = 1.0;
  dvec3 centre{0, 0, 0};
  int segments = 64;  // around; segments/2 rings; 2*S*(S/2-1) triangles
  SurfaceOptions surface;
  std::optional<dvec3> camera;
};

struct SpherePlaneOptions {
  std::string out;
  double radius = 1.0;
  dvec3 centre{0, 2, 0};
  int segments = 64;
  SurfaceOptions surface;        // the sphere
  SurfaceOptions plane_surface;  // the plane
  double plane_size = 20.0;      // square side, centred below the sphere's centre (x, z)
  double plane_height = 0.0;     // y of the plane (normal +Y)
  std::optional<dvec3> camera;
};

struct BoxOptions {
  std::string out;
  dvec3 size{4, 3, 4};
  dvec3 centre{0, 1.5, 0};
  SurfaceOptions surface;
  std::optional<dvec3> camera;
};

struct QuadOptions {
  std::string out;
  dvec3 centre{0, 0, 0};
  double width = 2.0, height = 2.0;
  std::string normal = "+z";  // facing: +x -x +y -y +z -z
  SurfaceOptions surface;
  bool texture = false;     // base colour checker (see quad_checker_srgb)
  int checks = 8;           // checker squares per side
  int texture_size = 64;    // texture width = height, pixels
  bool alpha_mask = false;  // alpha disc, alphaMode MASK, cutoff 0.5
  bool double_sided = false;
  std::optional<dvec3> camera;
};

// The quad's checker: square (i, j) (i along u, j along v, from the top-left) has sRGB byte
// value 255 (linear 1.0) when i + j is even, else 64 (linear 0.0512695), in R, G and B.
// The alpha disc: alpha 255 where (u-0.5)^2 + (v-0.5)^2 < 0.4^2 at the texel centre, else 0.
inline constexpr int kQuadCheckerEven = 255, kQuadCheckerOdd = 64;
inline constexpr double kQuadDiscRadius = 0.4;

struct AtticOptions {
  std::string out;
};

struct LargeOptions {
  std::string out;
  long triangles = 600000;  // at least this many
};

// The outdoor courtyard (courtyard.cpp): halls, colonnades, tiled roofs, a gate, paving,
// bronzes and alpha-masked trees; the roof tiles' rows are sized so that the scene has at
// least `triangles` triangles. Camera 'viewpoint' at (4, 1.6, 1) in the court.
struct CourtyardOptions {
  std::string out;
  long triangles = 500000;  // at least this many
  int trees = 4;            // 0..8 trees in the court
  int leaves = 1500;        // leaf cards per tree
  uint32_t seed = 1;        // tree jitter, branches and leaf cards
};

size_t write_sphere(const SphereOptions& o);
size_t write_sphere_plane(const SpherePlaneOptions& o);
size_t write_box(const BoxOptions& o);
size_t write_quad(const QuadOptions& o);
size_t write_attic(const AtticOptions& o);
size_t write_large(const LargeOptions& o);
size_t write_courtyard(const CourtyardOptions& o);

}  // namespace scenegen
