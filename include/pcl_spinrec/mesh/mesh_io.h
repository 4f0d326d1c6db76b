#pragma once
/// \file mesh_io.h
/// Loading meshes and point clouds from files into TriangleMesh / pcl::PointCloud, and saving
/// meshes as PLY. Formats: PLY (mesh, or point cloud when it has no faces), OBJ, STL (ASCII and
/// binary), OFF, legacy VTK POLYDATA (ASCII), PCD (organized clouds are triangulated as a grid),
/// and the scanner formats PTX (Leica's ASCII grids with the scanner pose, triangulated as a
/// grid), ASTM E57 (binary; one or more scans with their poses, organized scans triangulated as
/// a grid) and LAS 1.0-1.4 (uncompressed; a point cloud). The scanner formats and the ASCII clouds
/// (.xyz .pts .txt) are read in double precision and one global shift is subtracted before
/// coordinates become floats (MeshLoadOptions::shift, CloudLoadOptions::shift): a georeferenced
/// scan at 10^5-10^6 m keeps its millimetres, and the report says what was subtracted so results
/// can be moved back.
///
/// Nothing here prints or throws: a file that cannot be loaded gives `false` and a message naming
/// the file, the problem and what to do. Repairs that keep the file usable (non-finite vertices,
/// degenerate triangles, merged duplicates) are counted in the report instead.

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pcl_spinrec/core/triangle_mesh.h"
#include "pcl_spinrec/mesh/mesh_conversions.h"
#include "pcl_spinrec/mesh/organized_mesh.h"

namespace pcl_spinrec {

/// How loadMesh() cleans the soup and orients the vertex normals.
struct MeshLoadOptions {
  /// Merge vertices closer than `merge_tolerance`. STL stores three separate corners per facet,
  /// so without this an STL mesh has no shared vertices and falls apart into triangles.
  bool merge_coincident_vertices = true;
  float merge_tolerance = 0.f;  ///< input units; 0 = exact duplicates only

  /// Orient normals toward this point (scans). When unset, a PCD file's VIEWPOINT is used.
  std::optional<Eigen::Vector3f> viewpoint;

  enum class NormalOrientation {
    /// Scans (PCD, organized grids): toward the viewpoint. Meshes: closed components outward;
    /// open components follow the file's vertex normals when it has them, else face `viewpoint`
    /// when given, else keep the file's winding (made consistent).
    kAuto,
    kOutward,          ///< closed components outward (open ones keep their consistent winding)
    kTowardViewpoint,  ///< every component faces the viewpoint; fails when there is none
    kKeepFile,  ///< no winding changes; the file's vertex normals (normalised) when it has them
  };
  NormalOrientation orientation = NormalOrientation::kAuto;

  /// Organized grids: drop triangles with an edge longer than this times the local grid spacing
  /// (jump edges at depth discontinuities). Unitless; must be > 1.
  float organized_max_edge_factor = 5.f;

  /// Faces that index a vertex the file does not have: false (default) = refuse the file, whose
  /// face list is then corrupt; true = drop those faces and count them.
  bool drop_out_of_range_faces = false;

  /// Scanner formats (PTX, E57, LAS): subtracted from every coordinate, in double precision, before
  /// it becomes a float (input units). Unset: automatic, the centre of the points' bounding box
  /// rounded to whole units when some coordinate's magnitude exceeds 10^4 units (where float's
  /// spacing reaches 1e-3), else none. MeshLoadReport::shift says what was subtracted.
  std::optional<Eigen::Vector3d> shift;
  /// PTX and E57 files with several scans: the scan to load (0 = the first). -1 (default): the only
  /// one; a file with several is then refused for a mesh (each scan is its own grid) with how
  /// to choose.
  int scan = -1;

