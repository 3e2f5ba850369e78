// pano-scenegen — writes the project's glTF 2.0 scenes, deterministically (same arguments ->
// same bytes). One subcommand per scene; all the work is in scenes.hpp.
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "cli.hpp"
#include "panorelight/core/error.hpp"
#include "scenes.hpp"

namespace {

using scenegen::dvec3;

// "x,y,z" (or a single "a" = a,a,a when `allow_scalar`), finite numbers.
dvec3 parse_triple(const std::string& s, const char* what, bool allow_scalar) {
  double v[3];
  size_t pos = 0;
  int n = 0;
  std::string rest = s;
  while (n < 3) {
    size_t comma = rest.find(',');
    std::string item = rest.substr(0, comma);
    try {
      v[n] = std::stod(item, &pos);
    } catch (const std::exception&) {
      pano::throw_usage("{}: '{}' is not a number list x,y,z", what, s);
    }
    if (pos != item.size() || !std::isfinite(v[n]))
      pano::throw_usage("{}: '{}' is not a number list x,y,z", what, s);
    ++n;
    if (comma == std::string::npos) break;
    rest = rest.substr(comma + 1);
    if (n == 3) pano::throw_usage("{}: '{}' has more than three numbers", what, s);
  }
  if (n == 1 && allow_scalar) return dvec3(v[0]);
  if (n != 3) pano::throw_usage("{}: '{}' needs three numbers x,y,z", what, s);
  return dvec3(v[0], v[1], v[2]);
}

std::optional<dvec3> parse_camera(const std::string& s) {
  if (s.empty()) return std::nullopt;
  return parse_triple(s, "--camera", false);
}

struct SurfaceArgs {
  std::string albedo = "0.8";
  double roughness = 1.0, metallic = 0.0;
  bool lambert = false;
  void add(CLI::App* app, const std::string& prefix, const std::string& what) {
    app->add_option("--" + prefix + "albedo", albedo, what + " base colour: a or r,g,b (linear)");
    app->add_option("--" + prefix + "roughness", roughness, what + " roughness");
    app->add_option("--" + prefix + "metallic", metallic, what + " metallic");
    app->add_flag("--" + prefix + "lambert", lambert,
                  what + ": pure Lambert (KHR_materials_specular specularFactor 0)");
  }
  scenegen::SurfaceOptions get(const std::string& prefix) const {
    scenegen::SurfaceOptions s;
    s.albedo = parse_triple(albedo, ("--" + prefix + "albedo").c_str(), true);
    s.roughness = roughness;
    s.metallic = metallic;
    s.lambert = lambert;
    return s;
  }
};

}  // namespace

