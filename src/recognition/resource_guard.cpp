#include "pcl_spinrec/core/resource_guard.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace pcl_spinrec {

std::uint64_t physicalMemoryBytes() {
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page_size = sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page_size <= 0) return 0;
  return static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page_size);
}

std::uint64_t memoryBudgetBytes(std::uint64_t max_memory_bytes) {
  if (max_memory_bytes > 0) return max_memory_bytes;
  const std::uint64_t physical = physicalMemoryBytes();
  return physical > 0 ? physical / 2 : (std::uint64_t{4} << 30);
}

std::string formatBytes(double bytes) {
  char buf[64];
  if (!std::isfinite(bytes)) return "more than 10^308 B";
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  int u = 0;
  double v = bytes;
  while (v >= 1024.0 && u < 6) {
    v /= 1024.0;
    ++u;
  }
  if (u == 0)
    std::snprintf(buf, sizeof buf, "%.0f B", v);
  else if (v >= 1024.0)
    std::snprintf(buf, sizeof buf, "%.3g %s", v, units[u]);
  else
    std::snprintf(buf, sizeof buf, "%.1f %s", v, units[u]);
  return buf;
}

bool checkMemoryBudget(const std::string& what, double estimate_bytes, const std::string& detail,
                       std::uint64_t max_memory_bytes, std::string* why) {
  const std::uint64_t budget = memoryBudgetBytes(max_memory_bytes);
  // NaN estimates (from NaN inputs) are refused too.
  if (estimate_bytes <= static_cast<double>(budget)) return true;
  if (why)
    *why = what + " would need about " + formatBytes(estimate_bytes) + " (" + detail +
           "), more than the memory budget max_memory_bytes = " +
           formatBytes(static_cast<double>(budget)) +
           (max_memory_bytes == 0 ? std::string(" (half of the physical memory)") : std::string()) +
           "; use a larger sampling interval or a larger budget";
  return false;
}

}  // namespace pcl_spinrec
