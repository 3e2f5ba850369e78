// Atomic output files and signal cleanup (fsutil.hpp).
#include "panorelight/core/fsutil.hpp"

#include <fcntl.h>
#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>

#include "panorelight/core/error.hpp"

namespace fs = std::filesystem;

namespace pano {
namespace {

// Live temporaries. The signal handler reads a fixed array (no allocation in the handler).
constexpr int kMaxLive = 4096;
char g_live[kMaxLive][512];
volatile sig_atomic_t g_live_used[kMaxLive];
std::mutex g_mu;

// Set by the signal handler: from then on no thread registers (and so creates) a temporary.
volatile sig_atomic_t g_dying = 0;

int register_tmp(const std::string& p) {
  while (g_dying) pause();  // the process is about to die by its signal
  std::lock_guard<std::mutex> lock(g_mu);
  for (int i = 0; i < kMaxLive; ++i) {
    if (!g_live_used[i]) {
      std::snprintf(g_live[i], sizeof g_live[i], "%s", p.c_str());
      g_live_used[i] = 1;
      return i;
    }
  }
  return -1;
}

void unregister_tmp(int slot) {
  if (slot < 0) return;
  std::lock_guard<std::mutex> lock(g_mu);
  g_live_used[slot] = 0;
}

// Other threads keep running until the process dies: a temporary registered before the signal
// may be created (opened) after the first pass. So: no new registrations, a pass, a pause for
// the files being opened, a second pass, then the default action.
extern "C" void pano_cleanup_handler(int sig) {
  g_dying = 1;
  for (int pass = 0; pass < 2; ++pass) {
    for (int i = 0; i < kMaxLive; ++i)
      if (g_live_used[i]) unlink(g_live[i]);
    if (pass == 0) {
      const timespec t{0, 50 * 1000 * 1000};  // 50 ms
      nanosleep(&t, nullptr);
    }
  }
  signal(sig, SIG_DFL);
  raise(sig);
}

std::string errno_text() {
  return std::strerror(errno);
}

}  // namespace

AtomicFile::AtomicFile(std::string final_path) : final_(std::move(final_path)) {
  fs::path p(final_);
  fs::path dir = p.parent_path();
  std::string name = p.filename().string();
  tmp_ = (dir / ("." + name + ".tmp." + std::to_string(getpid()))).string();
  slot_hint_ = register_tmp(tmp_);
}

AtomicFile::~AtomicFile() {
  if (!committed_) unlink(tmp_.c_str());
  unregister_tmp(slot_hint_);
}

void AtomicFile::commit() {
  if (std::rename(tmp_.c_str(), final_.c_str()) != 0)
    throw_io(final_, "cannot rename temporary file into place: {}", errno_text());
  committed_ = true;
}

void install_signal_cleanup() {
  struct sigaction sa {};
  sa.sa_handler = pano_cleanup_handler;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGHUP, &sa, nullptr);
}

std::string path_join(const std::string& dir, const std::string& name) {
  return (fs::path(dir) / name).string();
}

void write_file_atomic(const std::string& path, std::string_view bytes) {
  AtomicFile af(path);
  {
    std::ofstream f(af.tmp_path(), std::ios::binary | std::ios::trunc);
    if (!f) throw_io(path, "cannot open for writing: {}", errno_text());
    f.write(bytes.data(), std::streamsize(bytes.size()));
    f.flush();
    if (!f) throw_io(path, "write failed (disk full?)");
  }
  af.commit();
}

void copy_file_atomic(const std::string& from, const std::string& to, const std::string& why) {
  std::error_code ec;
  if (!fs::exists(from, ec)) throw_io(from, "no such file ({})", why);
  AtomicFile af(to);
  fs::copy_file(from, af.tmp_path(), fs::copy_options::overwrite_existing, ec);
  if (ec) throw_io(to, "cannot copy from {}: {}", from, ec.message());
  af.commit();
}

void link_or_copy_atomic(const std::string& from, const std::string& to, const std::string& why) {
  std::error_code ec;
  if (!fs::exists(from, ec)) throw_io(from, "no such file ({})", why);
  AtomicFile af(to);
  fs::remove(af.tmp_path(), ec);
  fs::create_hard_link(from, af.tmp_path(), ec);
  if (ec) {
    fs::copy_file(from, af.tmp_path(), fs::copy_options::overwrite_existing, ec);
    if (ec) throw_io(to, "cannot copy from {}: {}", from, ec.message());
  }
  af.commit();
}

std::string read_file(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw_io(path, "no such file");
  if (fs::is_directory(path, ec)) throw_io(path, "is a directory, expected a file");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw_io(path, "cannot open for reading: {}", errno_text());
  std::string s((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (f.bad()) throw_io(path, "read failed");
  return s;
}

void make_dirs(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw_io(dir, "cannot create directory: {}", ec.message());
  if (!fs::is_directory(dir, ec)) throw_io(dir, "not a directory");
}

int remove_stale_temporaries(const std::string& dir) {
  std::error_code ec;
  int n = 0;
  for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator();
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    size_t at = name.rfind(".tmp.");
    if (name.empty() || name[0] != '.' || at == std::string::npos || at + 5 >= name.size() ||
        name.find_first_not_of("0123456789", at + 5) != std::string::npos)
      continue;
    long pid = std::strtol(name.c_str() + at + 5, nullptr, 10);
    if (pid <= 0 || pid == long(getpid())) continue;
    if (::kill(pid_t(pid), 0) == 0 || errno != ESRCH) continue;  // alive (or not ours to ask)
    std::error_code rm;
    if (fs::remove(it->path(), rm)) ++n;
  }
  return n;
}

void check_writable_dir(const std::string& dir) {
  std::string probe = path_join(dir, ".pano-probe." + std::to_string(getpid()));
  int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw_io(dir, "output folder is not writable: {}", errno_text());
  ::close(fd);
  unlink(probe.c_str());
}

}  // namespace pano
