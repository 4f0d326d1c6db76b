#pragma once
// PCL side of the fuzz helpers.

#include <pcl/console/print.h>

#include <optional>
#include <string>

#include "fuzz_util.h"
#include "pcl_spinrec/mesh/mesh_io.h"

namespace pcl_spinrec::fuzz {

/// Silences PCL's console (PCL_ERROR from rejected inputs is expected, thousands per second).
inline void quietPcl() { pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS); }

/// Loads a scanner file as a mesh (`as_mesh`) or a cloud with the given scan and shift, and traps
/// on what a loader must never do: fail without a message, or succeed with an empty result,
/// non-finite vertices, a cloud whose size is not width x height, or a non-finite shift.
inline void loadScanChecked(const std::string& path, bool as_mesh, int scan,
                            const std::optional<Eigen::Vector3d>& shift) {
  std::string error;
  if (as_mesh) {
    TriangleMesh mesh;
    MeshLoadOptions options;
    options.scan = scan;
    options.shift = shift;
    MeshLoadReport report;
    const bool ok = loadMesh(path, mesh, options, &report, &error);
    if (!ok && error.empty()) __builtin_trap();
    if (ok) {
      if (mesh.numTriangles() == 0 || !report.shift.allFinite()) __builtin_trap();
      for (const auto& v : mesh.vertices())
        if (!v.allFinite()) __builtin_trap();
    }
    return;
  }
  pcl::PointCloud<pcl::PointNormal> cloud;
  CloudLoadOptions options;
  options.scan = scan;
  options.shift = shift;
  CloudLoadReport report;
  const bool ok = loadPointCloud(path, cloud, options, &report, &error);
  if (!ok && error.empty()) __builtin_trap();
  if (ok) {
    if (cloud.empty() || cloud.size() != static_cast<std::size_t>(cloud.width) * cloud.height)
      __builtin_trap();
    if (!report.shift.allFinite()) __builtin_trap();
  }
}

}  // namespace pcl_spinrec::fuzz
