#pragma once
/// \file scan_io.h
/// Writers of the scanner formats loadMesh() and loadPointCloud() read (mesh_io.h): Leica PTX
/// (ASCII grids with the scanner pose) and LAS 1.2 (uncompressed, point format 0). Double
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

}  // namespace pcl_spinrec
