// Progress bar with ETA on stderr (progress.hpp).
#include "panorelight/core/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace pano {

Progress::Progress(std::string label, uint64_t total, bool enabled)
    : label_(std::move(label)), total_(total), enabled_(enabled) {
  start_ = last_ = std::chrono::steady_clock::now();
}

Progress::~Progress() {
  finish();
}

bool Progress::stderr_is_tty() {
  return isatty(STDERR_FILENO) == 1;
}

void Progress::set_total(uint64_t total, std::string label) {
  std::lock_guard<std::mutex> lock(mu_);
  total_ = total;
  done_ = 0;
  finished_ = false;
  if (!label.empty()) label_ = std::move(label);
  start_ = last_ = std::chrono::steady_clock::now();
}

void Progress::advance(uint64_t n) {
  done_ += n;
  if (!enabled_) return;
  auto now = std::chrono::steady_clock::now();
  if (now - last_ < std::chrono::milliseconds(100)) return;
  std::lock_guard<std::mutex> lock(mu_);
  if (now - last_ < std::chrono::milliseconds(100)) return;
  last_ = now;
  draw(false);
}

void Progress::finish() {
  if (!enabled_ || finished_) return;
  std::lock_guard<std::mutex> lock(mu_);
  finished_ = true;
  draw(true);
  std::fputc('\n', stderr);
}

void Progress::draw(bool final) {
  uint64_t d = final ? total_ : done_.load();
  double frac = total_ ? double(d) / double(total_) : 1.0;
  double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  double eta = frac > 0 ? el * (1.0 - frac) / frac : 0.0;
  const int width = 30;
  int fill = int(frac * width + 0.5);
  char bar[width + 1];
  for (int i = 0; i < width; ++i) bar[i] = i < fill ? '#' : '-';
  bar[width] = 0;
  std::fprintf(stderr, "\r%s [%s] %5.1f%%  %.1fs elapsed, ETA %.1fs   ", label_.c_str(), bar,
               100.0 * frac, el, eta);
  std::fflush(stderr);
}

}  // namespace pano
