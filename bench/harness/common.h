#pragma once
/// \file common.h
/// What every part of pcl_spinrec_bench shares: the JSON type, the clock, the data folder and
/// the number formatting of the reports.
#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace pcl_spinrec::bench {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

/// Seconds from `t0` to now.
double since(Clock::time_point t0);

/// The shared data folder: $PCL_SPINREC_DATA_DIR, else the one CMake was given.
std::string dataDir();
/// `relative` in the data folder.
std::string dataPath(const std::string& relative);

/// Sets `*why` to `message` and returns false.
bool fail(std::string* why, const std::string& message);

/// `x` printed with the printf format `format`; "-" when `x` is not finite.
std::string fmt(const char* format, double x);

/// The median of `v` (the mean of the middle two for an even count); NaN when empty.
double median(std::vector<double> v);

}  // namespace pcl_spinrec::bench
