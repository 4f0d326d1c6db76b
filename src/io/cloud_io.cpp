// loadPointCloud(): PCD through PCL's reader (after our header check), PLY vertices through our
// PLY parser.
#include <cmath>
#include <limits>

#include "cloud_fields.h"
#include "io_common.h"
#include "mesh_readers.h"
#include "pcl_spinrec/mesh/mesh_io.h"

namespace pcl_spinrec {
namespace {

// Unit length for finite non-zero normals (the UWA PLY stores them unnormalised), NaN otherwise.
// In double: the squares of float components below ~1e-19 are denormal or zero in float, and
// the "unit" result was then off by percents (found by fuzz_cloud_load).
Eigen::Vector3f unitOrNan(const Eigen::Vector3f& n) {
  const Eigen::Vector3d d = n.cast<double>();
  const double len = d.norm();
  if (len > 0.0 && std::isfinite(len)) return (d / len).cast<float>();
  return Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
}

}  // namespace

bool loadPointCloud(const std::string& path, pcl::PointCloud<pcl::PointNormal>& cloud,
                    CloudLoadReport* report_out, std::string* error) {
  cloud.clear();
  CloudLoadReport report;
  report.path = path;
  auto failWith = [&](const std::string& problem, const char* hint) {
    if (error) *error = io_detail::errorMessage("loadPointCloud", path, problem, hint);
    if (report_out) *report_out = report;
    return false;
  };
  report.format = io_detail::lowerExtension(path);
  if (report.format != "pcd" && report.format != "ply")
    return failWith("unknown extension '" + report.format + "'",
                    "Supported: .pcd .ply (for meshes use pcl_spinrec::loadMesh())");
  std::string bytes, why;
  if (!io_detail::readFileBytes(path, bytes, &why)) return failWith(why, "Check the path");
  if (bytes.empty()) return failWith("the file is empty (0 bytes)", "");

  const float nan = std::numeric_limits<float>::quiet_NaN();
  if (report.format == "ply") {
    io_detail::RawMesh raw;
    if (!io_detail::readPly(bytes, raw, &why)) return failWith(why, "Re-export or repair the file");
    if (raw.has_face_element)
      report.warnings.push_back("the PLY has faces; only its vertices were loaded");
    report.has_normals = !raw.normals.empty();
    cloud.resize(raw.vertices.size());
    for (std::size_t i = 0; i < raw.vertices.size(); ++i) {
      cloud[i].getVector3fMap() = raw.vertices[i];
      cloud[i].getNormalVector3fMap() =
          report.has_normals ? unitOrNan(raw.normals[i]) : Eigen::Vector3f::Constant(nan);
      cloud[i].curvature = 0.f;
    }
  } else {
    pcl::PCLPointCloud2 blob;
    if (!io_detail::readPcd(path, bytes, blob, report.viewpoint, &why))
      return failWith(why, "Re-export or repair the file");
    std::vector<float> x, y, z, nx, ny, nz;
    if (!io_detail::readFloatField(blob, "x", x) || !io_detail::readFloatField(blob, "y", y) ||
        !io_detail::readFloatField(blob, "z", z))
      return failWith("the PCD file has no x, y, z fields", "");
    report.has_normals = io_detail::readFloatField(blob, "normal_x", nx) &&
                         io_detail::readFloatField(blob, "normal_y", ny) &&
                         io_detail::readFloatField(blob, "normal_z", nz);
    cloud.resize(x.size());
    cloud.width = blob.width;
    cloud.height = blob.height;
    for (std::size_t i = 0; i < x.size(); ++i) {
      cloud[i].getVector3fMap() << x[i], y[i], z[i];
      cloud[i].getNormalVector3fMap() = report.has_normals
                                            ? unitOrNan(Eigen::Vector3f(nx[i], ny[i], nz[i]))
                                            : Eigen::Vector3f::Constant(nan);
      cloud[i].curvature = 0.f;
    }
    cloud.sensor_origin_.head<3>() = report.viewpoint;
    cloud.sensor_origin_[3] = 0.f;
  }
  for (const auto& p : cloud)
    if (!p.getVector3fMap().allFinite()) ++report.nonfinite_points;
  cloud.is_dense = report.nonfinite_points == 0 && report.has_normals;
  for (const auto& p : cloud)
    if (!p.getNormalVector3fMap().allFinite()) cloud.is_dense = false;
  report.width = cloud.width;
  report.height = cloud.height;
  report.organized = cloud.height > 1;
  if (report.nonfinite_points > 0)
    report.warnings.push_back(std::to_string(report.nonfinite_points) +
                              " points with non-finite coordinates (kept)");
  if (report_out) *report_out = report;
  return true;
}

}  // namespace pcl_spinrec
