// loadPointCloud() on arbitrary bytes: byte 0 picks .pcd or .ply, the rest is the file.
#include <cstdint>
#include <string>

#include "fuzz_pcl_util.h"
#include "pcl_spinrec/mesh/mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const bool quiet = (pcl_spinrec::fuzz::quietPcl(), true);
  (void)quiet;
  const std::string path =
      pcl_spinrec::fuzz::writeScratch(data + 1, size - 1, (data[0] & 1) ? "ply" : "pcd");
  pcl::PointCloud<pcl::PointNormal> cloud;
  pcl_spinrec::CloudLoadReport report;
  std::string error;
  const bool ok = pcl_spinrec::loadPointCloud(path, cloud, &report, &error);
  if (!ok && error.empty()) __builtin_trap();
  if (ok) {
    if (cloud.size() != static_cast<std::size_t>(cloud.width) * cloud.height) __builtin_trap();
    for (const auto& p : cloud) {
      const float n = p.getNormalVector3fMap().norm();
      // Normals are unit or NaN.
      if (std::isfinite(n) && std::abs(n - 1.f) > 1e-3f) __builtin_trap();
    }
  }
  return 0;
}