  /// Organized PCD files with DATA binary: load only this block of the grid, read row by row
  /// from the file without the rest of it (tiles of a scan larger than memory). The block is
  /// triangulated as the whole grid is; a triangle of the whole grid's mesh whose corners are all
  /// at least 2 rows and columns inside the block is in the block's mesh, with the same corner
  /// normals. Any other file, or a block outside the grid, is refused.
  std::optional<GridWindow> grid_window;
  /// With grid_window: only the grid points within 2 rows and columns of a point inside this
  /// box (lo, hi corners, inclusive) are meshed, the others count as no return. The triangles
  /// with every corner in the box, and their corners' normals, are then still the whole grid's,
  /// and a block that spans far more of the grid than of the box is meshed at the box's cost.
  std::optional<std::pair<Eigen::Vector3f, Eigen::Vector3f>> grid_keep_box;
  /// Organized grids: the largest grid spacing worth keeping, in metres (0 = keep every point).
  /// When the grid is denser, only every k-th row and every m-th column are meshed, counted from
  /// the file's first row and column (so two blocks of one file keep the same points). k and m
  /// are the largest integers that keep the 75th percentile of the spacing between adjacent
  /// points (along the columns for k, along the rows for m; of the points inside
  /// grid_keep_box when it is set) at most this value, but no larger than a quarter of the
  /// grid's (or block's) rows and columns. A block of the grid then meshes as the
  /// thinned whole grid does, 2 kept rows and columns in from the block's edges. Near the scanner
  /// a scan is often many times denser than the samples of a recognizer resampling at interval d;
  /// the default d is at least the scan's point spacing, so a grid thinned to spacing d is as
  /// dense as a scan whose spacing sets the default d. Thinning changes the surface and can
  /// change what is found. Must be finite and >= 0.
  float grid_max_spacing = 0.f;

