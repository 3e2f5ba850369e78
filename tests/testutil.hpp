// Test helpers: run a tool as a subprocess, temporary folders.
#pragma once
#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <vector>

namespace pano::test {

struct RunResult {
  int exit_code = -1;
  std::string out, err;
};

// Runs <build>/bin/<tool> with args (no shell), capturing stdout and stderr.
RunResult run_tool(const std::string& tool, const std::vector<std::string>& args);
// Success if r exited 0, else a failure naming `what`, the exit code and stderr. Use it as
// ASSERT_TRUE(exited_ok(run_tool(...), "pano-bake")): an ASSERT inside a lambda or a helper
// returns from that only, and the test goes on.
::testing::AssertionResult exited_ok(const RunResult& r, const std::string& what);
// exited_ok(run_tool(tool, args), tool).
::testing::AssertionResult tool_ok(const std::string& tool, const std::vector<std::string>& args);
// The mean of the lights' psnr_srgb in a pano-relight --compare compare.json.
double mean_srgb_psnr(const std::string& compare_json);
// A fresh empty folder under the build tree, removed when the test process exits unless
// PANO_KEEP_TMP=1.
std::string temp_dir(const std::string& name);
std::string data_path(const std::string& rel);  // tests/data/<rel>
std::string bin_path(const std::string& tool);
// The executable `name` on PATH, if any (for tests that need an external program).
std::optional<std::string> find_on_path(const std::string& name);
// Runs args[0] (a full path) with stdout and stderr together in the file `log`; out = the log.
RunResult run_program(const std::vector<std::string>& args, const std::string& log);

}  // namespace pano::test
