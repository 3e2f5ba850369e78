// pano-glview: relight SH maps, a CPCA, vis or traced model in OpenGL (gl/glview.hpp,
// gl/window.hpp). Thin front end.
#include <cstdio>

#include "cli.hpp"
#include "panorelight/gl/context.hpp"
#include "panorelight/gl/glview.hpp"
#include "panorelight/gl/window.hpp"

int main(int argc, char** argv) {
  pano::Cli cli("pano-glview",
                "Relight SH maps or a CPCA, vis or traced model in OpenGL 4.5 (headless EGL or a "
                "GLFW window): seed (SH, 8-bit, pass per coefficient) and modern (float, one "
                "pass) paths; a traced model's shadows from shadow maps of its occluder proxy "
                "(no environments)");
  pano::gl::GlviewOptions o;
  std::string path = "modern", cpca_dir = "buffer", cpca_layout = "auto", point_model = "auto";
  cli.app
      .add_option("maps", o.maps_dir, "Model folder (SH, CPCA, vis or traced): OUT/pack or OUT/fit")
      ->required();
  cli.app.add_option("--lights", o.lights_file, "Light list JSON (DESIGN.md)")->required();
  cli.app.add_option("--env", o.env_file,
                     "Environment (OpenEXR envmap or equirect image, as pano-relight --env): one "
                     "frame after the lights (modern path); --verify compares it with DIR/env.exr");
  cli.app.add_option("--ycube", o.ycube_dir,
                     "Y_i cube-maps folder from pano-ycube (seed path; empty = generate them)");
  cli.app.add_option("--verify", o.verify_dir,
                     "Compare each frame with DIR/NNNN.exr (pano-relight); exit 4 on a mismatch. "
                     "A traced model's frames may disagree at shadow-map edges: at most 0.6% of "
                     "a frame's pixels over the per-pixel bound (gl/verify.hpp; stamped into "
                     "each frame's verify line)");
  cli.app.add_flag("--sum", o.sum,
                   "One frame: every light and the environment summed, as pano-relight --sum; "
                   "--verify compares it with DIR/sum.exr");
  cli.app.add_flag("--bench", o.bench, "Print frames per second for each path and light type");
  cli.app
      .add_option("--bench-frames", o.bench_frames,
                  "Frames per benchmark (0 = about one second's worth, at least 10)")
      ->check(CLI::Range(0, 1000000));
  cli.app.add_option("--screenshot", o.screenshot,
                     "Write the first frame (.exr linear, .png sRGB)");
  cli.app
      .add_option("--point-model", point_model,
                  "Point and spot lights (modern path), as pano-relight's: auto (nearfield when "
                  "the folder has pointlight.bin), nearfield (compute shaders) or seed (the tile "
                  "at L = S - P)")
      ->check(CLI::IsMember({"auto", "nearfield", "seed"}))
      ->capture_default_str();
  cli.app.add_option("--path", path, "Render path: seed or modern")
      ->check(CLI::IsMember({"seed", "modern"}));
  cli.app
      .add_option("--tolerance", o.tolerance,
                  "Verify tolerance as a fraction of the reference's peak, for every pixel (0 = "
                  "per-path bound; traced: with the shadow-edge allowance)")
      ->check(CLI::NonNegativeNumber);
  cli.app.add_option("--cube-size", o.cube_size, "Face size of generated Y_i cube-maps")
      ->check(CLI::Range(2, 4096));
  cli.app
      .add_option("--cpca-directional", cpca_dir,
                  "CPCA directional light: buffer (functions interpolated at L on the CPU) or "
                  "lookup (filtered texture lookups per pixel)")
      ->check(CLI::IsMember({"buffer", "lookup"}));
  cli.app
      .add_option("--cpca-layout", cpca_layout,
                  "CPCA function textures: auto, single (one R32F layer per function) or packed "
                  "(4 per RGBA32F layer; auto packs when the layer limit is exceeded)")
      ->check(CLI::IsMember({"auto", "single", "packed"}));
  return cli.run(argc, argv, [&] {
    o.path = pano::gl::parse_render_path(path);
    o.point_model = pano::parse_point_model(point_model);
    o.cpca.directional = pano::gl::parse_cpca_directional(cpca_dir);
    o.cpca.layout = pano::gl::parse_cpca_layout(cpca_layout);
    const bool headless = o.bench || !o.verify_dir.empty() || !o.screenshot.empty() ||
                          !o.env_file.empty() || !pano::gl::display_available();
    if (headless)
      pano::gl::run_headless(o, cli.tool(), [](const std::string& line) {
        std::printf("%s\n", line.c_str());
        std::fflush(stdout);
      });
    else
      pano::gl::run_window(o, cli.tool());
  });
}
