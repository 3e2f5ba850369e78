// panorelight — cube-maps: OpenEXR's cube environment-map layout and the explicit conversion
// to OpenGL's cube-map faces (the Y_i basis cube-maps of pano-ycube: pack/ycube.hpp).
//
// OpenEXR layout (ImfEnvmap.h / ImfEnvmap.cpp, namespace CubeMap), used for every cube-map
// file we write: one image of s x 6s pixels, the six faces stacked vertically in the order
// +X, −X, +Y, −Y, +Z, −Z (face f occupies rows [f·s, (f+1)·s)); header attribute `envmap` =
// ENVMAP_CUBE (written by OIIO 2.4 when the spec has textureformat = "CubeFace Environment").
// Directions are world-space as given (sh.hpp): no axis flip.
//
// Pixel ↔ direction, exactly as ImfEnvmap.cpp (s = face size, face-local "position in face"
// (a, b) ∈ [0, s−1]², continuous):
//   CubeMap::direction:       u = 2a/(s−1) − 1, v = 2b/(s−1) − 1   (s = 1: u = v = 0), then
//       +X: ( 1, u, v)   −X: (−1, u, v)   +Y: (u,  1, v)   −Y: (u, −1, v)
//       +Z: ( u, v, 1)   −Z: ( u, v, −1)             (not normalised)
//     so texel i sits at 2i/(s−1) − 1: edge texels lie ON the cube's edges and corners
//     (unlike OpenGL's (2i+1)/s − 1).
//   CubeMap::pixelPosition (face-local (a, b) → image pixel (x, y), image row 0 at the top,
//     y0 = f·s the face's first row, y1 = y0 + s − 1 its last):
//       +X: x = b,       y = y1 − a        −X: x = s−1−b, y = y1 − a
//       +Y: x = a,       y = y1 − b        −Y: x = a,     y = y0 + b
//       +Z: x = s−1−a,   y = y1 − b        −Z: x = a,     y = y1 − b
//   CubeMap::faceAndPixelPosition (direction → face, (a, b)): the major axis picks the face
//     (ties: x before y before z), a and b = (minor/|major| + 1)/2·(s−1) with minors
//     (y, z) for ±X, (x, z) for ±Y, (x, y) for ±Z.
//   A pixel's value is the value at its integer position (x, y) (no +0.5 here: OpenEXR's
//   envmap pixel positions are pixel centres at integer coordinates).
//
// OpenGL (OpenGL 4.6 core spec, §8.13 "Cube Map Texture Selection", Table 8.19): for a
// direction r the major axis picks the face and (sc, tc, ma):
//     POSITIVE_X: sc = −rz, tc = −ry, ma = rx      NEGATIVE_X: sc =  rz, tc = −ry, ma = rx
//     POSITIVE_Y: sc =  rx, tc =  rz, ma = ry      NEGATIVE_Y: sc =  rx, tc = −rz, ma = ry
//     POSITIVE_Z: sc =  rx, tc = −ry, ma = rz      NEGATIVE_Z: sc = −rx, tc = −ry, ma = rz
//   s = (sc/|ma| + 1)/2, t = (tc/|ma| + 1)/2; texel (i, j) of an N x N face covers
//   s ∈ [i/N, (i+1)/N], t ∈ [j/N, (j+1)/N], centre at sc = (2i+1)/N − 1, tc = (2j+1)/N − 1,
//   and j is the row index in the order rows are passed to glTexImage2D (j = 0 first).
//   GL face order (GL_TEXTURE_CUBE_MAP_POSITIVE_X + f): +X, −X, +Y, −Y, +Z, −Z.
//   cubemap_to_gl_faces() resamples an OpenEXR cube-map to these six faces (bilinear within
//   one OpenEXR face, which is seamless because OpenEXR's edge texels lie on the cube edges).
#pragma once
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include <array>
#include <string>
#include <vector>

#include "panorelight/io/image.hpp"

namespace pano {

// Same order and numbering as Imf::CubeMapFace and GL_TEXTURE_CUBE_MAP_POSITIVE_X + f.
enum class CubeFace : int { PosX = 0, NegX = 1, PosY = 2, NegY = 3, PosZ = 4, NegZ = 5 };
const char* cube_face_name(CubeFace f);  // "+X", ...

// ---- OpenEXR (ImfEnvmap) mapping ----------------------------------------------------------
// Direction (not normalised) of face-local position (a, b) — CubeMap::direction.
glm::dvec3 exr_cube_direction(CubeFace f, int s, glm::dvec2 pif);
// Image pixel (x, y) of face-local position (a, b) — CubeMap::pixelPosition.
glm::dvec2 exr_cube_pixel_position(CubeFace f, int s, glm::dvec2 pif);
// Inverse of exr_cube_pixel_position for an image pixel: its face and face-local (a, b).
CubeFace exr_cube_face_of_pixel(int s, glm::dvec2 pixel, glm::dvec2& pif);
// Direction (not normalised) of image pixel (x, y) of an s x 6s OpenEXR cube-map.
glm::dvec3 exr_cube_pixel_direction(int s, int x, int y);
// CubeMap::faceAndPixelPosition.
CubeFace exr_cube_face_and_position(const glm::dvec3& d, int s, glm::dvec2& pif);
// Bilinear lookup of channel values at direction d (within the face the direction selects).
void exr_cube_sample(const Image& cube, const glm::dvec3& d, float* out);

// ---- OpenGL --------------------------------------------------------------------------------
// Direction (not normalised) of the centre of GL texel (i, j) of face f, size n (Table 8.19).
glm::dvec3 gl_cube_texel_direction(CubeFace f, int n, int i, int j);
// Face and (s, t) ∈ [0,1]² of direction d (Table 8.19).
CubeFace gl_cube_face_and_st(const glm::dvec3& d, glm::dvec2& st);
// Resamples an OpenEXR cube-map (s x 6s) into six GL faces of n x n (row j = t index, the
// order to upload), in GL face order, each with the cube's channels. n = 0: n = s.
std::array<Image, 6> cubemap_to_gl_faces(const Image& exr_cube, int n = 0);

// The OpenEXR `envmap` header attribute of an EXR file (its first header, walked without
// OpenEXR, which allocates line buffers for the declared size when it opens a file):
// "cube", "latlong", or "" when absent or not an EXR. Throws Error IO/BadInput.
std::string read_exr_envmap(const std::string& path);

}  // namespace pano
