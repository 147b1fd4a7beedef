// geardyn CLI — a progress bar on stderr, drawn only when stderr is a terminal.
#pragma once

#include <chrono>
#include <string>

namespace geardyn::cli {

class ProgressBar {
 public:
  /// `unit` names what is counted ("points", "s simulated").
  explicit ProgressBar(std::string unit);
  ~ProgressBar();
  /// done of total; prints the rate and ETA. Cheap when not a terminal (does nothing).
  void update(double done, double total);
  /// Clears the line.
  void finish();

 private:
  std::string unit_;
  bool active_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace geardyn::cli
