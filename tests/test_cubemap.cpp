// Cube-maps: OpenEXR envmap layout and direction mapping (against ImfEnvmap's formulas), the
// OpenGL face table, the EXR→GL resampling, and pano-ycube's basis cube-maps.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>
#include <fmt/format.h>
#include <glm/geometric.hpp>

#include <cmath>
#include <filesystem>

#include "panorelight/core/metadata.hpp"
#include "panorelight/io/image.hpp"
#include "panorelight/math/cubemap.hpp"
#include "panorelight/math/sh.hpp"
#include "panorelight/pack/pack.hpp"
#include "panorelight/pack/ycube.hpp"
#include "testutil.hpp"

using namespace pano;
namespace fs = std::filesystem;

namespace {

const glm::dvec3 kAxis[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};

void expect_vec(const glm::dvec3& a, const glm::dvec3& b, double tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

}  // namespace

// Face centres: in a face of odd size s the centre texel ((s-1)/2, (s-1)/2) looks down the
// face's axis; face f occupies image rows [f·s, (f+1)·s).
TEST(CubeMap, FaceCentres) {
  const int s = 5;
  for (int f = 0; f < 6; ++f) {
    glm::dvec3 d = exr_cube_pixel_direction(s, 2, f * s + 2);
    expect_vec(d, kAxis[f], 0.0);  // exact: 2·2/4 − 1 = 0
  }
}

// Corners: image-corner texels of every face lie on cube corners (all |components| = 1),
// with hand-evaluated ImfEnvmap values for each face's top-left image pixel (x = 0, y = f·s):
//   +X: pif = (s−1, 0) → (1, 1, −1)    −X: pif = (s−1, s−1) → (−1, 1, 1)
//   +Y: pif = (0, s−1) → (−1, 1, 1)    −Y: pif = (0, 0) → (−1, −1, −1)
//   +Z: pif = (s−1, s−1) → (1, 1, 1)   −Z: pif = (0, s−1) → (−1, 1, −1)
TEST(CubeMap, CornersOnCubeCorners) {
  const int s = 4;
  const glm::dvec3 top_left[6] = {{1, 1, -1},   {-1, 1, 1}, {-1, 1, 1},
                                  {-1, -1, -1}, {1, 1, 1},  {-1, 1, -1}};
  for (int f = 0; f < 6; ++f) {
    expect_vec(exr_cube_pixel_direction(s, 0, f * s), top_left[f], 0.0);
    for (int cx : {0, s - 1})
      for (int cy : {0, s - 1}) {
        glm::dvec3 d = exr_cube_pixel_direction(s, cx, f * s + cy);
        EXPECT_EQ(std::abs(d.x), 1.0);
        EXPECT_EQ(std::abs(d.y), 1.0);
        EXPECT_EQ(std::abs(d.z), 1.0);
        EXPECT_GT(glm::dot(d, kAxis[f]), 0.0);  // the major axis is the face's
      }
  }
}

// Texel i of a face sits at 2i/(s−1) − 1 (edge texels on the cube's edges).
TEST(CubeMap, TexelRule) {
  const int s = 8;
  glm::dvec2 pif;
  for (int i = 0; i < s; ++i) {
    // −Y: image x = a, y = y0 + b, direction (u, −1, v) — no flips, the cleanest to read off.
    glm::dvec3 d = exr_cube_pixel_direction(s, i, 3 * s + 1);
    EXPECT_DOUBLE_EQ(d.x, 2.0 * i / (s - 1) - 1);
    EXPECT_DOUBLE_EQ(d.z, 2.0 * 1 / (s - 1) - 1);
    EXPECT_EQ(d.y, -1.0);
  }
  (void)pif;
}

// Our pixel → (face, pif) is the inverse of ImfEnvmap's pixelPosition, and
// faceAndPixelPosition(direction(face, pif)) returns the same face and pif (interior texels;
// edge texels are shared with a neighbouring face).
TEST(CubeMap, ConsistentWithImfEnvmapFormulas) {
  const int s = 6;
  for (int y = 0; y < 6 * s; ++y)
    for (int x = 0; x < s; ++x) {
      glm::dvec2 pif;
      CubeFace f = exr_cube_face_of_pixel(s, glm::dvec2(x, y), pif);
      EXPECT_EQ(int(f), y / s);
      glm::dvec2 back = exr_cube_pixel_position(f, s, pif);
      EXPECT_EQ(back.x, x);
      EXPECT_EQ(back.y, y);
      int lx = x, ly = y % s;
      if (lx == 0 || ly == 0 || lx == s - 1 || ly == s - 1) continue;
      glm::dvec2 pif2;
      CubeFace f2 = exr_cube_face_and_position(exr_cube_direction(f, s, pif), s, pif2);
      EXPECT_EQ(f2, f);
      EXPECT_NEAR(pif2.x, pif.x, 1e-12);
      EXPECT_NEAR(pif2.y, pif.y, 1e-12);
    }
}

// OpenGL table 8.19: texel centres map back to their own face and (s, t); the +X face's
// texel (0, 0) looks toward +Y and +Z (s runs along −Z, t along −Y).
TEST(CubeMap, GlFaceTable) {
  const int n = 4;
  for (int f = 0; f < 6; ++f)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        glm::dvec3 d = gl_cube_texel_direction(CubeFace(f), n, i, j);
        EXPECT_GT(glm::dot(d, kAxis[f]), 0.0);
        glm::dvec2 st;
        EXPECT_EQ(int(gl_cube_face_and_st(d, st)), f);
        EXPECT_NEAR(st.x, (i + 0.5) / n, 1e-12);
        EXPECT_NEAR(st.y, (j + 0.5) / n, 1e-12);
      }
  expect_vec(gl_cube_texel_direction(CubeFace::PosX, n, 0, 0), {1, 0.75, 0.75}, 1e-15);
  expect_vec(gl_cube_texel_direction(CubeFace::PosY, n, 0, 0), {-0.75, 1, -0.75}, 1e-15);
  expect_vec(gl_cube_texel_direction(CubeFace::NegZ, n, 0, 0), {0.75, 0.75, -1}, 1e-15);
}

