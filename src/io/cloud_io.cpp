// loadPointCloud(): PCD through PCL's reader (after our header check), PLY vertices through our
// PLY parser, ASCII XYZ / PTS / TXT clouds through readAsciiCloud(), PTX, E57 and LAS through
// readScanFile() (double precision, shifted).
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "cloud_fields.h"
#include "io_common.h"
#include "mesh_readers.h"
#include "pcl_spinrec/mesh/mesh_io.h"
#include "scan_readers.h"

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

namespace {

/// Whitespace- or comma-separated numbers of one line; false at the first token that is not a
/// number.
bool splitNumbers(const std::string& line, std::vector<double>& out) {
  out.clear();
  const char* p = line.c_str();
  while (*p) {
    while (*p == ' ' || *p == '\t' || *p == ',' || *p == '\r') ++p;
    if (!*p) break;
    char* end = nullptr;
    const double v = std::strtod(p, &end);
    if (end == p) return false;
    out.push_back(v);
    p = end;
  }
  return true;
}

/// An ASCII cloud (XYZ, PTS, TXT): one point per line, x y z, optionally followed by intensity,
/// r g b and nx ny nz. The column count, the same on every line, says which: 3 x y z; 4 + i;
/// 6 + nx ny nz when every value of the last three lies in [-1, 1], else + r g b; 7 + i r g b;
/// 9 + r g b nx ny nz; 10 + i r g b nx ny nz. Blank lines and lines starting with # or // are
/// skipped, and so is a first line holding one integer (the point count of a PTS file).
/// The points come out in double precision (a georeferenced XYZ keeps its millimetres until the
/// shift is subtracted) and the normals unit length, or NaN without a normal column.
bool readAsciiCloud(const std::string& bytes, std::vector<Eigen::Vector3d>& points,
                    std::vector<Eigen::Vector3f>& normals, bool& has_normals, std::string* why) {
  std::istringstream in(bytes);
  std::string line;
  std::vector<double> v;
  std::vector<double> raw;  // all values, `columns` per point
  std::size_t columns = 0, number = 0, data_lines = 0;
  while (std::getline(in, line)) {
    ++number;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#' || line.compare(first, 2, "//") == 0)
      continue;
    if (!splitNumbers(line, v)) {
      *why = "line " + std::to_string(number) + " is not a list of numbers";
      return false;
    }
    ++data_lines;
    if (data_lines == 1 && v.size() == 1 && v[0] == std::floor(v[0]) && v[0] >= 0) continue;
    if (columns == 0) columns = v.size();
    if (v.size() != columns) {
      *why = "line " + std::to_string(number) + " has " + std::to_string(v.size()) +
             " values, the lines before it " + std::to_string(columns);
      return false;
    }
    raw.insert(raw.end(), v.begin(), v.end());
  }
  if (raw.empty()) {
    *why = "no point in the file";
    return false;
  }
  bool normals_in_last_three = columns == 6;
  if (columns == 6)
    for (std::size_t i = 0; i < raw.size(); i += 6)
      for (std::size_t k = i + 3; k < i + 6; ++k)
        normals_in_last_three = normals_in_last_three && std::abs(raw[k]) <= 1.0;
  int normal_column = -1;
  switch (columns) {
    case 3:
    case 4:
    case 7:
      break;
    case 6:
      normal_column = normals_in_last_three ? 3 : -1;
      break;
    case 9:
      normal_column = 6;
      break;
    case 10:
      normal_column = 7;
      break;
    default:
      *why = std::to_string(columns) + " values per line (expected 3, 4, 6, 7, 9 or 10)";
      return false;
  }
  has_normals = normal_column >= 0;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  points.resize(raw.size() / columns);
  normals.resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double* r = raw.data() + i * columns;
    points[i] << r[0], r[1], r[2];
    normals[i] = has_normals ? unitOrNan(Eigen::Vector3f(static_cast<float>(r[normal_column]),
                                                         static_cast<float>(r[normal_column + 1]),
                                                         static_cast<float>(r[normal_column + 2])))
                             : Eigen::Vector3f::Constant(nan);
  }
  return true;
}

