// loadPointCloud() on arbitrary bytes: byte 0 picks the extension (bits 0-1: .pcd, .ply, .xyz,
// .pts) and an automatic or given shift (bit 2), the rest is the file. A .pcd also goes through
// loadPcdGrid() and, as a block of its grid, through loadMesh() (bits 3-7: the block's corner).
#include <cstdint>
#include <string>

#include "fuzz_pcl_util.h"
#include "pcl_spinrec/mesh/mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const bool quiet = (pcl_spinrec::fuzz::quietPcl(), true);
  (void)quiet;
  static const char* const kExtensions[4] = {"pcd", "ply", "xyz", "pts"};
  const std::string path =
      pcl_spinrec::fuzz::writeScratch(data + 1, size - 1, kExtensions[data[0] & 3]);
  pcl::PointCloud<pcl::PointNormal> cloud;
  pcl_spinrec::CloudLoadReport report;
  pcl_spinrec::CloudLoadOptions options;
  if (data[0] & 4) options.shift = Eigen::Vector3d(1e5, -2e5, 3.5);
  std::string error;
  const bool ok = pcl_spinrec::loadPointCloud(path, cloud, options, &report, &error);
  if (!ok && error.empty()) __builtin_trap();
  if (ok) {
    if (!report.shift.allFinite()) __builtin_trap();
    if (options.shift && report.format != "pcd" && report.format != "ply" &&
        report.shift != *options.shift)
      __builtin_trap();
    if (cloud.size() != static_cast<std::size_t>(cloud.width) * cloud.height) __builtin_trap();
    for (const auto& p : cloud) {
      const float n = p.getNormalVector3fMap().norm();
      // Normals are unit or NaN.
      if (std::isfinite(n) && std::abs(n - 1.f) > 1e-3f) __builtin_trap();
    }
  }
  if ((data[0] & 3) == 0) {
    // The grid readers that tiles use: the whole grid, then a block of it meshed near a box.
    pcl::PointCloud<pcl::PointXYZ> grid;
    error.clear();
    if (pcl_spinrec::loadPcdGrid(path, grid, std::nullopt, &error)) {
      if (grid.size() != static_cast<std::size_t>(grid.width) * grid.height || grid.height < 2)
        __builtin_trap();
    } else if (error.empty()) {
      __builtin_trap();
    }
    pcl_spinrec::MeshLoadOptions mesh_options;
    const std::size_t corner = data[0] >> 3;
    mesh_options.grid_window = pcl_spinrec::GridWindow{corner % 4, 3, corner / 4, 3};
    mesh_options.grid_keep_box =
        std::make_pair(Eigen::Vector3f(-1.f, -1.f, -1.f), Eigen::Vector3f(1.f, 1.f, 1.f));
    pcl_spinrec::TriangleMesh mesh;
    error.clear();
    if (!pcl_spinrec::loadMesh(path, mesh, mesh_options, nullptr, &error) && error.empty())
      __builtin_trap();
  }
  return 0;
}
