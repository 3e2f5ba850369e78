// Cube-maps: OpenEXR envmap layout, GL faces (cubemap.hpp).
#include "panorelight/math/cubemap.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "../io/exr_header.hpp"
#include "panorelight/core/error.hpp"
#include "panorelight/core/fsutil.hpp"

namespace pano {

const char* cube_face_name(CubeFace f) {
  static const char* names[] = {"+X", "-X", "+Y", "-Y", "+Z", "-Z"};
  return names[int(f)];
}

glm::dvec3 exr_cube_direction(CubeFace f, int s, glm::dvec2 pif) {
  glm::dvec2 pos(0.0);
  if (s > 1) pos = glm::dvec2(pif.x / (s - 1) * 2 - 1, pif.y / (s - 1) * 2 - 1);
  switch (f) {
    case CubeFace::PosX:
      return {1, pos.x, pos.y};
    case CubeFace::NegX:
      return {-1, pos.x, pos.y};
    case CubeFace::PosY:
      return {pos.x, 1, pos.y};
    case CubeFace::NegY:
      return {pos.x, -1, pos.y};
    case CubeFace::PosZ:
      return {pos.x, pos.y, 1};
    case CubeFace::NegZ:
      return {pos.x, pos.y, -1};
  }
  return {1, 0, 0};
}

glm::dvec2 exr_cube_pixel_position(CubeFace f, int s, glm::dvec2 pif) {
  const double y0 = double(int(f) * s), y1 = y0 + s - 1, x1 = s - 1;
  switch (f) {
    case CubeFace::PosX:
      return {pif.y, y1 - pif.x};
    case CubeFace::NegX:
      return {x1 - pif.y, y1 - pif.x};
    case CubeFace::PosY:
      return {pif.x, y1 - pif.y};
    case CubeFace::NegY:
      return {pif.x, y0 + pif.y};
    case CubeFace::PosZ:
      return {x1 - pif.x, y1 - pif.y};
    case CubeFace::NegZ:
      return {pif.x, y1 - pif.y};
  }
  return {0, 0};
}

CubeFace exr_cube_face_of_pixel(int s, glm::dvec2 p, glm::dvec2& pif) {
  int fi = std::clamp(int(std::floor((p.y + 0.5) / s)), 0, 5);
  auto f = CubeFace(fi);
  const double y0 = double(fi * s), y1 = y0 + s - 1, x1 = s - 1;
  switch (f) {
    case CubeFace::PosX:
      pif = {y1 - p.y, p.x};
      break;
    case CubeFace::NegX:
      pif = {y1 - p.y, x1 - p.x};
      break;
    case CubeFace::PosY:
      pif = {p.x, y1 - p.y};
      break;
    case CubeFace::NegY:
      pif = {p.x, p.y - y0};
      break;
    case CubeFace::PosZ:
      pif = {x1 - p.x, y1 - p.y};
      break;
    case CubeFace::NegZ:
      pif = {p.x, y1 - p.y};
      break;
  }
  return f;
}

glm::dvec3 exr_cube_pixel_direction(int s, int x, int y) {
  glm::dvec2 pif;
  CubeFace f = exr_cube_face_of_pixel(s, glm::dvec2(x, y), pif);
  return exr_cube_direction(f, s, pif);
}

CubeFace exr_cube_face_and_position(const glm::dvec3& d, int s, glm::dvec2& pif) {
  double ax = std::abs(d.x), ay = std::abs(d.y), az = std::abs(d.z);
  if (ax >= ay && ax >= az) {
    if (ax == 0) {
      pif = {0, 0};
      return CubeFace::PosX;
    }
    pif = {(d.y / ax + 1) / 2 * (s - 1), (d.z / ax + 1) / 2 * (s - 1)};
    return d.x > 0 ? CubeFace::PosX : CubeFace::NegX;
  }
  if (ay >= az) {
    pif = {(d.x / ay + 1) / 2 * (s - 1), (d.z / ay + 1) / 2 * (s - 1)};
    return d.y > 0 ? CubeFace::PosY : CubeFace::NegY;
  }
  pif = {(d.x / az + 1) / 2 * (s - 1), (d.y / az + 1) / 2 * (s - 1)};
  return d.z > 0 ? CubeFace::PosZ : CubeFace::NegZ;
}

void exr_cube_sample(const Image& cube, const glm::dvec3& d, float* out) {
  const int s = cube.width, nc = cube.nch();
  glm::dvec2 pif;
  CubeFace f = exr_cube_face_and_position(d, s, pif);
  glm::dvec2 p = exr_cube_pixel_position(f, s, pif);
  const int y0 = int(f) * s, y1 = y0 + s - 1;
  double px = std::clamp(p.x, 0.0, double(s - 1)), py = std::clamp(p.y, double(y0), double(y1));
  int xa = int(std::floor(px)), ya = int(std::floor(py));
  int xb = std::min(xa + 1, s - 1), yb = std::min(ya + 1, y1);
  double fx = px - xa, fy = py - ya;
  for (int c = 0; c < nc; ++c) {
    double v = (1 - fy) * ((1 - fx) * cube.px(xa, ya)[c] + fx * cube.px(xb, ya)[c]) +
               fy * ((1 - fx) * cube.px(xa, yb)[c] + fx * cube.px(xb, yb)[c]);
    out[c] = float(v);
  }
}

glm::dvec3 gl_cube_texel_direction(CubeFace f, int n, int i, int j) {
  const double sc = (2.0 * i + 1) / n - 1, tc = (2.0 * j + 1) / n - 1;
  switch (f) {
    case CubeFace::PosX:
      return {1, -tc, -sc};
    case CubeFace::NegX:
      return {-1, -tc, sc};
    case CubeFace::PosY:
      return {sc, 1, tc};
    case CubeFace::NegY:
      return {sc, -1, -tc};
    case CubeFace::PosZ:
      return {sc, -tc, 1};
    case CubeFace::NegZ:
      return {-sc, -tc, -1};
  }
  return {1, 0, 0};
}

CubeFace gl_cube_face_and_st(const glm::dvec3& r, glm::dvec2& st) {
  double ax = std::abs(r.x), ay = std::abs(r.y), az = std::abs(r.z);
  CubeFace f;
  double sc, tc, ma;
  if (ax >= ay && ax >= az) {
    f = r.x >= 0 ? CubeFace::PosX : CubeFace::NegX;
    sc = r.x >= 0 ? -r.z : r.z;
    tc = -r.y;
    ma = ax;
  } else if (ay >= az) {
    f = r.y >= 0 ? CubeFace::PosY : CubeFace::NegY;
    sc = r.x;
    tc = r.y >= 0 ? r.z : -r.z;
    ma = ay;
  } else {
    f = r.z >= 0 ? CubeFace::PosZ : CubeFace::NegZ;
    sc = r.z >= 0 ? r.x : -r.x;
    tc = -r.y;
    ma = az;
  }
  if (ma == 0) {
    st = {0.5, 0.5};
    return CubeFace::PosX;
  }
  st = {(sc / ma + 1) / 2, (tc / ma + 1) / 2};
  return f;
}

std::array<Image, 6> cubemap_to_gl_faces(const Image& cube, int n) {
  const int s = cube.width;
  if (s <= 0 || cube.height != 6 * s)
    throw_input("", "not an OpenEXR cube-map (size {}x{}, want s x 6s)", cube.width, cube.height);
  if (n <= 0) n = s;
  std::array<Image, 6> faces;
  for (int fi = 0; fi < 6; ++fi) {
    Image& face = faces[fi];
    face = Image(n, n, cube.channels);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        exr_cube_sample(cube, gl_cube_texel_direction(CubeFace(fi), n, i, j), face.px(i, j));
  }
  return faces;
}

std::string read_exr_envmap(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw_io(path, "no such file");
  return exr::read_header(path).envmap;
}

}  // namespace pano
