// OpenGL helpers (gl/glutil.hpp).
#include "panorelight/gl/glutil.hpp"

#include "panorelight/core/error.hpp"
#include "panorelight/gl/context.hpp"

namespace pano::gl {

Name make_texture(GLenum target) {
  GLuint id = 0;
  glCreateTextures(target, 1, &id);
  return Name(id, [](GLuint n) { glDeleteTextures(1, &n); });
}

Name make_framebuffer() {
  GLuint id = 0;
  glCreateFramebuffers(1, &id);
  return Name(id, [](GLuint n) { glDeleteFramebuffers(1, &n); });
}

Name make_vertex_array() {
  GLuint id = 0;
  glCreateVertexArrays(1, &id);
  return Name(id, [](GLuint n) { glDeleteVertexArrays(1, &n); });
}

namespace {

GLuint compile(GLenum type, const std::string& src, const std::string& what) {
  GLuint s = glCreateShader(type);
  const char* p = src.c_str();
  glShaderSource(s, 1, &p, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    glGetShaderiv(s, GL_INFO_LOG_LENGTH, &len);
    std::string log(size_t(std::max(len, 1)), '\0');
    glGetShaderInfoLog(s, len, nullptr, log.data());
    glDeleteShader(s);
    throw_io("OpenGL", "{} {} shader does not compile: {}", what,
             type == GL_VERTEX_SHADER    ? "vertex"
             : type == GL_COMPUTE_SHADER ? "compute"
                                         : "fragment",
             log.c_str());
  }
  return s;
}

// A linked program, or Error IO with its log.
Name link_checked(GLuint p, const std::string& what) {
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    glGetProgramiv(p, GL_INFO_LOG_LENGTH, &len);
    std::string log(size_t(std::max(len, 1)), '\0');
    glGetProgramInfoLog(p, len, nullptr, log.data());
    glDeleteProgram(p);
    throw_io("OpenGL", "{} program does not link: {}", what, log.c_str());
  }
  return Name(p, [](GLuint n) { glDeleteProgram(n); });
}

}  // namespace

Name make_program(const std::string& vs, const std::string& fs, const std::string& what) {
  GLuint v = compile(GL_VERTEX_SHADER, vs, what);
  GLuint f = 0;
  try {
    f = compile(GL_FRAGMENT_SHADER, fs, what);
  } catch (...) {
    glDeleteShader(v);
    throw;
  }
  GLuint p = glCreateProgram();
  glAttachShader(p, v);
  glAttachShader(p, f);
  glLinkProgram(p);
  glDeleteShader(v);
  glDeleteShader(f);
  return link_checked(p, what);
}

Name make_compute_program(const std::string& cs, const std::string& what) {
  GLuint c = compile(GL_COMPUTE_SHADER, cs, what);
  GLuint p = glCreateProgram();
  glAttachShader(p, c);
  glLinkProgram(p);
  glDeleteShader(c);
  return link_checked(p, what);
}

Name make_buffer(size_t bytes, const void* data) {
  GLuint id = 0;
  glCreateBuffers(1, &id);
  Name b(id, [](GLuint n) { glDeleteBuffers(1, &n); });
  glNamedBufferStorage(id, GLsizeiptr(std::max<size_t>(bytes, 4)), bytes ? data : nullptr,
                       GL_DYNAMIC_STORAGE_BIT);
  check_gl("buffer");
  return b;
}

std::string fullscreen_vs(GlslVersion v) {
  return glsl_header(v) + R"(
// One triangle covering the viewport: (-1,-1), (3,-1), (-1,3).
void main() {
  vec2 p = vec2(float((gl_VertexID & 1) << 2) - 1.0, float((gl_VertexID & 2) << 1) - 1.0);
  gl_Position = vec4(p, 0.0, 1.0);
}
)";
}

void FloatTarget::create(int w, int h) {
  width = w;
  height = h;
  tex = make_texture(GL_TEXTURE_2D);
  glTextureStorage2D(tex.id(), 1, GL_RGBA32F, w, h);
  glTextureParameteri(tex.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(tex.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  fbo = make_framebuffer();
  glNamedFramebufferTexture(fbo.id(), GL_COLOR_ATTACHMENT0, tex.id(), 0);
  if (glCheckNamedFramebufferStatus(fbo.id(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw_io("OpenGL", "RGBA32F framebuffer {}x{} is incomplete", w, h);
  check_gl("framebuffer");
}

Image FloatTarget::read_rgb() const {
  std::vector<float> rgba(size_t(width) * height * 4);
  glFinish();
  glNamedFramebufferReadBuffer(fbo.id(), GL_COLOR_ATTACHMENT0);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo.id());
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_FLOAT, rgba.data());
  glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  check_gl("glReadPixels");
  Image img(width, height, {"R", "G", "B"});
  for (size_t p = 0; p < img.npixels(); ++p)
    for (int c = 0; c < 3; ++c) img.data[p * 3 + c] = rgba[p * 4 + c];
  return img;
}

Name upload_rgb_float(int w, int h, const float* rgb, GLenum internal) {
  Name t = make_texture(GL_TEXTURE_2D);
  glTextureStorage2D(t.id(), 1, internal, w, h);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glTextureSubImage2D(t.id(), 0, 0, 0, w, h, GL_RGB, GL_FLOAT, rgb);
  glTextureParameteri(t.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(t.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTextureParameteri(t.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTextureParameteri(t.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  check_gl("texture upload");
  return t;
}

}  // namespace pano::gl
