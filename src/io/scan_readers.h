#pragma once
// Private: parsers of the scanner formats (PTX, LAS, E57) into double-precision scans, and the
// global shift that turns their coordinates into floats without losing millimetres. Each parser
// returns false with the problem (without the path; the loader adds it) in *why, naming the line,
// record or byte offset and what was expected. None prints, none throws, none trusts a count in a
// header before checking it against the bytes that are left.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pcl_spinrec::io_detail {

/// One scan of a scanner file, in double precision, in the file's common (registered) frame.
struct ScanData {
  std::vector<Eigen::Vector3d> points;           ///< NaN where the scanner had no return (grids)
  std::vector<float> intensity;                  ///< per point, or empty
  std::vector<std::array<std::uint8_t, 3>> rgb;  ///< per point, or empty
  /// Organized scans: points.size() == width * height, height > 1, point (r, c) at r * width + c
  /// with neighbouring indices neighbouring directions. Unorganized: width = size, height = 1.
  std::size_t width = 0, height = 1;
  std::optional<Eigen::Vector3d> scanner;  ///< scanner position in the common frame
};

/// Leica PTX (ASCII): one or more scans, each a header (columns, rows, the scanner's registered
/// position, its three axes, a 4x4 registration matrix whose last row is the translation) and
/// columns x rows lines of `x y z [intensity [r g b]]`, column by column. Points are mapped by the
/// registration into the common frame; `0 0 0` is no return (NaN). The grid is stored row-major
/// as PCL's organized clouds: width = columns, height = rows.
bool readPtx(std::string_view bytes, std::vector<ScanData>& scans, std::string* why);

/// LAS 1.0-1.4, uncompressed, point data formats 0-10 (x y z from the scaled integers, intensity,
/// RGB for formats 2, 3, 5, 7, 8, 10). LAZ (a compressed point format) is refused with how to
/// decompress it.
bool readLas(std::string_view bytes, ScanData& scan, std::string* why);

/// ASTM E57 1.0 (E2807): every data3D scan, Cartesian or spherical coordinates as Float
/// (single, double), Integer or ScaledInteger fields (String fields skipped), the invalid state
/// (no return -> NaN), intensity, colour (scaled from colorLimits to 0-255), rowIndex/columnIndex
/// (an organized grid when the indices fill at least 1/16 of their rows x columns; else the list as
/// stored) and the pose (points mapped into the common frame; the scanner at the pose's
/// translation, or at the origin of a spherical scan without one). Every page a read touches has
/// its CRC-32C checked.
bool readE57(std::string_view bytes, std::vector<ScanData>& scans, std::string* why);

/// The scans of a PTX ("ptx"), LAS ("las") or E57 ("e57") file: all of them, or scan `scan` (>= 0)
/// alone. False with `why` for a bad file or a scan the file does not have.
bool readScanFile(const std::string& format, std::string_view bytes, int scan,
                  std::vector<ScanData>& scans, std::string* why);

/// A point of a scan as the float work takes it: `p - shift`, subtracted in double precision.
inline Eigen::Vector3f shiftedPoint(const Eigen::Vector3d& p, const Eigen::Vector3d& shift) {
  return (p - shift).cast<float>();
}

/// The shift subtracted from every coordinate before it becomes a float: `given` when set, else
/// (automatic) the centre of the finite points' bounding box rounded to whole units when a
/// coordinate's magnitude exceeds kAutoShiftAbove, else zero.
constexpr double kAutoShiftAbove = 1e4;  ///< input units; float's spacing there is ~1e-3
Eigen::Vector3d chooseShift(const std::vector<ScanData>& scans,
                            const std::optional<Eigen::Vector3d>& given);

}  // namespace pcl_spinrec::io_detail
