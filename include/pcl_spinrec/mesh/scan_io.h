#pragma once
/// \file scan_io.h
/// Writers of the scanner formats loadMesh() and loadPointCloud() read (mesh_io.h): Leica PTX
/// (ASCII grids with the scanner pose), LAS 1.2 (uncompressed, point format 0) and ASTM E57
/// (binary, paged with checksums; organized grids, poses, several scans). Double
/// precision in, so georeferenced coordinates are written as they are. Nothing prints or throws;
/// a file that cannot be written gives false and a message naming it. Atomic like saveMeshPLY():
/// written under a temporary name and renamed.

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

namespace pcl_spinrec {

/// One scan of a PTX file.
struct PtxScan {
  std::size_t columns = 0, rows = 0;
  /// rows x columns points in the common (registered) frame, row-major as PCL's organized clouds
  /// (row r, column c at r * columns + c; written column by column, as PTX lists them); a
  /// non-finite point is a direction without return (written as 0 0 0).
  std::vector<Eigen::Vector3d> points;
  std::vector<float> intensity;                       ///< per point, or empty (written as 0.5)
  Eigen::Vector3d scanner = Eigen::Vector3d::Zero();  ///< scanner position, common frame
  /// Scanner frame -> common frame (rotation and translation; the scanner sits at its origin
  /// in its own frame, so its translation is usually `scanner`). The points are written in the
  /// scanner's frame with this matrix in the header, as scanners export them.
  Eigen::Matrix4d registration = Eigen::Matrix4d::Identity();
};

/// Writes the scans as one PTX file (each scan's header, then its points as
/// `x y z intensity`, in the scanner's frame, 0.1 µm resolution). False with *error for a scan
/// whose point count is not columns x rows, a registration that is not rigid, or an I/O error.
bool savePTX(const std::string& path, const std::vector<PtxScan>& scans,
             std::string* error = nullptr);

/// Writes points as LAS 1.2, point data format 0, with x y z as integers of `scale` (input
/// units, e.g. 1e-4) about an offset (the points' bounding-box minimum rounded down to whole
/// units) and the intensity when given (rounded to whole numbers). False with *error for
/// non-finite points, an intensity outside [0, 65535], coordinates that do not fit 32-bit
/// integers at this scale, a scale <= 0, or an I/O error.
bool saveLAS(const std::string& path, const std::vector<Eigen::Vector3d>& points,
             double scale = 1e-4, const std::vector<float>* intensity = nullptr,
             std::string* error = nullptr);

/// One scan of an E57 file.
struct E57Scan {
  std::string name;  ///< the scan's name in the file; "scan K" when empty
  /// Points in the common (registered) frame; a non-finite point is a direction without return
  /// (written with cartesianInvalidState 2).
  std::vector<Eigen::Vector3d> points;
  std::vector<float> intensity;  ///< per point, or empty
  /// Organized scans: rows x columns points, row-major as PCL's organized clouds (row r, column c
  /// at r * columns + c), written with rowIndex and columnIndex. Both 0: an unorganized list.
  std::size_t columns = 0, rows = 0;
  /// Scanner frame -> common frame (E57's pose: a rotation and a translation). The points are
  /// written in the scanner's frame with this pose, as scanners export them.
  Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
};

struct E57WriteOptions {
  /// 0: coordinates as double-precision floats. > 0: as scaled integers of this step (input
  /// units, e.g. 1e-4 for 0.1 mm in metres), the bits per value chosen from the points' range.
  double scaled_integer_step = 0.0;
};

/// Writes the scans as one E57 1.0 file (ASTM E2807): one compressed-vector section per scan
/// (x y z, invalid state, [intensity], [row, column]), bit-packed, then the XML section; every
/// 1024-byte page carries its CRC-32C. False with *error for a point count that does not match
/// the grid, an intensity count that does not match the points, a pose that is not rigid, a bad
/// step, coordinates that do not fit 64-bit integers at the step, or an I/O error.
bool saveE57(const std::string& path, const std::vector<E57Scan>& scans,
             const E57WriteOptions& options = {}, std::string* error = nullptr);

}  // namespace pcl_spinrec
