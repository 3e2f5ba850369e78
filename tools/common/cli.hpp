// panorelight — the one command-line front end shared by every tool (CLI11).
//
//   int main(int argc, char** argv) {
//     pano::Cli cli("pano-bake", "Ray-trace reference panoramas of a glTF scene");
//     Options o;
//     cli.app.add_option("scene", o.scene, "...")->required();
//     return cli.run(argc, argv, [&] { ...call lib...; });
//   }
//
// Gives --help (with defaults shown), --version, -q/--quiet, --threads N; unknown or excess
// arguments are refused with exit 1; pano::Error is printed as
// "<tool>: error: <file>: <what>" and mapped to its exit code (DESIGN.md).
#pragma once
#include <CLI/CLI.hpp>

#include <functional>
#include <string>

namespace pano {

class Cli {
 public:
  Cli(std::string tool, std::string description);
  CLI::App app;
  bool quiet = false;
  int threads = 0;
  const std::string& tool() const { return tool_; }
  // Progress bars are shown unless -q or stderr is not a terminal.
  bool progress() const { return !quiet; }
  // Parses argv, applies --threads, installs signal cleanup, runs body; returns exit code.
  int run(int argc, char** argv, const std::function<void()>& body);
  // Prints "<tool>: warning: <msg>" unless quiet.
  void warn(const std::string& msg) const;
  void info(const std::string& msg) const;  // to stderr unless quiet

 private:
  std::string tool_;
};

}  // namespace pano
