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
//
// One convention for every tool: the output is -o,--output (add_output), a memory cap is
// --max-memory, progress bars follow progress(). A renamed flag keeps its old name as a
// hidden, deprecated alias (deprecated_alias) so old Makefiles still run.
#pragma once
#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace pano {

class Cli {
 public:
  Cli(std::string tool, std::string description);
  CLI::App app;
  bool quiet = false;
  int threads = 0;
  const std::string& tool() const { return tool_; }
  // Progress bars are shown unless -q or stderr is not a terminal: the one place that asks
  // (a pano::Progress draws whenever it is enabled).
  bool progress() const;
  // -o,--output DIR, required: the one output flag of every tool.
  CLI::Option* add_output(std::string& dir, const std::string& help);
  // `old_name` (e.g. "--out") as a second, hidden name of `current`, writing the same string:
  // accepted with a warning (unless -q), absent from --help, refused together with `current`.
  // A required `current` is then satisfied by either name.
  void deprecated_alias(CLI::Option* current, const std::string& old_name, std::string& var);
  // Parses argv, applies --threads, installs signal cleanup, runs body; returns exit code.
  int run(int argc, char** argv, const std::function<void()>& body);
  // Prints "<tool>: warning: <msg>" unless quiet.
  void warn(const std::string& msg) const;
  void info(const std::string& msg) const;  // to stderr unless quiet

 private:
  std::string tool_;
  struct Alias {
    CLI::Option *current, *old;
    std::string old_name;  // CLI11 gives a hidden option no name
  };
  std::vector<Alias> aliases_;
  std::vector<std::pair<CLI::Option*, CLI::Option*>> required_;  // either one must be given
};

}  // namespace pano
