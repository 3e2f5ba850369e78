// panorelight — environment lighting: SH projection of a radiance map.
//
// Three layouts, chosen by load_env from the file (relight.json records which):
//   equirect     (default: any image without an OpenEXR `envmap` attribute, e.g. .hdr, .exr)
//                panorama.hpp's equirect formula exactly (the same code,
//                PanoramaSpec{Equirect, W, H}.pixel_direction): pixel (x, y) has azimuth
//                φ = 2π(x + 0.5)/W − π, elevation e = π/2 − π(y + 0.5)/H, and sees
//                ω = (sin φ cos e, sin e, −cos φ cos e): +Y up, the image centre looks down
//                world −Z. Pixel solid angle ΔΩ(y) = (2π/W)(sin e_top − sin e_bottom), exact.
//   exr-latlong  an EXR whose `envmap` attribute is latlong: OpenEXR's own mapping
//                (Imf::LatLongMap::direction, ImfEnvmap.h): pixel (0, 0) at latitude +π/2,
//                longitude +π, pixel (W−1, H−1) at −π/2, −π; ω = (sin λ cos β, sin β,
//                cos λ cos β) for latitude β, longitude λ (the image centre looks down +Z:
//                equirect turned 180° about +Y). Edge rows sit on the poles and the first and
//                last columns on the same meridian, so their cells are halved:
//                ΔΩ = Δλ (sin β_top − sin β_bottom) with Δλ = 2π/(W−1) (half at x = 0, W−1)
//                and latitude cells [β − Δβ/2, β + Δβ/2] ∩ [−π/2, π/2], Δβ = π/(H−1).
//   exr-cube     an EXR whose `envmap` attribute is cube: OpenEXR's cube layout and texel
//                rule (cubemap.hpp, exr_cube_pixel_direction: texel a at u = 2a/(s−1) − 1);
//                each texel's cell is [u − 1/(s−1), u + 1/(s−1)] ∩ [−1, 1] (edge texels are
//                shared by two faces, each holding half), with the exact solid angle of a
//                rectangle on the face z = 1: F(u1,v1) − F(u0,v1) − F(u1,v0) + F(u0,v0),
//                F(u, v) = atan2(uv, √(1 + u² + v²)).
// Every layout's cells tile the sphere: Σ ΔΩ = 4π. The value of a pixel is the radiance E(ω)
// arriving from ω (linear Rec.709, channels R G B, or one channel replicated).
// Projection: E_ic = ∫ E_c(ω) Y_i(ω) dω ≈ Σ_pixels E_c Y_i(ω̂) ΔΩ, Y_i in double precision
// (sh.hpp), summed row by row in a fixed order (the same bytes at any thread count).
// Relight: I_c(p) = (1/π) Σ_i C_ic(p) E_ic (relight.hpp) — T_p is per unit directional light
// of irradiance π, so a constant environment E = 1 gives a white Lambertian surface 1.
#pragma once
#include <glm/vec3.hpp>

#include <string>
#include <vector>

#include "panorelight/io/image.hpp"

namespace pano {

enum class EnvLayout { Equirect, ExrLatLong, ExrCube };
const char* env_layout_name(EnvLayout l);  // "equirect", "exr-latlong", "exr-cube"

struct EnvCoeffs {
  EnvLayout layout = EnvLayout::Equirect;
  int k = 0;
  std::vector<double> e;  // k·3, e[i·3 + c] = E_ic
  int width = 0, height = 0;
  std::string file, hash;
};

// Exact solid angle of a pixel in row y of a W×H equirect image.
double equirect_pixel_solid_angle(int y, int width, int height);

// Unit direction and solid angle of pixel (x, y) of a W×H environment in `layout` (the size
// must suit it: see check_env_size).
struct EnvPixel {
  glm::dvec3 dir;
  double solid_angle;
};
EnvPixel env_pixel(EnvLayout layout, int x, int y, int width, int height);
// Throws Error BadInput naming `file` when W×H does not suit the layout (cube: s x 6s;
// exr-latlong: at least 2x2).
void check_env_size(EnvLayout layout, int width, int height, const std::string& file);

// Projects an environment (first three channels R G B, or one channel replicated) onto
// Y_0..Y_{k−1}. Throws Error BadInput naming `file` on non-finite or negative radiance or a
// size that does not suit the layout.
EnvCoeffs project_env(const Image& env, int k, const std::string& file,
                      EnvLayout layout = EnvLayout::Equirect);
// Reads and projects an environment file; the layout comes from its OpenEXR `envmap`
// attribute (none, or not an EXR: equirect). Error IO/BadInput naming the file.
EnvCoeffs load_env(const std::string& path, int k);

// An environment as read, before any projection: the radiance image and its layout (from
// the OpenEXR `envmap` attribute as load_env decides it), for bases that are not SH.
struct EnvImage {
  Image image;
  EnvLayout layout = EnvLayout::Equirect;
  std::string file, hash;
};
// Reads an environment file and checks it as project_env does (size for the layout, finite
// radiance ≥ 0). Error IO/BadInput naming the file.
EnvImage read_env_image(const std::string& path);
// The SH projection of an environment already read.
EnvCoeffs project_env(const EnvImage& env, int k);

// Relight weights w[i·3 + c] = E_ic / π (float), for relight_weights (relight.hpp).
std::vector<float> env_weights(const EnvCoeffs& env);

}  // namespace pano
