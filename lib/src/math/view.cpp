// Perspective views out of a panorama (view.hpp).
#include "panorelight/math/view.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

#include <glm/geometric.hpp>

#include "panorelight/core/error.hpp"

namespace pano {

ViewSpec parse_view(const std::string& s) {
  ViewSpec v;
  std::vector<std::string> parts;
  std::stringstream ss(s);
  std::string t;
  while (std::getline(ss, t, ',')) parts.push_back(t);
  if (parts.size() != 4)
    throw_usage("bad --view '{}': expected yaw,pitch,fov,WxH (degrees), e.g. 0,0,90,640x480", s);
  auto num = [&](const std::string& p, const char* what) {
    size_t used = 0;
    double d = 0;
    try {
      d = std::stod(p, &used);
    } catch (...) {
      used = 0;
    }
    if (used == 0 || used != p.size() || !std::isfinite(d))
      throw_usage("bad --view '{}': {} '{}' is not a number", s, what, p);
    return d;
  };
  v.yaw_deg = num(parts[0], "yaw");
  v.pitch_deg = num(parts[1], "pitch");
  v.fov_deg = num(parts[2], "fov");
  if (v.pitch_deg < -90 || v.pitch_deg > 90)
    throw_usage("bad --view '{}': pitch must be in [-90, 90]", s);
  if (!(v.fov_deg > 0 && v.fov_deg < 180))
    throw_usage("bad --view '{}': fov must be in (0, 180)", s);
  parse_size(parts[3], v.width, v.height);
  return v;
}

std::string view_to_string(const ViewSpec& v) {
  return fmt::format("{},{},{},{}x{}", v.yaw_deg, v.pitch_deg, v.fov_deg, v.width, v.height);
}

Image render_view(const Image& pano, const PanoramaSpec& spec, const ViewSpec& view) {
  const double deg = std::numbers::pi / 180.0;
  const double yaw = view.yaw_deg * deg, pitch = view.pitch_deg * deg;
  const glm::dvec3 f(std::sin(yaw) * std::cos(pitch), std::sin(pitch),
                     -std::cos(yaw) * std::cos(pitch));
  const glm::dvec3 r(std::cos(yaw), 0.0, std::sin(yaw));
  const glm::dvec3 u = glm::cross(r, f);
  const double t = std::tan(view.fov_deg * deg / 2);
  const int nc = pano.nch(), W = pano.width, H = pano.height;
  Image out(view.width, view.height, pano.channels);
  for (int y = 0; y < view.height; ++y)
    for (int x = 0; x < view.width; ++x) {
      double sx = t * (2.0 * (x + 0.5) / view.width - 1.0);
      double sy = t * double(view.height) / view.width * (1.0 - 2.0 * (y + 0.5) / view.height);
      auto uv = spec.project_local(f + sx * r + sy * u);
      float* dst = out.px(x, y);
      if (!uv) continue;  // outside a cylindrical panorama: black
      // Bilinear between pixel centres: x wraps, y clamps.
      double fx = uv->x - 0.5, fy = std::clamp(uv->y - 0.5, 0.0, double(H - 1));
      int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
      double ax = fx - x0, ay = fy - y0;
      int y1 = std::min(y0 + 1, H - 1);
      int xa = ((x0 % W) + W) % W, xb = (xa + 1) % W;
      const float *p00 = pano.px(xa, y0), *p10 = pano.px(xb, y0), *p01 = pano.px(xa, y1),
                  *p11 = pano.px(xb, y1);
      for (int c = 0; c < nc; ++c)
        dst[c] = float((1 - ay) * ((1 - ax) * p00[c] + ax * p10[c]) +
                       ay * ((1 - ax) * p01[c] + ax * p11[c]));
    }
  return out;
}

}  // namespace pano
