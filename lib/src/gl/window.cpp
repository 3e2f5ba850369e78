// pano-glview's interactive window (gl/window.hpp).
#include "panorelight/gl/window.hpp"

#include <epoxy/gl.h>
// GLFW after epoxy, without its own GL header.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <numbers>

#include "panorelight/core/error.hpp"
#include "panorelight/gl/context.hpp"
#include "panorelight/math/sh.hpp"

namespace pano::gl {

namespace {

const char* kDisplayFs = R"(#version 450 core
layout(binding = 0) uniform sampler2D uFrame;
uniform vec2 uWindow;     // window size in pixels
uniform float uOffset;    // horizontal scroll, in panorama widths
uniform float uExposure;
out vec4 oColor;
float srgb(float v) {
  v = clamp(v, 0.0, 1.0);
  return v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055;
}
void main() {
  vec2 size = vec2(textureSize(uFrame, 0));
  // Window row 0 is at the bottom: flip so panorama row 0 shows at the top.
  vec2 uv = vec2(gl_FragCoord.x / uWindow.x + uOffset, 1.0 - gl_FragCoord.y / uWindow.y);
  ivec2 p = ivec2(mod(uv.x, 1.0) * size.x, clamp(uv.y, 0.0, 0.999999) * size.y);
  vec3 c = texelFetch(uFrame, p, 0).rgb * uExposure;
  oColor = vec4(srgb(c.r), srgb(c.g), srgb(c.b), 1.0);
}
)";

struct State {
  GlviewData* data = nullptr;
  Relighter* r = nullptr;
  RenderPath path = RenderPath::Modern;
  Light light;
  size_t light_index = 0;
  int k = 1;
  double exposure = 1, offset = 0;
  bool left = false, right = false;
  double mx = 0, my = 0;
};

void set_directional_angles(Light& l, double az, double el) {
  l.direction = glm::dvec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
}

void on_key(GLFWwindow* w, int key, int, int action, int) {
  if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
  State& s = *static_cast<State*>(glfwGetWindowUserPointer(w));
  const int kmax = s.r->k();
  switch (key) {
    case GLFW_KEY_ESCAPE:
    case GLFW_KEY_Q:
      glfwSetWindowShouldClose(w, 1);
      break;
    case GLFW_KEY_D:
      s.light = bench_light(*s.data, LightType::Directional);
      break;
    case GLFW_KEY_P:
      if (s.r->has_points()) s.light = bench_light(*s.data, LightType::Point);
      break;
    case GLFW_KEY_K: {
      int L = sh_band_for_count(s.k);
      if ((L + 2) * (L + 2) <= kmax) s.k = (L + 2) * (L + 2);
      break;
    }
    case GLFW_KEY_J: {
      int L = sh_band_for_count(s.k);
      if (L > 0) s.k = L * L;
      break;
    }
    case GLFW_KEY_S: {
      RenderPath other = s.path == RenderPath::Seed ? RenderPath::Modern : RenderPath::Seed;
      if (s.r->has_path(other)) s.path = other;
      break;
    }
    case GLFW_KEY_N:
      if (!s.data->lights.empty()) {
        s.light_index = (s.light_index + 1) % s.data->lights.size();
        s.light = s.data->lights[s.light_index];
        if (s.light.type == LightType::Point && !s.r->has_points())
          s.light = bench_light(*s.data, LightType::Directional);
      }
      break;
    case GLFW_KEY_EQUAL:
    case GLFW_KEY_KP_ADD:
      s.exposure *= 1.25;
      break;
    case GLFW_KEY_MINUS:
    case GLFW_KEY_KP_SUBTRACT:
      s.exposure /= 1.25;
      break;
    default:
      break;
  }
}

void on_button(GLFWwindow* w, int button, int action, int) {
  State& s = *static_cast<State*>(glfwGetWindowUserPointer(w));
  glfwGetCursorPos(w, &s.mx, &s.my);
  if (button == GLFW_MOUSE_BUTTON_LEFT) s.left = action == GLFW_PRESS;
  if (button == GLFW_MOUSE_BUTTON_RIGHT) s.right = action == GLFW_PRESS;
}

void on_move(GLFWwindow* w, double x, double y) {
  State& s = *static_cast<State*>(glfwGetWindowUserPointer(w));
  const double dx = x - s.mx, dy = y - s.my;
  s.mx = x;
  s.my = y;
  int ww = 1, wh = 1;
  glfwGetWindowSize(w, &ww, &wh);
  if (s.left) {
    if (s.light.type == LightType::Directional) {
      glm::dvec3 d = s.light.direction;
      double az = std::atan2(d.y, d.x) + dx * 0.01;
      double el = std::clamp(std::asin(std::clamp(d.z, -1.0, 1.0)) - dy * 0.01,
                             -std::numbers::pi / 2, std::numbers::pi / 2);
      set_directional_angles(s.light, az, el);
    } else {
      s.light.position.x += dx * 0.01;
      s.light.position.z += dy * 0.01;
    }
  }
  if (s.right) s.offset -= dx / std::max(ww, 1);
}

}  // namespace

