// panorelight — the GLSL versions the shader snippets are written for.
//
// Every snippet (gl/light_glsl.hpp, brdf_glsl.hpp, grid_glsl.hpp, sh_glsl.hpp,
// visibility_glsl.hpp) is text without a #version line; a pass starts its shader with
// glsl_header() and appends the snippets it uses. The light, BRDF, grid and SH snippets compile
// both as GLSL 4.50 core (what pano-glview's passes use) and as GLSL ES 3.00 (a WebGL2 page);
// the visibility sources read storage buffers and stay GLSL 4.50 (tests/test_gl_es.cpp
// compiles each snippet with the driver's ES profile).
#pragma once
#include <string>

namespace pano::gl {

enum class GlslVersion {
  Gl450Core,  // "#version 450 core"
  Es300,      // "#version 300 es" with highp default precisions (float, int, the samplers)
};

// The first lines of a shader of version `v`.
std::string glsl_header(GlslVersion v);

}  // namespace pano::gl
