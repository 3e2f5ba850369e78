// Headless EGL contexts (gl/context.hpp).
#include "panorelight/gl/context.hpp"

#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <cstdlib>
#include <cstring>

#include "panorelight/core/error.hpp"

namespace pano::gl {

namespace {

bool has_ext(const char* list, const char* ext) {
  if (!list) return false;
  size_t n = std::strlen(ext);
  for (const char* p = list; (p = std::strstr(p, ext)); p += n)
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

// Initialises `d`; returns EGL_NO_CONTEXT (and terminates it) when it cannot give a context of
// `api` (GL 4.5 core or GLES 3.0).
EGLContext try_context(EGLDisplay d, ContextApi api) {
  const bool es = api == ContextApi::Es30;
  EGLint major = 0, minor = 0;
  if (d == EGL_NO_DISPLAY || !eglInitialize(d, &major, &minor)) return EGL_NO_CONTEXT;
  const char* ext = eglQueryString(d, EGL_EXTENSIONS);
  if ((major < 1 || (major == 1 && minor < 5)) || !has_ext(ext, "EGL_KHR_surfaceless_context") ||
      !eglBindAPI(es ? EGL_OPENGL_ES_API : EGL_OPENGL_API)) {
    eglTerminate(d);
    return EGL_NO_CONTEXT;
  }
  const EGLint cfg_attr[] = {EGL_RENDERABLE_TYPE, es ? EGL_OPENGL_ES3_BIT : EGL_OPENGL_BIT,
                             EGL_NONE};
  EGLConfig cfg = nullptr;
  EGLint n = 0;
  if (!eglChooseConfig(d, cfg_attr, &cfg, 1, &n) || n < 1) cfg = nullptr;
  if (!cfg && !has_ext(ext, "EGL_KHR_no_config_context")) {
    eglTerminate(d);
    return EGL_NO_CONTEXT;
  }
  const EGLint gl_attr[] = {EGL_CONTEXT_MAJOR_VERSION,
                            4,
                            EGL_CONTEXT_MINOR_VERSION,
                            5,
                            EGL_CONTEXT_OPENGL_PROFILE_MASK,
                            EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                            EGL_NONE};
  const EGLint es_attr[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 0, EGL_NONE};
  EGLContext c =
      eglCreateContext(d, cfg ? cfg : EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, es ? es_attr : gl_attr);
  if (c == EGL_NO_CONTEXT) {
    eglTerminate(d);
    return EGL_NO_CONTEXT;
  }
  if (!eglMakeCurrent(d, EGL_NO_SURFACE, EGL_NO_SURFACE, c)) {
    eglDestroyContext(d, c);
    eglTerminate(d);
    return EGL_NO_CONTEXT;
  }
  return c;
}

}  // namespace

HeadlessContext::HeadlessContext(ContextApi api) {
  const bool es = api == ContextApi::Es30;
  const char* what = es ? "OpenGL ES 3.0" : "OpenGL 4.5 core";
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  EGLContext c = EGL_NO_CONTEXT;
  EGLDisplay d = EGL_NO_DISPLAY;
  if (has_ext(client, "EGL_MESA_platform_surfaceless")) {
    d = eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    c = try_context(d, api);
    if (c) platform_ = "surfaceless";
  }
  if (!c && has_ext(client, "EGL_EXT_platform_device") &&
      has_ext(client, "EGL_EXT_device_enumeration")) {
    EGLDeviceEXT dev[4];
    EGLint n = 0;
    if (eglQueryDevicesEXT(4, dev, &n) && n > 0) {
      d = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, dev[0], nullptr);
      c = try_context(d, api);
      if (c) platform_ = "device";
    }
  }
  if (!c) {
    d = eglGetDisplay(EGL_DEFAULT_DISPLAY);
    c = try_context(d, api);
    if (c) platform_ = "default";
  }
  if (!c)
    throw_io("OpenGL",
             "no {} context through EGL (surfaceless, device or "
             "default display); is Mesa (libegl-mesa0, libgl1-mesa-dri) installed?",
             what);
  display_ = d;
  context_ = c;
  if (epoxy_is_desktop_gl() == es || epoxy_gl_version() < (es ? 30 : 45)) {
    std::string v = gl_description();
    eglMakeCurrent(d, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(d, c);
    eglTerminate(d);
    display_ = context_ = nullptr;
    throw_io("OpenGL", "{} needed, got {}", what, v);
  }
}

HeadlessContext::~HeadlessContext() {
  if (!display_) return;
  EGLDisplay d = static_cast<EGLDisplay>(display_);
  eglMakeCurrent(d, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(d, static_cast<EGLContext>(context_));
  eglTerminate(d);
}

std::string gl_description() {
  auto s = [](GLenum e) {
    const GLubyte* v = glGetString(e);
    return v ? std::string(reinterpret_cast<const char*>(v)) : std::string("?");
  };
  return s(GL_VERSION) + " / " + s(GL_RENDERER);
}

bool display_available() {
  for (const char* v : {"DISPLAY", "WAYLAND_DISPLAY"}) {
    const char* s = std::getenv(v);
    if (s && *s) return true;
  }
  return false;
}

void check_gl(const char* where) {
  GLenum e = glGetError();
  if (e != GL_NO_ERROR) throw_io("OpenGL", "{}: GL error 0x{:04x}", where, unsigned(e));
}

}  // namespace pano::gl