  /// False with the reason when a value is unusable.
  bool validate(std::string* why = nullptr) const;
};

/// The x y z points of an organized PCD with DATA binary as its grid (width x height, NaN where
/// the scanner had no return, sensor_origin_ its VIEWPOINT), or of the block `window` of it,
/// read by rows without the rest of the file. False with a message naming the file and the
/// reason for any other file or a block outside the grid.
bool loadPcdGrid(const std::string& path, pcl::PointCloud<pcl::PointXYZ>& grid,
                 const std::optional<GridWindow>& window = std::nullopt,
                 std::string* error = nullptr);

/// What loadMesh() found and did.
struct MeshLoadReport {
  std::string path;
  std::string format;     ///< "ply", "obj", "stl", "off", "vtk", "pcd", "ptx", "e57" or "las"
  std::string variant;    ///< e.g. "binary", "ascii", "binary_little_endian", "COFF"
  MeshCleanReport clean;  ///< what cleaning dropped, merged and found
  bool from_point_cloud = false;  ///< triangulated from a cloud (organized PCD)
  bool organized = false;
  std::size_t grid_width = 0, grid_height = 0;  ///< organized clouds only
  /// Organized clouds: every grid_row_stride-th row and grid_col_stride-th column were meshed
  /// (MeshLoadOptions::grid_max_spacing; 1 = all).
  std::size_t grid_row_stride = 1, grid_col_stride = 1;
  std::size_t jump_edge_triangles_dropped = 0;
  std::size_t polygons_triangulated = 0;      ///< faces with more than 3 corners, fan-triangulated
  std::size_t short_faces_dropped = 0;        ///< faces with fewer than 3 corners
  bool file_normals = false;                  ///< the file has per-vertex normals
  std::size_t winding_triangles_flipped = 0;  ///< to make winding consistent
  std::size_t winding_conflicts = 0;          ///< manifold edges left inconsistent (non-orientable)
  std::size_t components_flipped = 0;         ///< whole components reversed by the orientation
  std::size_t open_components = 0;            ///< components with a boundary
  std::optional<Eigen::Vector3f> viewpoint;   ///< the viewpoint normals were oriented toward
  /// Subtracted from the file's coordinates (scanner formats; zero otherwise): a point of the
  /// file is vertex + shift, in double precision.
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
  std::size_t scans = 0;              ///< scans in a PTX or E57 file (0 for the other formats)
  std::string normal_orientation;     ///< what was done, in words
  std::vector<std::string> warnings;  ///< repairs and oddities, one line each
};

/// Loads a triangle mesh (see the file comment for formats) and computes area-weighted vertex
/// normals oriented as `options` says. Returns false, leaving `mesh` empty, with a message in
/// *error (file + problem + what to do) when the file is missing, unreadable, of an unknown
/// extension, truncated, corrupt, a point cloud without a grid, or holds no valid triangle.
bool loadMesh(const std::string& path, TriangleMesh& mesh, const MeshLoadOptions& options = {},
              MeshLoadReport* report = nullptr, std::string* error = nullptr);

/// What loadPointCloud() found.
struct CloudLoadReport {
  std::string path;
  std::string format;  ///< "pcd", "ply", "xyz", "pts", "txt", "ptx", "e57" or "las"
  std::size_t width = 0, height = 0;
  bool organized = false;
  bool has_normals = false;          ///< the file has normals (normalised on loading)
  std::size_t nonfinite_points = 0;  ///< points with a NaN/Inf coordinate (kept, e.g. in grids)
  /// PCD VIEWPOINT, or the PTX or E57 scanner position (sensor origin, after the shift).
  Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();
  bool has_viewpoint = false;  ///< the file gives the sensor position (PCD, PTX, E57 pose)
  /// Subtracted from the file's coordinates (scanner formats and ASCII clouds; zero for PCD and
  /// PLY): a point of the file is cloud point + shift, in double precision.
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
  std::size_t scans = 0;  ///< scans in a PTX or E57 file (0 for the other formats)
  std::vector<std::string> warnings;
};

/// How loadPointCloud() reads the scanner formats and the ASCII clouds.
struct CloudLoadOptions {
  /// As MeshLoadOptions::shift (scanner formats and ASCII clouds): subtracted in double
  /// precision; unset = automatic.
  std::optional<Eigen::Vector3d> shift;
  /// PTX and E57 files with several scans: the scan to load (0 = the first); -1 (default): all,
  /// concatenated into one unorganized cloud in the file's common frame (the first scan's
  /// position as the sensor origin, with a warning).
  int scan = -1;
};

/// Loads a point cloud (PCD, the vertices of a PLY, or an ASCII .xyz / .pts / .txt cloud: one
/// point per line, x y z [intensity] [r g b] [nx ny nz], the column count deciding which; 6
/// columns are normals when their last three values all lie in [-1, 1], colours otherwise; a
/// first line of one integer, a PTS point count, is skipped): xyz, normals when the file has them
/// (normalised; NaN otherwise), the PCD viewpoint in cloud.sensor_origin_/sensor_orientation_.
/// Organized clouds keep their grid and their NaN points (is_dense = false).
bool loadPointCloud(const std::string& path, pcl::PointCloud<pcl::PointNormal>& cloud,
                    CloudLoadReport* report = nullptr, std::string* error = nullptr);
/// loadPointCloud() with options for the scanner formats (PTX, E57: the grid of one scan,
/// organized, with the scanner position as sensor origin; LAS: unorganized, no sensor position; all
/// shifted as `options` says).
bool loadPointCloud(const std::string& path, pcl::PointCloud<pcl::PointNormal>& cloud,
                    const CloudLoadOptions& options, CloudLoadReport* report = nullptr,
                    std::string* error = nullptr);

/// Writes the mesh as PLY (x y z, nx ny nz when it has normals, faces as uchar/int lists),
/// binary little-endian or ASCII. Atomic: the file is written under a temporary name beside
/// `path` and renamed over it, so readers never see a half-written file.
bool saveMeshPLY(const std::string& path, const TriangleMesh& mesh, bool binary = true,
                 std::string* error = nullptr);

}  // namespace pcl_spinrec
