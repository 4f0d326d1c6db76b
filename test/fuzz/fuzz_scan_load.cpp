// The scanner-format readers on arbitrary bytes: byte 0 picks PTX or LAS (bit 0), a mesh or a
// cloud (bit 1), the scan to load (bits 2-3: -1, 0, 1, 2) and a given or automatic shift (bit
// 4); the rest is the file.
#include <cmath>
#include <cstdint>
#include <string>

#include "fuzz_pcl_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const bool quiet = (pcl_spinrec::fuzz::quietPcl(), true);
  (void)quiet;
  const std::uint8_t selector = data[0];
  const std::string path =
      pcl_spinrec::fuzz::writeScratch(data + 1, size - 1, (selector & 1) ? "las" : "ptx");
  const int scan = static_cast<int>((selector >> 2) & 3) - 1;
  std::optional<Eigen::Vector3d> shift;
  if (selector & 16) shift = Eigen::Vector3d(1e5, -2e5, 3.5);
  pcl_spinrec::fuzz::loadScanChecked(path, (selector & 2) != 0, scan, shift);
  return 0;
}
