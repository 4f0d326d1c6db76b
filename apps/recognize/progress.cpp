#include "progress.h"

#include <algorithm>
#include <cmath>

namespace pcl_spinrec::app {

Progress::Progress(std::FILE* stream, bool terminal, bool quiet)
    : stream_(stream), terminal_(terminal), quiet_(quiet) {}

void Progress::update(const std::string& stage, double fraction) {
  if (quiet_) return;
  if (!(fraction >= 0.0)) fraction = 0.0;  // NaN too
  fraction = std::min(fraction, 1.0);
  if (stage != stage_) {
    finish();
    stage_ = stage;
    start_ = std::chrono::steady_clock::now();
    if (!terminal_) std::fprintf(stream_, "%s ...\n", stage_.c_str());
  }
  if (terminal_) {
    const int percent = static_cast<int>(std::floor(fraction * 100.0));
    if (percent != shown_percent_) {
      constexpr int kWidth = 30;
      const int filled = static_cast<int>(std::floor(fraction * kWidth));
      std::fprintf(stream_, "\r%-20s [%s%s] %3d%%", stage_.c_str(),
                   std::string(filled, '#').c_str(), std::string(kWidth - filled, ' ').c_str(),
                   percent);
      shown_percent_ = percent;
    }
  }
  std::fflush(stream_);
}

void Progress::finish() {
  if (quiet_ || stage_.empty()) return;
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (terminal_)
    std::fprintf(stream_, "\r%-20s [%s] %.2f s\n", stage_.c_str(), std::string(30, '#').c_str(),
                 seconds);
  else
    std::fprintf(stream_, "%s: done in %.2f s\n", stage_.c_str(), seconds);
  std::fflush(stream_);
  stage_.clear();
  shown_percent_ = -1;
}

void Progress::line(const std::string& text) {
  if (quiet_) return;
  finish();
  std::fprintf(stream_, "%s\n", text.c_str());
  std::fflush(stream_);
}

}  // namespace pcl_spinrec::app