/// PTX / E57 / LAS -> cloud: one scan keeps its grid, several are concatenated (unorganized).
bool readScanCloud(const std::string& format, std::string_view bytes,
                   const CloudLoadOptions& options, pcl::PointCloud<pcl::PointNormal>& cloud,
                   CloudLoadReport& report, std::string* why) {
  std::vector<io_detail::ScanData> scans;
  if (!io_detail::readScanFile(format, bytes, options.scan, scans, why)) return false;
  if (format == "ptx" || format == "e57") report.scans = scans.size();
  report.shift = io_detail::chooseShift(scans, options.shift);
  std::size_t n = 0;
  for (const auto& scan : scans) n += scan.points.size();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cloud.resize(n);
  std::size_t i = 0;
  for (const auto& scan : scans)
    for (const Eigen::Vector3d& p : scan.points) {
      cloud[i].getVector3fMap() = io_detail::shiftedPoint(p, report.shift);
      cloud[i].getNormalVector3fMap() = Eigen::Vector3f::Constant(nan);
      cloud[i].curvature = 0.f;
      ++i;
    }
  if (scans.size() == 1) {
    cloud.width = static_cast<std::uint32_t>(scans[0].width);
    cloud.height = static_cast<std::uint32_t>(scans[0].height);
  } else {
    report.warnings.push_back(std::to_string(scans.size()) +
                              " scans concatenated into one unorganized cloud; the sensor origin "
                              "is the first scan's position (choose one scan with "
                              "CloudLoadOptions::scan to keep its grid)");
  }
  if (scans[0].scanner) {
    report.viewpoint = io_detail::shiftedPoint(*scans[0].scanner, report.shift);
    report.has_viewpoint = true;
  }
  return true;
}

}  // namespace

bool loadPointCloud(const std::string& path, pcl::PointCloud<pcl::PointNormal>& cloud,
                    CloudLoadReport* report_out, std::string* error) {
  return loadPointCloud(path, cloud, CloudLoadOptions(), report_out, error);
}

bool loadPointCloud(const std::string& path, pcl::PointCloud<pcl::PointNormal>& cloud,
                    const CloudLoadOptions& options, CloudLoadReport* report_out,
                    std::string* error) {
  cloud.clear();
  CloudLoadReport report;
  report.path = path;
  auto failWith = [&](const std::string& problem, const char* hint) {
    if (error) *error = io_detail::errorMessage("loadPointCloud", path, problem, hint);
    if (report_out) *report_out = report;
    return false;
  };
  report.format = io_detail::lowerExtension(path);
  if (options.shift && !options.shift->allFinite())
    return failWith("bad CloudLoadOptions: shift must be finite", "");
  if (options.scan < -1)
    return failWith("bad CloudLoadOptions: scan must be a scan index >= 0, or -1 for all (got " +
                        std::to_string(options.scan) + ")",
                    "");
  const bool ascii = report.format == "xyz" || report.format == "pts" || report.format == "txt";
  const bool scanner = report.format == "ptx" || report.format == "las" || report.format == "e57";
  if (report.format == "laz")
    return failWith("LAZ (compressed LAS) is not read",
                    "Decompress it first, e.g. `laszip -i scan.laz -o scan.las` or `pdal "
                    "translate scan.laz scan.las`, and load the .las");
  if (report.format != "pcd" && report.format != "ply" && !ascii && !scanner)
    return failWith("unknown extension '" + report.format + "'",
                    "Supported: .pcd .ply .xyz .pts .txt .ptx .e57 .las (for meshes use "
                    "pcl_spinrec::loadMesh())");
  std::string bytes, why;
  if (!io_detail::readFileBytes(path, bytes, &why)) return failWith(why, "Check the path");
  if (bytes.empty()) return failWith("the file is empty (0 bytes)", "");

  const float nan = std::numeric_limits<float>::quiet_NaN();
  if (scanner) {
    if (!readScanCloud(report.format, bytes, options, cloud, report, &why))
      return failWith(why, report.format == "ptx"   ? "Re-export the scan as PTX"
                           : report.format == "e57" ? "Re-export the scan as E57"
                                                    : "Re-export the file as uncompressed LAS");
    cloud.sensor_origin_.head<3>() = report.viewpoint;
    cloud.sensor_origin_[3] = 0.f;
  } else if (ascii) {
    std::vector<io_detail::ScanData> as_scan(1);
    std::vector<Eigen::Vector3f> normals;
    if (!readAsciiCloud(bytes, as_scan[0].points, normals, report.has_normals, &why))
      return failWith(why, "One point per line: x y z [intensity] [r g b] [nx ny nz]");
    report.shift = io_detail::chooseShift(as_scan, options.shift);
    cloud.resize(normals.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      cloud[i].getVector3fMap() = io_detail::shiftedPoint(as_scan[0].points[i], report.shift);
      cloud[i].getNormalVector3fMap() = normals[i];
      cloud[i].curvature = 0.f;
    }
  } else if (report.format == "ply") {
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
    report.has_viewpoint = true;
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
