// panorelight — OpenGL contexts for the GL relighter (pano-glview).
//
// All GL work needs an OpenGL 4.5 core context made current on the calling thread; libepoxy
// resolves the entry points. Two ways to get one:
//   * HeadlessContext: EGL without any display server. Tries, in order,
//     EGL_MESA_platform_surfaceless, EGL_EXT_platform_device (first device), then the default
//     display; the context is surfaceless (EGL_KHR_surfaceless_context) and renders to FBOs
//     only. On a machine without a GPU this is Mesa llvmpipe.
//   * a GLFW window (window.hpp) when a display is there.
// Failure to get a 4.5 core context is an I/O error (exit 3) naming "OpenGL".
// A HeadlessContext of ContextApi::Es30 (eglBindAPI(EGL_OPENGL_ES_API), version 3.0) is what a
// WebGL2 page gets: tests compile the version-neutral GLSL snippets with it
// (gl/glsl_version.hpp).
#pragma once
#include <string>

namespace pano::gl {

enum class ContextApi { Gl45Core, Es30 };

class HeadlessContext {
 public:
  // Creates and makes current a context of `api`; throws Error IO.
  explicit HeadlessContext(ContextApi api = ContextApi::Gl45Core);
  ~HeadlessContext();
  HeadlessContext(const HeadlessContext&) = delete;
  HeadlessContext& operator=(const HeadlessContext&) = delete;
  // "surfaceless", "device" or "default": which EGL platform gave the display.
  const std::string& platform() const { return platform_; }

 private:
  void* display_ = nullptr;
  void* context_ = nullptr;
  std::string platform_;
};

// GL_VERSION / GL_RENDERER of the current context ("4.5 (Core Profile) Mesa ... / llvmpipe").
std::string gl_description();

// True when a window system is advertised ($DISPLAY or $WAYLAND_DISPLAY non-empty).
bool display_available();

// Throws Error IO "<where>: GL error 0x..." if glGetError() reports one.
void check_gl(const char* where);

}  // namespace pano::gl
