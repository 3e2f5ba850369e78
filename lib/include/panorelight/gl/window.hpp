// panorelight — pano-glview's interactive window (GLFW, OpenGL 4.5 core), used when a
// display is there and no headless action (--verify, --bench, --screenshot) was asked for.
//
// The panorama is relit into the float target every frame (relighter.hpp) and shown with an
// exposure and the sRGB transfer, row 0 at the top, scaled to the window's width.
// Controls:
//   left drag     move the light: directional — azimuth about +Z and elevation of L;
//                 point — its position in the world x/z plane (0.01 per pixel)
//   right drag    scroll the view horizontally (the panorama wraps around)
//   D / P         directional / point light (point needs points.exr)
//   K / J         more / fewer SH coefficients (the next / previous square ≤ k)
//   S             switch path seed <-> modern (when both are loaded)
//   N             next light of the list;  + / -  exposure;  Esc or Q  quit
// The window title shows the path, light, k and frame time.
#pragma once
#include <string>

#include "panorelight/gl/glview.hpp"

namespace pano::gl {

// Opens the window and runs until closed. Throws Error IO when GLFW or the context fails.
void run_window(const GlviewOptions& o, const std::string& tool);

}  // namespace pano::gl
