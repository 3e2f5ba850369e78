// The GLSL versions of the shader snippets (gl/glsl_version.hpp).
#include "panorelight/gl/glsl_version.hpp"

namespace pano::gl {

std::string glsl_header(GlslVersion v) {
  if (v == GlslVersion::Gl450Core) return "#version 450 core\n";
  // ES has no default float precision in fragment shaders and mediump ints; the relight needs
  // float32 and 32-bit ints (grid indices, bit masks) everywhere.
  return "#version 300 es\n"
         "precision highp float;\n"
         "precision highp int;\n"
         "precision highp sampler2D;\n"
         "precision highp sampler2DArray;\n"
         "precision highp usampler2D;\n"
         "precision highp usampler2DArray;\n"
         "precision highp samplerCube;\n";
}

}  // namespace pano::gl
