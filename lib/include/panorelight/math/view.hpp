// panorelight — perspective views out of a panorama, as the seed's viewer shows them.
//
// A pinhole camera at the eye, in the panorama's own frame (panorama.hpp): yaw 0 looks down
// the panorama's centre column (its −Z: world −Z for a world-aligned panorama, the camera's
// forward for one oriented by a glTF camera), positive yaw turns toward its +X (right),
// positive pitch looks up (its +Y); no roll. Forward f = (sin yaw cos pitch, sin pitch, −cos yaw
// cos pitch), right r = (cos yaw, 0, sin yaw), up u = r × f. fov is the horizontal field of view in
// degrees (0 < fov < 180). Output pixel (x, y), centre at +0.5, row 0 at the top, sees
// ray f + t·(2(x + 0.5)/W − 1)·r + t·(H/W)·(1 − 2(y + 0.5)/H)·u, t = tan(fov/2).
// The ray is mapped into the panorama by PanoramaSpec::project_local (so a view does not
// depend on the panorama's orientation) and the panorama is sampled
// bilinearly between pixel centres (x wraps around, y clamps at the top and bottom rows);
// rays outside a cylindrical panorama's vertical range are black (0).
#pragma once
#include <string>

#include "panorelight/io/image.hpp"
#include "panorelight/math/panorama.hpp"

namespace pano {

struct ViewSpec {
  double yaw_deg = 0, pitch_deg = 0, fov_deg = 90;
  int width = 640, height = 480;
};

// Parses "yaw,pitch,fov,WxH", e.g. "30,-10,90,640x480". Throws Error Usage.
ViewSpec parse_view(const std::string& s);
std::string view_to_string(const ViewSpec& v);

// Renders the view of `pano` (any channel count; all channels sampled) laid out by `spec`.
Image render_view(const Image& pano, const PanoramaSpec& spec, const ViewSpec& view);

}  // namespace pano