void run_window(const GlviewOptions& o, const std::string& tool) {
  GlviewData d = load_glview_data(o, true);
  if (!glfwInit()) throw_io("OpenGL", "GLFW cannot initialise the display");
  struct Terminate {
    ~Terminate() { glfwTerminate(); }
  } terminate;
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  const int w = std::min(d.width(), 1600);
  const int h = std::max(1, int(std::lround(double(d.height()) * w / d.width())));
  GLFWwindow* win = glfwCreateWindow(w, h, tool.c_str(), nullptr, nullptr);
  if (!win) throw_io("OpenGL", "cannot open a window with an OpenGL 4.5 core context");
  struct Destroy {
    GLFWwindow* w;
    ~Destroy() { glfwDestroyWindow(w); }
  } destroy{win};
  glfwMakeContextCurrent(win);
  glfwSwapInterval(1);
  Relighter r(d.inputs());
  Name display = make_program(fullscreen_vs(), kDisplayFs, "display");
  Name vao = make_vertex_array();
  State s;
  s.data = &d;
  s.r = &r;
  s.path = r.has_path(o.path) ? o.path : RenderPath::Modern;
  s.k = r.k();
  s.light = d.lights.empty() ? bench_light(d, LightType::Directional) : d.lights.front();
  if (s.light.type == LightType::Point && !r.has_points())
    s.light = bench_light(d, LightType::Directional);
  glfwSetWindowUserPointer(win, &s);
  glfwSetKeyCallback(win, on_key);
  glfwSetMouseButtonCallback(win, on_button);
  glfwSetCursorPosCallback(win, on_move);
  double smoothed_ms = 0;
  while (!glfwWindowShouldClose(win)) {
    auto t0 = std::chrono::steady_clock::now();
    r.render(s.path, s.light, s.k);
    int fw = 1, fh = 1;
    glfwGetFramebufferSize(win, &fw, &fh);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, fw, fh);
    glUseProgram(display.id());
    glProgramUniform2f(display.id(), glGetUniformLocation(display.id(), "uWindow"), float(fw),
                       float(fh));
    glProgramUniform1f(display.id(), glGetUniformLocation(display.id(), "uOffset"),
                       float(s.offset));
    glProgramUniform1f(display.id(), glGetUniformLocation(display.id(), "uExposure"),
                       float(s.exposure));
    glBindTextureUnit(0, r.frame_texture());
    glBindVertexArray(vao.id());
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glfwSwapBuffers(win);
    check_gl("window frame");
    double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    smoothed_ms = smoothed_ms == 0 ? ms : 0.9 * smoothed_ms + 0.1 * ms;
    glfwSetWindowTitle(
        win,
        fmt::format("{} — {} path, {} light, k = {}, {:.1f} ms", tool, render_path_name(s.path),
                    s.light.type == LightType::Point ? "point" : "directional", s.k, smoothed_ms)
            .c_str());
    glfwPollEvents();
  }
}

}  // namespace pano::gl
