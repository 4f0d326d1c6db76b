#include "harness/common.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>

namespace pcl_spinrec::bench {

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string dataDir() {
  const char* env = std::getenv("PCL_SPINREC_DATA_DIR");
  return env && *env ? std::string(env) : std::string(PCL_SPINREC_DATA_DIR);
}

std::string dataPath(const std::string& relative) {
  return (std::filesystem::path(dataDir()) / relative).string();
}

bool fail(std::string* why, const std::string& message) {
  *why = message;
  return false;
}

std::string fmt(const char* format, double x) {
  if (!std::isfinite(x)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, format, x);
  return b;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace pcl_spinrec::bench