// EXR → GL resampling is exact (to float rounding, 1e-5) for a function that is linear on
// each cube face: F(d) = (x + 2y + 3z)/max|d_i| (bilinear interpolation reproduces it).
TEST(CubeMap, ToGlFacesExactForFaceLinearFunction) {
  const int s = 9, n = 7;
  auto F = [](glm::dvec3 d) {
    double m = std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)});
    return (d.x + 2 * d.y + 3 * d.z) / m;
  };
  Image cube(s, 6 * s, {"V"});
  for (int y = 0; y < 6 * s; ++y)
    for (int x = 0; x < s; ++x) cube.px(x, y)[0] = float(F(exr_cube_pixel_direction(s, x, y)));
  auto faces = cubemap_to_gl_faces(cube, n);
  for (int f = 0; f < 6; ++f) {
    ASSERT_EQ(faces[f].width, n);
    ASSERT_EQ(faces[f].height, n);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        EXPECT_NEAR(faces[f].px(i, j)[0], F(gl_cube_texel_direction(CubeFace(f), n, i, j)), 1e-5)
            << "face " << f << " texel " << i << "," << j;
  }
}

// pano-ycube float: every texel of every face equals Y_i at its direction (1e-6, float
// storage of a double evaluation); the envmap attribute is cube (OpenEXR's own reader) and
// OIIO reads it back as textureformat "CubeFace Environment".
TEST(Ycube, FloatTexelsAndEnvmap) {
  std::string dir = test::temp_dir("ycube_float");
  const int k = 16, s = 8;
  auto r = test::run_tool("pano-ycube", {"-k", "16", "--size", "8", "-o", dir, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (int i = 0; i < k; ++i) {
    std::string path = dir + fmt::format("/Y{:02d}.exr", i);
    Image img = read_image(path);
    ASSERT_EQ(img.width, s);
    ASSERT_EQ(img.height, 6 * s);
    ASSERT_EQ(img.channels, std::vector<std::string>{"Y"});
    double y[64];
    for (int py = 0; py < 6 * s; ++py)
      for (int px = 0; px < s; ++px) {
        sh_eval(exr_cube_pixel_direction(s, px, py), k, y);
        ASSERT_NEAR(img.px(px, py)[0], y[i], 1e-6) << "Y" << i << " at " << px << "," << py;
      }
    EXPECT_EQ(read_exr_envmap(path), "cube");
    auto in = OIIO::ImageInput::open(path);
    ASSERT_TRUE(in);
    EXPECT_EQ(in->spec().get_string_attribute("textureformat"), "CubeFace Environment");
  }
  json j = read_json_file(dir + "/ycube.json");
  EXPECT_EQ(j["k"], k);
  EXPECT_EQ(j["files"].size(), size_t(k));
  uint64_t total = 0;
  for (const auto& f : j["files"]) {
    EXPECT_EQ(f["bytes"].get<uint64_t>(), fs::file_size(dir + "/" + f["name"].get<std::string>()));
    total += f["bytes"].get<uint64_t>();
  }
  EXPECT_EQ(j["size_on_disk"].get<uint64_t>(), total);
  // The in-memory builder agrees with the tool.
  Image y5 = make_ycube(5, s), f5 = read_image(dir + "/Y05.exr");
  EXPECT_EQ(y5.data, f5.data);
}

// pano-ycube u8: decode(q) = bias + scale·q/255 within scale/(2·255) (+1e-6 float) of Y_i.
TEST(Ycube, U8WithinQuantisationBound) {
  std::string dir = test::temp_dir("ycube_u8");
  const int k = 9, s = 6;
  auto r =
      test::run_tool("pano-ycube", {"-k", "9", "--size", "6", "--format", "u8", "-o", dir, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  json j = read_json_file(dir + "/ycube.json");
  ASSERT_EQ(j["maps"].size(), size_t(k));
  for (int i = 0; i < k; ++i) {
    const auto& m = j["maps"][i];
    MapCode code{m["scale"].get<float>(), m["bias"].get<float>()};
    auto q = read_png_raw(dir + "/" + m["file"].get<std::string>(), s, 6 * s, 1, 8);
    double y[64], bound = code.scale / (2.0 * 255) + 1e-6;
    for (int py = 0; py < 6 * s; ++py)
      for (int px = 0; px < s; ++px) {
        sh_eval(exr_cube_pixel_direction(s, px, py), k, y);
        ASSERT_NEAR(pack_dequantise(q[py * s + px], code, 255), y[i], bound);
      }
  }
  EXPECT_EQ(j["maps"][0]["scale"].get<double>(), 0.0);  // Y0 is constant
}

TEST(Ycube, BadOptions) {
  std::string dir = test::temp_dir("ycube_bad");
  EXPECT_EQ(test::run_tool("pano-ycube", {"-k", "5", "-o", dir}).exit_code, 1);
  EXPECT_EQ(test::run_tool("pano-ycube", {"-k", "81", "-o", dir}).exit_code, 1);
  EXPECT_EQ(test::run_tool("pano-ycube", {"--format", "png", "-o", dir}).exit_code, 1);
  EXPECT_EQ(test::run_tool("pano-ycube", {"--size", "1", "-o", dir}).exit_code, 1);
  EXPECT_EQ(test::run_tool("pano-ycube", {"-o", dir, "extra"}).exit_code, 1);
  // Unwritable output: a folder below a regular file.
  write_json_file(dir + "/file", json::object());
  auto r = test::run_tool("pano-ycube", {"-k", "4", "--size", "4", "-o", dir + "/file/sub"});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("pano-ycube: error:"), std::string::npos) << r.err;
}
