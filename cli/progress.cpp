#include "progress.hpp"

#include <cstdio>

#include "common.hpp"

namespace geardyn::cli {

ProgressBar::ProgressBar(std::string unit)
    : unit_(std::move(unit)), active_(stderr_is_terminal()), start_(std::chrono::steady_clock::now()) {}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::update(double done, double total) {
  if (!active_ || total <= 0) return;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double frac = done / total;
  const int width = 30, fill = static_cast<int>(frac * width + 0.5);
  std::string bar(static_cast<std::size_t>(fill), '#');
  bar.resize(width, '-');
  const double rate = elapsed > 0 ? done / elapsed : 0.0;
  const double eta = rate > 0 ? (total - done) / rate : 0.0;
  std::fprintf(stderr, "\r[%s] %5.1f%%  %.6g/%.6g %s  %.3g %s/s  ETA %.0f s   ", bar.c_str(), 100 * frac, done, total,
               unit_.c_str(), rate, unit_.c_str(), eta);
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressBar::finish() {
  if (drawn_) std::fprintf(stderr, "\r%*s\r", 100, "");
  drawn_ = false;
}

}  // namespace geardyn::cli
