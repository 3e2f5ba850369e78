// panorelight — small OpenGL helpers for the GL relighter: RAII names, program compilation,
// float framebuffers and read-back. All assume a current 4.5 core context (context.hpp).
//
// Orientation: images are uploaded row 0 first, so texel row y of a texture is image row y,
// and shaders address pixels by texelFetch(ivec2(gl_FragCoord.xy)); framebuffer row y is
// then image row y too and glReadPixels returns image order with no flip. Only the window's
// final blit flips (row 0 at the top of the screen).
#pragma once
#include <epoxy/gl.h>

#include <string>
#include <utility>
#include <vector>

#include "panorelight/gl/glsl_version.hpp"
#include "panorelight/io/image.hpp"

namespace pano::gl {

// An owned GL name; `del` frees it (glDeleteTextures etc. wrapped).
class Name {
 public:
  using Deleter = void (*)(GLuint);
  Name() = default;
  Name(GLuint id, Deleter del) : id_(id), del_(del) {}
  ~Name() { reset(); }
  Name(Name&& o) noexcept : id_(std::exchange(o.id_, 0)), del_(o.del_) {}
  Name& operator=(Name&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, 0);
      del_ = o.del_;
    }
    return *this;
  }
  Name(const Name&) = delete;
  Name& operator=(const Name&) = delete;
  GLuint id() const { return id_; }
  explicit operator bool() const { return id_ != 0; }
  void reset() {
    if (id_ && del_) del_(id_);
    id_ = 0;
  }

 private:
  GLuint id_ = 0;
  Deleter del_ = nullptr;
};

Name make_texture(GLenum target);
Name make_framebuffer();
Name make_vertex_array();
// Links a program from a vertex and a fragment shader; throws Error IO with the info log.
Name make_program(const std::string& vs, const std::string& fs, const std::string& what);
// A compute program (GL 4.3+), e.g. the near-field passes (gl/nearfield_gl.hpp).
Name make_compute_program(const std::string& cs, const std::string& what);
// A buffer of `bytes` bytes (immutable storage, GL_DYNAMIC_STORAGE_BIT), filled from `data` when
// it is not null.
Name make_buffer(size_t bytes, const void* data = nullptr);

// The full-screen triangle vertex shader (no attributes; gl_VertexID 0..2) in GLSL `v`.
std::string fullscreen_vs(GlslVersion v = GlslVersion::Gl450Core);

// An RGBA32F colour target of w×h with its FBO.
struct FloatTarget {
  int width = 0, height = 0;
  Name tex, fbo;
  void create(int w, int h);  // throws Error IO if incomplete
  // Reads RGB (or RGBA) into an Image with channels R G B (A dropped). glFinish()es first.
  Image read_rgb() const;
};

// Uploads float RGB pixels (w·h·3) into an immutable texture of `internal` format
// (GL_RGB32F / GL_RGB16F), nearest filtering, clamp to edge.
Name upload_rgb_float(int w, int h, const float* rgb, GLenum internal = GL_RGB32F);

}  // namespace pano::gl