int main(int argc, char** argv) {
  pano::Cli cli("pano-scenegen", "Write the project's glTF 2.0 scenes (deterministic)");
  cli.app.require_subcommand(1, 1);
  // attic
  auto* attic = cli.app.add_subcommand(
      "attic",
      "The default scene: an attic room with furniture, textures, glossy, metallic, "
      "emissive and alpha-masked materials; camera 'viewpoint' at 0,1.6,0.8");
  std::string attic_out = "attic.gltf";
  attic->add_option("-o,--output", attic_out, "Output .gltf (+ .bin, textures/) or .glb");

  // large
  auto* large = cli.app.add_subcommand(
      "large", "Benchmark scene: colonnade hall, displaced statues, terrain (>= N triangles)");
  scenegen::LargeOptions lo;
  lo.out = "large.glb";
  large->add_option("-o,--output", lo.out, "Output .gltf or .glb");
  large->add_option("--triangles", lo.triangles, "Triangle budget N (at least N are written)");

  // courtyard
  auto* courtyard = cli.app.add_subcommand(
      "courtyard",
      "Outdoor scene: a walled court with halls on platforms, colonnades, tiled hipped and "
      "gabled roofs, a gate, bronzes and alpha-masked trees (>= N triangles); camera "
      "'viewpoint' at 4,1.6,1");
  scenegen::CourtyardOptions co;
  co.out = "courtyard.glb";
  courtyard->add_option("-o,--output", co.out, "Output .gltf or .glb");
  courtyard->add_option("--triangles", co.triangles,
                        "Triangle budget N (at least N are written; roof tiles take the rest)");
  courtyard->add_option("--trees", co.trees, "Trees in the court (0..8)");
  courtyard->add_option("--leaves", co.leaves, "Alpha-masked leaf cards per tree");
  courtyard->add_option("--seed", co.seed, "Seed of the trees' jitter, branches and leaves");

  // sphere
  auto* sphere = cli.app.add_subcommand(
      "sphere", "UV sphere (poles on +-Y), smooth analytic normals; 2*S*(S/2-1) triangles");
  scenegen::SphereOptions so;
  std::string sphere_out = "sphere.gltf", sphere_centre = "0,0,0", sphere_camera;
  SurfaceArgs sphere_surf;
  sphere->add_option("-o,--output", sphere_out, "Output .gltf or .glb");
  sphere->add_option("--radius", so.radius, "Radius (m)");
  sphere->add_option("--center", sphere_centre, "Centre x,y,z");
  sphere->add_option("--segments", so.segments, "Segments S around (even, >= 4); S/2 rings");
  sphere_surf.add(sphere, "", "Sphere");
  sphere->add_option("--camera", sphere_camera, "Camera node 'viewpoint' at x,y,z (empty = none)");

  // sphere-plane
  auto* sp = cli.app.add_subcommand(
      "sphere-plane", "A sphere above a square plane (normal +Y), for closed-form shadows");
  scenegen::SpherePlaneOptions spo;
  std::string sp_out = "sphere-plane.gltf", sp_centre = "0,2,0", sp_camera;
  SurfaceArgs sp_surf, sp_plane;
  sp->add_option("-o,--output", sp_out, "Output .gltf or .glb");
  sp->add_option("--radius", spo.radius, "Sphere radius (m)");
  sp->add_option("--center", sp_centre, "Sphere centre x,y,z");
  sp->add_option("--segments", spo.segments, "Sphere segments S (even, >= 4)");
  sp->add_option("--plane-size", spo.plane_size, "Plane side (m), centred under the sphere");
  sp->add_option("--plane-height", spo.plane_height, "Plane y (m)");
  sp_surf.add(sp, "", "Sphere");
  sp_plane.add(sp, "plane-", "Plane");
  sp->add_option("--camera", sp_camera, "Camera node 'viewpoint' at x,y,z (empty = none)");

  // box
  auto* box = cli.app.add_subcommand(
      "box", "Closed box room (inward-facing walls) around the eye, for point-light tests");
  scenegen::BoxOptions bo;
  std::string box_out = "box.gltf", box_size = "4,3,4", box_centre = "0,1.5,0", box_camera;
  SurfaceArgs box_surf;
  box->add_option("-o,--output", box_out, "Output .gltf or .glb");
  box->add_option("--size", box_size, "Box size x,y,z (m)");
  box->add_option("--center", box_centre, "Box centre x,y,z");
  box_surf.add(box, "", "Walls");
  box->add_option("--camera", box_camera,
                  "Camera node 'viewpoint' at x,y,z, inside the box (empty = none)");

  // quad
  auto* quad = cli.app.add_subcommand(
      "quad", "A single quad; optional checker texture and alpha-mask disc with known values");
  scenegen::QuadOptions qo;
  std::string quad_out = "quad.gltf", quad_centre = "0,0,0", quad_camera;
  SurfaceArgs quad_surf;
  quad->add_option("-o,--output", quad_out, "Output .gltf or .glb");
  quad->add_option("--center", quad_centre, "Quad centre x,y,z");
  quad->add_option("--width", qo.width, "Width along the quad's right axis (m)");
  quad->add_option("--height", qo.height, "Height along the quad's up axis (m)");
  quad->add_option("--normal", qo.normal, "Facing: +x -x +y -y +z -z")
      ->check(CLI::IsMember({"+x", "-x", "+y", "-y", "+z", "-z"}));
  quad_surf.add(quad, "", "Quad");
  quad->add_flag("--texture", qo.texture,
                 "Base colour checker: sRGB 255 where i+j even, 64 where odd (linear 1, "
                 "0.0512695), times the albedo");
  quad->add_option("--checks", qo.checks, "Checker squares per side");
  quad->add_option("--texture-size", qo.texture_size, "Texture size (pixels, square)");
  quad->add_flag("--alpha-mask", qo.alpha_mask,
                 "Alpha disc of radius 0.4 (UV) centred on the quad, alphaMode MASK, cutoff 0.5");
  quad->add_flag("--double-sided", qo.double_sided, "doubleSided material");
  quad->add_option("--camera", quad_camera, "Camera node 'viewpoint' at x,y,z (empty = none)");

  return cli.run(argc, argv, [&] {
    size_t tris = 0;
    std::string path;
    if (attic->parsed()) {
      tris = scenegen::write_attic({attic_out});
      path = attic_out;
    } else if (large->parsed()) {
      tris = scenegen::write_large(lo);
      path = lo.out;
    } else if (courtyard->parsed()) {
      tris = scenegen::write_courtyard(co);
      path = co.out;
    } else if (sphere->parsed()) {
      so.out = path = sphere_out;
      so.centre = parse_triple(sphere_centre, "--center", false);
      so.surface = sphere_surf.get("");
      so.camera = parse_camera(sphere_camera);
      tris = scenegen::write_sphere(so);
    } else if (sp->parsed()) {
      spo.out = path = sp_out;
      spo.centre = parse_triple(sp_centre, "--center", false);
      spo.surface = sp_surf.get("");
      spo.plane_surface = sp_plane.get("plane-");
      spo.camera = parse_camera(sp_camera);
      tris = scenegen::write_sphere_plane(spo);
    } else if (box->parsed()) {
      bo.out = path = box_out;
      bo.size = parse_triple(box_size, "--size", false);
      bo.centre = parse_triple(box_centre, "--center", false);
      bo.surface = box_surf.get("");
      bo.camera = parse_camera(box_camera);
      tris = scenegen::write_box(bo);
    } else if (quad->parsed()) {
      qo.out = path = quad_out;
      qo.centre = parse_triple(quad_centre, "--center", false);
      qo.surface = quad_surf.get("");
      qo.camera = parse_camera(quad_camera);
      tris = scenegen::write_quad(qo);
    }
    cli.info(path + ": " + std::to_string(tris) + " triangles");
  });
}
