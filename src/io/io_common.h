#pragma once
// Private: pieces shared by loadMesh(), loadPointCloud() and saveMeshPLY().

#include <pcl/PCLPointCloud2.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "pcl_spinrec/mesh/organized_mesh.h"

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>

namespace pcl_spinrec::io_detail {

/// Reads the whole file; false with "does not exist" / "is a directory" / "cannot be read".
bool readFileBytes(const std::string& path, std::string& bytes, std::string* why);

/// The extension without the dot, lower case ("" when there is none).
std::string lowerExtension(const std::string& path);

/// Checks a PCD header before PCL's reader sees the file: PCL 1.13 crashes on some garbage and
/// misreads inconsistent headers. False with the problem in *why.
bool checkPcdHeader(std::string_view bytes, std::string* why);

/// Validated PCD load into a blob with the VIEWPOINT origin. False with the problem in *why.
bool readPcd(const std::string& path, std::string_view bytes, pcl::PCLPointCloud2& blob,
             Eigen::Vector3f& viewpoint, std::string* why);

/// The block `window` (rows [row, row + rows) x columns [col, col + cols); unset: the whole grid)
/// of an organized PCD with DATA binary, read row by row at its offsets (the rest of the file is
/// not read): `grid` is cols x rows with NaN where the file has no return, `viewpoint` the
/// VIEWPOINT origin, `width` and `height` the file's grid. False with the problem in *why (not
/// DATA binary, not organized, no float x y z, a window outside the grid, a short file).
bool readPcdGridWindow(const std::string& path, const std::optional<GridWindow>& window,
                       pcl::PointCloud<pcl::PointXYZ>& grid, Eigen::Vector3f& viewpoint,
                       std::size_t& width, std::size_t& height, std::string* why);

/// Writes `bytes` to a temporary name beside `path`, then renames it, so a crash or a full disk
/// never leaves a half-written file under the final name. False with *error ("<function>:
/// '<path>': ...") when the file cannot be created, written or renamed.
bool writeFileAtomically(const char* function, const std::string& path, const std::string& bytes,
                         std::string* error);

/// "<function>: '<path>': <problem>. <hint>" — the shape of every error message.
std::string errorMessage(const char* function, const std::string& path, const std::string& problem,
                         const char* hint);

}  // namespace pcl_spinrec::io_detail
