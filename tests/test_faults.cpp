// Faults (issue 6): unwritable and full output folders (exit 3), SIGINT/SIGTERM in the middle
// of a run (no temporary and no final-looking output left), kill -9 under make (the rerun
// resumes and gives the same bytes), --max-memory refused up front. Tools run as
// subprocesses; this file's own spawn helper sends the signals.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "test_make_util.hpp"
#include "testutil.hpp"

extern char** environ;

namespace fs = std::filesystem;
using namespace pano::test;

namespace {

const std::string kScene = std::string(PANO_SOURCE_DIR) + "/scenes/attic/attic.gltf";
const std::string kLights = std::string(PANO_SOURCE_DIR) + "/pipeline/default.lights.json";

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// A running child: argv[0] is run as given (no PATH search), stdout/stderr to /dev/null;
// own process group when `group` (so a kill reaches its children too).
struct Child {
  pid_t pid = -1;
  explicit Child(const std::vector<std::string>& args, bool group = false) {
    std::vector<std::string> a = args;
    std::vector<char*> argv;
    for (auto& s : a) argv.push_back(s.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    posix_spawnattr_t at;
    posix_spawnattr_init(&at);
    if (group) {
      posix_spawnattr_setflags(&at, POSIX_SPAWN_SETPGROUP);
      posix_spawnattr_setpgroup(&at, 0);
    }
    if (posix_spawn(&pid, argv[0], &fa, &at, argv.data(), environ) != 0) pid = -1;
    posix_spawn_file_actions_destroy(&fa);
    posix_spawnattr_destroy(&at);
  }
  // The raw wait status.
  int wait() {
    int st = 0;
    waitpid(pid, &st, 0);
    return st;
  }
  bool exited() {
    int st = 0;
    return waitpid(pid, &st, WNOHANG) == pid ? (done_status = st, true) : false;
  }
  int done_status = -1;
};

// Waits (up to `seconds`) until pred() holds; false on timeout.
template <class F>
bool wait_for(F pred, double seconds) {
  auto t0 = std::chrono::steady_clock::now();
  while (!pred()) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > seconds)
      return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

size_t count_files(const std::string& dir, const std::regex& re) {
  size_t n = 0;
  std::error_code ec;
  if (!fs::exists(dir, ec)) return 0;
  for (auto it = fs::recursive_directory_iterator(dir, ec);
       it != fs::recursive_directory_iterator(); it.increment(ec))
    if (std::regex_match(it->path().filename().string(), re)) ++n;
  return n;
}

const std::regex kTmp(R"(\..*\.tmp\.[0-9]+)");
const std::regex kExr(R"([0-9]+\.exr)");

// The small pipeline the output-folder and memory cases start from: bake -> tiles -> fit ->
// pack, in one folder shared by the test cases (made once per process, only when needed:
// ctest runs each case in its own process).
class Faults : public ::testing::Test {
 protected:
  static std::string root;
  static void pipeline() {
    if (!root.empty()) return;
    root = temp_dir("faults");
    auto ok = [](const RunResult& r) {
      if (r.exit_code != 0) ADD_FAILURE() << r.err;
    };
    ok(run_tool("pano-bake", {kScene, "-o", root + "/bake", "--size", "64x16", "--grid",
                              "latlong:4x8", "--lights", kLights, "-q"}));
    ok(run_tool("pano-rebin", {root + "/bake", "-o", root + "/tiles", "-q"}));
    ok(run_tool("pano-shfit", {root + "/tiles", "-o", root + "/fit", "-k", "9", "-q"}));
    ok(run_tool("pano-pack", {root + "/fit", "-o", root + "/pack", "-q"}));
    std::ofstream(root + "/afile") << "a regular file, not a folder\n";
  }
  // Every command that writes, with its output folder `out`.
  static std::vector<std::pair<std::string, std::vector<std::string>>> writers(
      const std::string& out) {
    return {
        {"pano-bake", {kScene, "-o", out, "--size", "64x16", "--grid", "latlong:4x8", "-q"}},
        {"pano-rebin", {root + "/bake", "-o", out, "-q"}},
        {"pano-shfit", {root + "/tiles", "-o", out, "-k", "4", "-q"}},
        {"pano-pack", {root + "/fit", "-o", out, "-q"}},
        {"pano-ycube", {"-k", "4", "--size", "4", "-o", out, "-q"}},
        {"pano-relight", {root + "/fit", "--lights", kLights, "-o", out, "-q"}},
        {"pano-report", {root, "-o", out, "-q", "--fps-seconds", "0.01"}},
        {"pano-scenegen", {"-q", "sphere-plane", "-o", out + "/s.gltf"}},
    };
  }
};
std::string Faults::root;

// -o under a regular file (ENOTDIR; root ignores chmod, so a mode-0555 folder would not
// stop it): exit 3 and "<tool>: error: <path under afile>: ...", nothing written.
TEST_F(Faults, UnwritableOutputFolderExit3) {
  pipeline();
  const std::string out = root + "/afile/sub";
  for (auto& [tool, args] : writers(out)) {
    RunResult r = run_tool(tool, args);
    EXPECT_EQ(r.exit_code, 3) << tool << ": " << r.err;
    EXPECT_NE(r.err.find(tool + ": error: " + root + "/afile"), std::string::npos)
        << tool << ": " << r.err;
  }
  EXPECT_EQ(slurp(root + "/afile"), "a regular file, not a folder\n");
}

// /proc refuses new files even for root.
TEST_F(Faults, ProcOutputFolderExit3) {
  pipeline();
  for (auto& [tool, args] : writers("/proc/pano-faults")) {
    RunResult r = run_tool(tool, args);
    EXPECT_EQ(r.exit_code, 3) << tool << ": " << r.err;
    EXPECT_NE(r.err.find(tool + ": error: /proc/pano-faults"), std::string::npos)
        << tool << ": " << r.err;
  }
}

// A full disk: a 64 KiB tmpfs (needs mount rights; skipped with the reason otherwise). Every
// writer fails with exit 3 and leaves neither a temporary nor a final-looking output.
TEST_F(Faults, FullDiskExit3NoLeftovers) {
  pipeline();
  const std::string mnt = root + "/full";
  fs::create_directories(mnt);
  if (mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=64k") != 0)
    GTEST_SKIP() << "cannot mount a 64 KiB tmpfs here (" << std::strerror(errno)
                 << "): the disk-full case needs mount rights";
  struct Unmount {
    std::string m;
    ~Unmount() { umount(m.c_str()); }
  } guard{mnt};
  // Fill it but for a few KiB, so that even the small outputs do not fit.
  {
    std::ofstream f(mnt + "/filler", std::ios::binary);
    std::string block(4096, 'x');
    for (int i = 0; i < 15 && f; ++i) f.write(block.data(), std::streamsize(block.size()));
  }
  for (auto& [tool, args] : writers(mnt + "/out")) {
    RunResult r = run_tool(tool, args);
    EXPECT_EQ(r.exit_code, 3) << tool << ": " << r.err;
    EXPECT_NE(r.err.find(tool + ": error: " + mnt), std::string::npos) << tool << ": " << r.err;
    EXPECT_EQ(count_files(mnt, kTmp), 0u) << tool;
  }
  for (const char* done : {"manifest.json", "tiles.json", "fit.json", "pack.json", "ycube.json",
                           "relight.json", "report.json"})
    EXPECT_EQ(count_files(mnt, std::regex(done)), 0u) << done;
}

// Sends `sig` to a bake once its first per-light image exists: it dies by the signal and
// leaves no temporary and no manifest.json.
void bake_signal(const std::string& dir, int sig) {
  const std::string out = dir + "/bake";
  Child c({bin_path("pano-bake"), kScene, "-o", out, "--size", "512x128", "--grid", "latlong:16x32",
           "-q", "--threads", "2"});
  ASSERT_GT(c.pid, 0);
  ASSERT_TRUE(wait_for([&] { return count_files(out + "/ref", kExr) >= 2 || c.exited(); }, 30));
  ASSERT_FALSE(c.done_status != -1) << "the bake ended before the signal";
  kill(c.pid, sig);
  int st = c.wait();
  EXPECT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == sig) << "status " << st;
  EXPECT_EQ(count_files(out, kTmp), 0u);
  EXPECT_FALSE(fs::exists(out + "/manifest.json"));
  EXPECT_LT(count_files(out + "/ref", kExr), 512u);  // it was stopped in the middle
}

TEST_F(Faults, BakeSigint) {
  bake_signal(temp_dir("faults-bake-int"), SIGINT);
}
TEST_F(Faults, BakeSigterm) {
  bake_signal(temp_dir("faults-bake-term"), SIGTERM);
}

// The fused tile-major bake (--tiles --no-ref): SIGTERM while tiles.bin is being filled.
TEST_F(Faults, FusedTileBakeSigterm) {
  const std::string dir = temp_dir("faults-fused");
  Child c({bin_path("pano-bake"), kScene, "-o", dir + "/bake", "--size", "512x128", "--grid",
           "latlong:16x32", "--no-ref", "--tiles", dir + "/tiles", "-q"});
  ASSERT_GT(c.pid, 0);
  ASSERT_TRUE(wait_for([&] { return count_files(dir + "/tiles", kTmp) >= 1 || c.exited(); }, 30));
  ASSERT_FALSE(c.done_status != -1) << "the bake ended before the signal";
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  kill(c.pid, SIGTERM);
  int st = c.wait();
  EXPECT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == SIGTERM) << "status " << st;
  EXPECT_EQ(count_files(dir, kTmp), 0u);
  for (const char* f : {"/bake/manifest.json", "/tiles/tiles.json", "/tiles/tiles.bin"})
    EXPECT_FALSE(fs::exists(dir + f)) << f;
}

// The fused tile store is the same bytes at --threads 1 and 2 (the ref/ path, rebin and fit
// are compared in test_bake_cli.cpp and test_rebin.cpp).
TEST_F(Faults, FusedTileBakeThreadDeterminism) {
  const std::string dir = temp_dir("faults-fused-threads");
  for (const char* t : {"1", "2"}) {
    const std::string d = dir + "/t" + t;
    RunResult r = run_tool(
        "pano-bake", {kScene, "-o", d + "/bake", "--size", "64x16", "--grid", "latlong:4x8",
                      "--no-ref", "--tiles", d + "/tiles", "--tile", "8x4", "--threads", t, "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  for (const char* f : {"/tiles/tiles.bin", "/tiles/tiles.json", "/bake/manifest.json",
                        "/bake/points.exr", "/bake/depth.exr"}) {
    const std::string a = slurp(dir + "/t1" + f), b = slurp(dir + "/t2" + f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_TRUE(a == b) << f << " differs between --threads 1 and 2";
  }
}

// Rebin of a 512-light bake; the signal arrives while tiles.bin is being written.
TEST_F(Faults, RebinSigintSigterm) {
  const std::string dir = temp_dir("faults-rebin");
  RunResult b = run_tool("pano-bake", {kScene, "-o", dir + "/bake", "--size", "512x128", "--grid",
                                       "latlong:16x32", "-q"});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  for (int sig : {SIGINT, SIGTERM}) {
    const std::string out = dir + "/tiles" + std::to_string(sig);
    Child c({bin_path("pano-rebin"), dir + "/bake", "-o", out, "-q", "--tile", "8x8"});
    ASSERT_GT(c.pid, 0);
    ASSERT_TRUE(wait_for([&] { return count_files(out, kTmp) >= 1 || c.exited(); }, 30));
    ASSERT_FALSE(c.done_status != -1) << "the rebin ended before the signal";
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    kill(c.pid, sig);
    int st = c.wait();
    EXPECT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == sig) << "status " << st;
    EXPECT_EQ(count_files(out, kTmp), 0u) << sig;
    EXPECT_FALSE(fs::exists(out + "/tiles.json")) << sig;
    EXPECT_FALSE(fs::exists(out + "/tiles.bin")) << sig;
  }
}

// kill -9 of make (and its bake) in the middle of the bake; make again resumes, and the bake
// equals an uninterrupted one byte for byte (same OUT, so recorded paths agree).
TEST_F(Faults, Kill9UnderMakeResumes) {
  const std::string dir = temp_dir("faults-make");
  const std::string scene = small_scene(dir);
  const std::string out = dir + "/out";
  const std::string vars = " BIN=" + shq(PANO_BIN_DIR) + " SCENE=" + shq(scene) +
                           " OUT=" + shq(out) +
                           " SIZE=256x64 GRID=latlong:16x32 CAMERA=viewpoint THREADS=2 Q=-q";
  const std::string make = "make --no-print-directory -C " + shq(PANO_SOURCE_DIR) +
                           " -f Makefile.assets" + vars + " bake";
  ShellResult full = run_shell(make);
  ASSERT_EQ(full.exit_code, 0) << full.output;
  const std::vector<std::string> files = {"manifest.json", "depth.exr",    "points.exr",
                                          "ref/0000.exr",  "ref/0255.exr", "ref/0511.exr"};
  std::vector<std::string> want;
  for (auto& f : files) want.push_back(slurp(out + "/bake/" + f));
  fs::remove_all(out);

  Child c({"/bin/sh", "-c", make}, /*group=*/true);
  ASSERT_GT(c.pid, 0);
  ASSERT_TRUE(
      wait_for([&] { return count_files(out + "/bake/ref", kExr) >= 3 || c.exited(); }, 30));
  ASSERT_FALSE(c.done_status != -1) << "make ended before the kill";
  kill(-c.pid, SIGKILL);
  c.wait();
  // Let the killed bake's threads go (the group is gone once its members are reaped).
  ASSERT_TRUE(wait_for([&] { return kill(-c.pid, 0) != 0; }, 10));
  EXPECT_FALSE(fs::exists(out + "/bake/manifest.json"));

  ShellResult again = run_shell(make);
  ASSERT_EQ(again.exit_code, 0) << again.output;
  for (size_t i = 0; i < files.size(); ++i)
    EXPECT_TRUE(slurp(out + "/bake/" + files[i]) == want[i]) << files[i] << " differs";
  // The bake removes dead processes' temporaries of its outputs before it starts.
  EXPECT_EQ(count_files(out + "/bake", kTmp), 0u);
}

// --max-memory: the estimated peak over the cap is refused up front (exit 1, usage: the
// request, not the input, is at fault), the message gives the estimate, nothing is written;
// a generous cap runs.
TEST_F(Faults, MaxMemoryRefusedUpFront) {
  pipeline();
  const std::string dir = temp_dir("faults-mem");
  struct Case {
    std::string tool;
    std::vector<std::string> args;
  };
  std::vector<Case> cases = {
      {"pano-bake", {kScene, "--size", "4096x1024", "--grid", "latlong:16x32", "-q"}},
      {"pano-rebin", {root + "/bake", "-q"}},
      {"pano-shfit", {root + "/tiles", "-k", "9", "-q"}},
      {"pano-relight", {root + "/fit", "--lights", kLights, "-q"}},
  };
  int i = 0;
  for (auto& c : cases) {
    const std::string out = dir + "/o" + std::to_string(i++);
    std::vector<std::string> a = c.args;
    a.insert(a.end(), {"-o", out, "--max-memory", "64K"});
    RunResult r = run_tool(c.tool, a);
    EXPECT_EQ(r.exit_code, 1) << c.tool << ": " << r.err;
    EXPECT_NE(r.err.find("estimated"), std::string::npos) << c.tool << ": " << r.err;
    EXPECT_NE(r.err.find("--max-memory"), std::string::npos) << c.tool << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.tool << " wrote " << out;
  }
  // The cap parses like rebin's --max-memory (bytes, K, M, G); a bad one is a usage error.
  RunResult bad =
      run_tool("pano-shfit", {root + "/tiles", "-o", dir + "/bad", "--max-memory", "lots", "-q"});
  EXPECT_EQ(bad.exit_code, 1) << bad.err;
  // 4096x1024 at 1G does not fit either: the estimate scales with the panorama.
  RunResult big = run_tool("pano-bake", {kScene, "--size", "4096x1024", "-o", dir + "/big",
                                         "--max-memory", "100M", "-q"});
  EXPECT_EQ(big.exit_code, 1) << big.err;
  // Generous caps run (the small pipeline).
  EXPECT_EQ(run_tool("pano-shfit",
                     {root + "/tiles", "-o", dir + "/fitok", "-k", "4", "--max-memory", "1G", "-q"})
                .exit_code,
            0);
  EXPECT_EQ(run_tool("pano-relight", {root + "/fit", "--lights", kLights, "-o", dir + "/rok",
                                      "--max-memory", "1G", "-q"})
                .exit_code,
            0);
  EXPECT_EQ(run_tool("pano-rebin", {root + "/bake", "-o", dir + "/tok", "--max-memory", "1G", "-q"})
                .exit_code,
            0);
  EXPECT_EQ(run_tool("pano-bake", {kScene, "-o", dir + "/bok", "--size", "64x16", "--grid",
                                   "latlong:4x8", "--max-memory", "1G", "-q"})
                .exit_code,
            0);
}

}  // namespace
