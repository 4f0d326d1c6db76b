#pragma once
/// \file progress.h
/// Progress of the long stages on stderr: on a terminal one bar per stage, redrawn in place;
/// otherwise (a log file, a pipe, CI) one plain line when a stage starts and one when it ends,
/// never a carriage return.

#include <chrono>
#include <cstdio>
#include <string>

namespace pcl_spinrec::app {

class Progress {
 public:
  /// `terminal`: draw bars (pass isatty(fileno(stream))). `quiet`: print nothing at all.
  Progress(std::FILE* stream, bool terminal, bool quiet);
  ~Progress() { finish(); }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// Stage `stage` is `fraction` (clamped to [0, 1]) done. A new stage name ends the previous
  /// stage. Bars are redrawn only when the shown percentage changes.
  void update(const std::string& stage, double fraction);
  /// Ends the current stage (if any): the bar's line is completed, or "stage: done" printed.
  void finish();
  /// A message line (ends the current stage first so it never lands inside a bar).
  void line(const std::string& text);

 private:
  std::FILE* stream_;
  bool terminal_, quiet_;
  std::string stage_;
  int shown_percent_ = -1;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace pcl_spinrec::app
