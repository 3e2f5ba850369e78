// panorelight — progress reporting. Long work reports through a Progress; tools create a
// bar on stderr (with ETA), enabled by pano::Cli::progress() (tools/common: quiet with -q or
// when stderr is not a terminal, asked there only).
#pragma once
#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace pano {

class Progress {
 public:
  // enabled=false makes every call a no-op (the default for library users and tests);
  // enabled=true draws on stderr whatever it is.
  Progress(std::string label = "", uint64_t total = 0, bool enabled = false);
  ~Progress();
  void set_total(uint64_t total, std::string label = "");
  void advance(uint64_t n = 1);  // thread-safe
  void finish();
  static bool stderr_is_tty();

 private:
  void draw(bool final);
  std::string label_;
  std::atomic<uint64_t> done_{0};
  uint64_t total_ = 0;
  bool enabled_ = false, finished_ = false;
  std::chrono::steady_clock::time_point start_, last_;
  std::mutex mu_;
};

}  // namespace pano
