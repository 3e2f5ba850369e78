// Helpers of the make-driven build tests (test_make.cpp, test_report.cpp): run a shell command,
// run Makefile.assets on a small generated scene.
#pragma once
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "testutil.hpp"

namespace pano::test {

struct ShellResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

// Runs `cmd` with /bin/sh (popen), capturing stdout+stderr.
inline ShellResult run_shell(const std::string& cmd) {
  ShellResult r;
  FILE* p = popen(("(" + cmd + ") 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  const int st = pclose(p);
  r.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

inline std::string shq(const std::string& s) {
  std::string r = "'";
  for (char c : s) r += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return r + "'";
}

// A small scene: a sphere on a plane (pano-scenegen sphere-plane), camera 'viewpoint' in front.
inline std::string small_scene(const std::string& dir) {
  const std::string scene = dir + "/sp.gltf";
  run_tool("pano-scenegen", {"-q", "sphere-plane", "-o", scene, "--camera", "0,1.5,4"});
  return scene;
}

// `make -f Makefile.assets` in the source folder with the small settings plus `extra`
// variables ("K=9"), tools from this build.
inline ShellResult run_make(const std::string& scene, const std::string& out,
                            const std::vector<std::string>& extra, const std::string& target,
                            const std::string& flags = "") {
  std::string cmd = "make --no-print-directory -C " + shq(PANO_SOURCE_DIR) +
                    " -f Makefile.assets " + flags + " BIN=" + shq(PANO_BIN_DIR) +
                    " SCENE=" + shq(scene) + " OUT=" + shq(out) +
                    " SIZE=64x16 GRID=latlong:8x16 CAMERA=viewpoint THREADS=2 VERIFY=0"
                    " FPS_SECONDS=0.02 'SWEEP_K=1 4 9' ALL_FORMATS=u8";
  for (const std::string& e : extra) cmd += " " + shq(e);
  return run_shell(cmd + " " + target);
}

}  // namespace pano::test
