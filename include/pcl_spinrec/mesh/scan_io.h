#pragma once
/// \file scan_io.h
/// Writers of the scanner formats loadMesh() and loadPointCloud() read (mesh_io.h): Leica PTX
/// (ASCII grids with the scanner pose), LAS 1.2 (uncompressed, point format 0, optional extra
/// integer fields), ASTM E57 (binary, paged with checksums; organized grids, poses, several
/// scans) and ASCII XYZ / PTS / TXT clouds. Double
/// precision in, so georeferenced coordinates are written as they are. Nothing prints or throws;
/// a file that cannot be written gives false and a message naming it. Atomic like saveMeshPLY():
/// written under a temporary name and renamed.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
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

/// An integer field of every LAS point beyond point format 0's (e.g. the model and instance ids
/// of scan_points.las), stored as a signed 32-bit "extra bytes" dimension (LAS 1.4's Extra Bytes
/// record, user "LASF_Spec", record 4), which PDAL, LAStools and CloudCompare show by name.
struct LasExtraField {
  std::string name;                  ///< 1 to 32 characters
  std::string description;           ///< at most 32 characters
  std::vector<std::int32_t> values;  ///< one per point
};

struct LasWriteOptions {
  /// Coordinate step (input units, e.g. 1e-4): x y z are stored as integers of it.
  double scale = 1e-4;
  std::vector<float> intensity;      ///< per point (rounded to whole numbers), or empty
  std::vector<LasExtraField> extra;  ///< appended to every record, in this order
};

/// saveLAS() with extra fields: each point record is format 0's 20 bytes plus 4 per extra
/// field. False with *error as saveLAS(), and for an extra field whose value count does not
/// match the points or whose name is empty or longer than 32 characters.
bool saveLAS(const std::string& path, const std::vector<Eigen::Vector3d>& points,
             const LasWriteOptions& options, std::string* error = nullptr);

/// What an ASCII cloud holds beside x y z; each vector per point, or empty.
struct AsciiCloudFields {
  std::vector<float> intensity;
  std::vector<std::array<std::uint8_t, 3>> rgb;
  std::vector<Eigen::Vector3f> normals;
};

/// Writes points as an ASCII cloud, one line per point: `x y z [intensity] [r g b] [nx ny nz]`,
/// the layout loadPointCloud() reads back. The extension decides the first line: a .pts file
/// starts with the point count, .xyz and .txt do not. Coordinates are written in the shortest
/// decimal form that reads back to the same double. Colours follow an intensity column (0 when
/// no intensity is given, PTS's `x y z i r g b`), so the column count never leaves colours and
/// normals ambiguous. False with *error for an extension other than .xyz, .pts or .txt, a field
/// whose count does not match the points, a non-finite point or normal (an ASCII cloud has no
/// "no return"), or an I/O error.
bool saveAsciiCloud(const std::string& path, const std::vector<Eigen::Vector3d>& points,
                    const AsciiCloudFields& fields = {}, std::string* error = nullptr);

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
