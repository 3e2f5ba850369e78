// pano-scenegen — small analytic scenes for tests: sphere, sphere-plane, box, quad.
#include <cmath>

#include "gltf_writer.hpp"
#include "materials.hpp"
#include "panorelight/core/error.hpp"
#include "scenes.hpp"

namespace scenegen {

namespace {

json vec_json(dvec3 v) {
  return json::array({v.x, v.y, v.z});
}

json surface_json(const SurfaceOptions& s) {
  return json{{"albedo", vec_json(s.albedo)},
              {"roughness", s.roughness},
              {"metallic", s.metallic},
              {"lambert", s.lambert}};
}

void finish(GltfWriter& w, const std::string& kind, json params,
            const std::optional<dvec3>& camera) {
  if (camera) {
    w.add_camera_node("viewpoint", *camera);
    params["camera"] = vec_json(*camera);
  }
  w.set_extras(scene_extras(kind, std::move(params)));
  w.write();
}

void check_positive(double v, const char* what) {
  if (!(v > 0.0 && std::isfinite(v))) pano::throw_usage("{} must be a positive number", what);
}

}  // namespace

size_t write_sphere(const SphereOptions& o) {
  check_positive(o.radius, "--radius");
  check_segments(o.segments);
  check_surface(o.surface, "sphere");
  GltfWriter w(o.out);
  Mesh m;
  m.uv_sphere(o.centre, o.radius, o.segments);
  int mat = w.add_material(surface_material("sphere", o.surface));
  w.add_node(json{{"name", "sphere"}, {"mesh", w.add_mesh("sphere", {{&m, mat}})}});
  finish(w, "sphere",
         json{{"radius", o.radius},
              {"centre", vec_json(o.centre)},
              {"segments", o.segments},
              {"surface", surface_json(o.surface)}},
         o.camera);
  return w.triangle_count();
}

size_t write_sphere_plane(const SpherePlaneOptions& o) {
  check_positive(o.radius, "--radius");
  check_positive(o.plane_size, "--plane-size");
  check_segments(o.segments);
  check_surface(o.surface, "sphere");
  check_surface(o.plane_surface, "plane");
  if (!std::isfinite(o.plane_height)) pano::throw_usage("--plane-height must be finite");
  if (!(o.centre.y - o.radius > o.plane_height))
    pano::throw_usage("the sphere must lie above the plane (centre y - radius > plane height)");
  GltfWriter w(o.out);
  Mesh sphere, plane;
  sphere.uv_sphere(o.centre, o.radius, o.segments);
  const double h = o.plane_size / 2, y = o.plane_height, cx = o.centre.x, cz = o.centre.z;
  plane.quad_metric({cx - h, y, cz + h}, {cx + h, y, cz + h}, {cx + h, y, cz - h},
                    {cx - h, y, cz - h}, o.plane_size);
  int ms = w.add_material(surface_material("sphere", o.surface));
  int mp = w.add_material(surface_material("plane", o.plane_surface));
  w.add_node(json{{"name", "sphere"}, {"mesh", w.add_mesh("sphere", {{&sphere, ms}})}});
  w.add_node(json{{"name", "plane"}, {"mesh", w.add_mesh("plane", {{&plane, mp}})}});
  finish(w, "sphere-plane",
         json{{"radius", o.radius},
              {"centre", vec_json(o.centre)},
              {"segments", o.segments},
              {"surface", surface_json(o.surface)},
              {"plane_size", o.plane_size},
              {"plane_height", o.plane_height},
              {"plane_surface", surface_json(o.plane_surface)}},
         o.camera);
  return w.triangle_count();
}

size_t write_box(const BoxOptions& o) {
  check_positive(o.size.x, "--size x");
  check_positive(o.size.y, "--size y");
  check_positive(o.size.z, "--size z");
  check_surface(o.surface, "box");
  if (o.camera) {
    dvec3 d = glm::abs(*o.camera - o.centre) - o.size * 0.5;
    if (d.x >= 0 || d.y >= 0 || d.z >= 0) pano::throw_usage("--camera must lie inside the box");
  }
  GltfWriter w(o.out);
  Mesh m;
  m.box_inward(o.centre - o.size * 0.5, o.centre + o.size * 0.5, 1.0);
  int mat = w.add_material(surface_material("walls", o.surface));
  w.add_node(json{{"name", "box"}, {"mesh", w.add_mesh("box", {{&m, mat}})}});
  finish(w, "box",
         json{{"size", vec_json(o.size)},
              {"centre", vec_json(o.centre)},
              {"surface", surface_json(o.surface)}},
         o.camera);
  return w.triangle_count();
}

size_t write_quad(const QuadOptions& o) {
  check_positive(o.width, "--width");
  check_positive(o.height, "--height");
  check_surface(o.surface, "quad");
  if (o.checks < 1 || o.checks > 1024) pano::throw_usage("--checks must lie in [1, 1024]");
  if (o.texture_size < 1 || o.texture_size > 4096)
    pano::throw_usage("--texture-size must lie in [1, 4096]");
  // Right and up axes per facing (right x up = normal).
  dvec3 right, up;
  if (o.normal == "+z")
    right = {1, 0, 0}, up = {0, 1, 0};
  else if (o.normal == "-z")
    right = {-1, 0, 0}, up = {0, 1, 0};
  else if (o.normal == "+x")
    right = {0, 0, -1}, up = {0, 1, 0};
  else if (o.normal == "-x")
    right = {0, 0, 1}, up = {0, 1, 0};
  else if (o.normal == "+y")
    right = {1, 0, 0}, up = {0, 0, -1};
  else if (o.normal == "-y")
    right = {1, 0, 0}, up = {0, 0, 1};
  else
    pano::throw_usage("--normal must be one of +x -x +y -y +z -z (got '{}')", o.normal);
  GltfWriter w(o.out);
  const dvec3 r = right * (o.width / 2), u = up * (o.height / 2), c = o.centre;
  Mesh m;
  // UV (0,0) at the top-left corner (centre - right + up), u along right, v along -up.
  m.quad(c - r - u, c + r - u, c + r + u, c - r + u, {0, 1}, {1, 1}, {1, 0}, {0, 0});
  json mat = surface_material("quad", o.surface);
  if (o.texture || o.alpha_mask) {
    const int n = o.texture_size, ch = o.alpha_mask ? 4 : 3;
    Texture8 t;
    t.name = o.alpha_mask ? (o.texture ? "checker_disc" : "disc") : "checker";
    t.width = t.height = n;
    t.channels = ch;
    t.pixels.assign(size_t(n) * n * ch, 255);
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        uint8_t* p = t.px(x, y);
        if (o.texture) {
          int i = x * o.checks / n, j = y * o.checks / n;
          p[0] = p[1] = p[2] = uint8_t((i + j) % 2 == 0 ? kQuadCheckerEven : kQuadCheckerOdd);
        }
        if (o.alpha_mask) {
          double du = (x + 0.5) / n - 0.5, dv = (y + 0.5) / n - 0.5;
          p[3] = du * du + dv * dv < kQuadDiscRadius * kQuadDiscRadius ? 255 : 0;
        }
      }
    mat["pbrMetallicRoughness"]["baseColorTexture"] = json{{"index", w.add_texture(t, true)}};
    if (o.alpha_mask) {
      mat["alphaMode"] = "MASK";
      mat["alphaCutoff"] = 0.5;
    }
  }
  if (o.double_sided) mat["doubleSided"] = true;
  int mi = w.add_material(mat);
  w.add_node(json{{"name", "quad"}, {"mesh", w.add_mesh("quad", {{&m, mi}})}});
  finish(w, "quad",
         json{{"centre", vec_json(o.centre)},
              {"width", o.width},
              {"height", o.height},
              {"normal", o.normal},
              {"surface", surface_json(o.surface)},
              {"texture", o.texture},
              {"checks", o.checks},
              {"texture_size", o.texture_size},
              {"alpha_mask", o.alpha_mask},
              {"double_sided", o.double_sided}},
         o.camera);
  return w.triangle_count();
}

}  // namespace scenegen
