// Test helpers (testutil.hpp).
#include "testutil.hpp"

#include "panorelight/core/metadata.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace fs = std::filesystem;

namespace pano::test {

std::string bin_path(const std::string& tool) {
  return std::string(PANO_BIN_DIR) + "/" + tool;
}
std::string data_path(const std::string& rel) {
  return std::string(PANO_TEST_DATA) + "/" + rel;
}

namespace {
// The folders temp_dir made, removed when the test process exits (unless PANO_KEEP_TMP=1).
std::vector<fs::path>& made_dirs() {
  static std::vector<fs::path> v;
  return v;
}
void remove_made_dirs() {
  const char* keep = std::getenv("PANO_KEEP_TMP");
  if (keep && std::string(keep) == "1") return;
  std::error_code ec;
  for (const fs::path& p : made_dirs()) fs::remove_all(p, ec);
}
}  // namespace

std::string temp_dir(const std::string& name) {
  fs::path p = fs::path(PANO_BUILD_DIR) / "test-tmp" / (name + "-" + std::to_string(getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  if (made_dirs().empty()) std::atexit(remove_made_dirs);
  made_dirs().push_back(p);
  return p.string();
}

static std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

::testing::AssertionResult exited_ok(const RunResult& r, const std::string& what) {
  if (r.exit_code == 0) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << what << " exited " << r.exit_code << ": " << r.err;
}

::testing::AssertionResult tool_ok(const std::string& tool, const std::vector<std::string>& args) {
  return exited_ok(run_tool(tool, args), tool);
}

double mean_srgb_psnr(const std::string& compare_json) {
  const auto j = pano::read_json_file(compare_json);
  double s = 0;
  for (const auto& l : j["lights"]) s += l["psnr_srgb"].get<double>();
  return s / double(j["lights"].size());
}

RunResult run_tool(const std::string& tool, const std::vector<std::string>& args) {
  static int counter = 0;
  std::string base = (fs::path(PANO_BUILD_DIR) / "test-tmp").string();
  fs::create_directories(base);
  std::string stem = base + "/run-" + std::to_string(getpid()) + "-" + std::to_string(counter++);
  std::string out_path = stem + ".out", err_path = stem + ".err";
  std::vector<std::string> argv_s{bin_path(tool)};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& s : argv_s) argv.push_back(s.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid;
  RunResult r;
  if (posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ) != 0) {
    r.err = "cannot spawn " + argv_s[0];
    posix_spawn_file_actions_destroy(&fa);
    return r;
  }
  posix_spawn_file_actions_destroy(&fa);
  int status = 0;
  waitpid(pid, &status, 0);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = slurp(out_path);
  r.err = slurp(err_path);
  fs::remove(out_path);
  fs::remove(err_path);
  return r;
}

std::optional<std::string> find_on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (!path) return std::nullopt;
  std::stringstream ss(path);
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) continue;
    fs::path p = fs::path(dir) / name;
    if (access(p.c_str(), X_OK) == 0 && fs::is_regular_file(p)) return p.string();
  }
  return std::nullopt;
}

RunResult run_program(const std::vector<std::string>& args, const std::string& log) {
  std::vector<std::string> a = args;
  std::vector<char*> argv;
  for (auto& s : a) argv.push_back(s.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  RunResult r;
  pid_t pid;
  int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    r.err = "cannot spawn " + args[0];
    return r;
  }
  int status = 0;
  waitpid(pid, &status, 0);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  std::ifstream f(log, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  r.out = ss.str();
  return r;
}

}  // namespace pano::test
