// loadMesh(): file -> raw soup (our parsers, or PCL's PCD reader) -> merge + clean -> consistent
// winding -> oriented area-weighted vertex normals.
#include "pcl_spinrec/mesh/mesh_io.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "cloud_fields.h"
#include "io_common.h"
#include "mesh_readers.h"
#include "pcl_spinrec/mesh/mesh_winding.h"
#include "scan_readers.h"

namespace pcl_spinrec {
namespace {

using Orientation = MeshLoadOptions::NormalOrientation;
constexpr const char* kFormats = "Supported: .ply .obj .stl .off .vtk .pcd .ptx .e57 .las";

bool insideBox(const Eigen::Vector3f& p, const std::pair<Eigen::Vector3f, Eigen::Vector3f>& box) {
  return p.allFinite() && (p.array() >= box.first.array()).all() &&
         (p.array() <= box.second.array()).all();
}

// MeshLoadOptions::grid_keep_box: the grid points more than 2 rows or columns away from every
// point inside the box become no return (NaN). Triangulation and vertex normals look at most 2
// cells away from a triangle's corner, so the triangles inside the box do not change.
void keepNearBox(pcl::PointCloud<pcl::PointXYZ>& grid,
                 const std::pair<Eigen::Vector3f, Eigen::Vector3f>& box) {
  const std::size_t cols = grid.width, rows = grid.height;
  std::vector<char> inside(grid.size(), 0), near(grid.size(), 0);
  for (std::size_t i = 0; i < grid.size(); ++i) {
    inside[i] = insideBox(grid[i].getVector3fMap(), box);
  }
  constexpr std::size_t kReach = 2;
  // Dilation by kReach cells in both directions: along the rows, then along the columns.
  std::vector<char> along(grid.size(), 0);
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t c = 0; c < cols; ++c)
      if (inside[r * cols + c])
        for (std::size_t k = c >= kReach ? c - kReach : 0; k <= std::min(cols - 1, c + kReach); ++k)
          along[r * cols + k] = 1;
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t c = 0; c < cols; ++c)
      if (along[r * cols + c])
        for (std::size_t k = r >= kReach ? r - kReach : 0; k <= std::min(rows - 1, r + kReach); ++k)
          near[k * cols + c] = 1;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < grid.size(); ++i)
    if (!near[i]) grid[i].x = grid[i].y = grid[i].z = nan;
}

// The 75th percentile of the distances between finite grid points (r, c) and (r + dr, c + dc),
// over the pairs whose first point is selected (`inside`, when not empty; else every point);
// 0 without any pair. At most about 2^20 pairs are looked at, on evenly spaced rows.
float spacingQuantile(const pcl::PointCloud<pcl::PointXYZ>& grid, std::size_t dr, std::size_t dc,
                      const std::vector<char>& inside, std::size_t candidates) {
  const std::size_t rows = grid.height, cols = grid.width;
  const std::size_t row_step = std::max<std::size_t>(1, candidates >> 20);
  std::vector<float> distances;
  for (std::size_t r = 0; r + dr < rows; r += row_step)
    for (std::size_t c = 0; c + dc < cols; ++c) {
      if (!inside.empty() && !inside[r * cols + c]) continue;
      const Eigen::Vector3f p = grid[r * cols + c].getVector3fMap();
      const Eigen::Vector3f q = grid[(r + dr) * cols + c + dc].getVector3fMap();
      if (!p.allFinite() || !q.allFinite()) continue;
      distances.push_back((p - q).norm());
    }
  if (distances.empty()) return 0.f;
  const auto at = distances.begin() + static_cast<std::ptrdiff_t>(distances.size() * 3 / 4);
  std::nth_element(distances.begin(), at, distances.end());
  return *at;
}

// MeshLoadOptions::grid_max_spacing: keeps every k-th row and m-th column, counted from the
// file's row `first_row` and column `first_col` (the block's first). Sets the report's strides.
void thinGrid(pcl::PointCloud<pcl::PointXYZ>& grid, float max_spacing, std::size_t first_row,
              std::size_t first_col, const std::pair<Eigen::Vector3f, Eigen::Vector3f>* box,
              MeshLoadReport& report) {
  const std::size_t rows = grid.height, cols = grid.width;
  // Largest stride whose spacing stays within max_spacing; a grid keeps at least 4 rows and
  // columns of what it had.
  auto stride = [&](float spacing, std::size_t extent) -> std::size_t {
    if (!(spacing > 0.f)) return 1;
    const double k = std::floor(static_cast<double>(max_spacing) / spacing);
    return static_cast<std::size_t>(
        std::clamp(k, 1.0, static_cast<double>(std::max<std::size_t>(1, extent / 4))));
  };
  // The points the spacing is measured on: those inside the box, or every finite one.
  std::vector<char> inside;
  std::size_t candidates = 0;
  if (box) {
    inside.resize(grid.size());
    for (std::size_t i = 0; i < grid.size(); ++i)
      candidates += inside[i] = insideBox(grid[i].getVector3fMap(), *box);
  } else {
    for (const auto& p : grid.points) candidates += p.getVector3fMap().allFinite();
  }
  const std::size_t k = stride(spacingQuantile(grid, 1, 0, inside, candidates), rows);
  const std::size_t m = stride(spacingQuantile(grid, 0, 1, inside, candidates), cols);
  report.grid_row_stride = k;
  report.grid_col_stride = m;
  if (k == 1 && m == 1) return;
  const std::size_t r0 = (k - first_row % k) % k, c0 = (m - first_col % m) % m;
  const std::size_t out_rows = rows > r0 ? (rows - r0 + k - 1) / k : 0;
  const std::size_t out_cols = cols > c0 ? (cols - c0 + m - 1) / m : 0;
  pcl::PointCloud<pcl::PointXYZ> thin(static_cast<std::uint32_t>(out_cols),
                                      static_cast<std::uint32_t>(out_rows));
  for (std::size_t r = 0; r < out_rows; ++r)
    for (std::size_t c = 0; c < out_cols; ++c)
      thin[r * out_cols + c] = grid[(r0 + r * k) * cols + c0 + c * m];
  thin.sensor_origin_ = grid.sensor_origin_;
  thin.sensor_orientation_ = grid.sensor_orientation_;
  grid.swap(thin);
}

// An organized grid (PCD, PTX, E57) as the raw mesh: thinned (grid_max_spacing), only the part
// near grid_keep_box kept when `keep_box`, triangulated, jump edges dropped. The grid's first
// point is the file's row `first_row`, column `first_col`.
void meshGrid(pcl::PointCloud<pcl::PointXYZ>& grid, const MeshLoadOptions& options,
              io_detail::RawMesh& raw, MeshLoadReport& report, bool keep_box = false,
              std::size_t first_row = 0, std::size_t first_col = 0) {
  report.grid_width = grid.width;
  report.grid_height = grid.height;
  const auto* box = keep_box && options.grid_keep_box ? &*options.grid_keep_box : nullptr;
  if (options.grid_max_spacing > 0.f)
    thinGrid(grid, options.grid_max_spacing, first_row, first_col, box, report);
  if (box) keepNearBox(grid, *box);
  triangulateOrganizedSoup(grid, options.organized_max_edge_factor, raw.vertices, raw.triangles,
                           &report.jump_edge_triangles_dropped);
  raw.variant = "organized";
  report.from_point_cloud = report.organized = true;
}

// Organized PCD -> grid mesh. Fails for an unorganized cloud: it has no connectivity.
bool triangulatePcd(const std::string& path, std::string_view bytes, const MeshLoadOptions& options,
                    io_detail::RawMesh& raw, MeshLoadReport& report, std::string* why) {
  pcl::PCLPointCloud2 blob;
  Eigen::Vector3f viewpoint;
  if (!io_detail::readPcd(path, bytes, blob, viewpoint, why)) return false;
  std::vector<float> x, y, z;
  if (!io_detail::readFloatField(blob, "x", x) || !io_detail::readFloatField(blob, "y", y) ||
      !io_detail::readFloatField(blob, "z", z))
    return io_detail::fail(why, "the PCD file has no x, y, z fields");
  if (blob.height <= 1) {
    // An unorganized cloud has no connectivity: reported as a point cloud by loadMesh().
    raw.has_face_element = false;
    raw.vertices.resize(x.size());
    raw.variant = "unorganized";
    return true;
  }
  pcl::PointCloud<pcl::PointXYZ> grid(blob.width, blob.height);
  for (std::size_t i = 0; i < grid.size(); ++i) grid[i].getVector3fMap() << x[i], y[i], z[i];
  meshGrid(grid, options, raw, report);
  if (!options.viewpoint) report.viewpoint = viewpoint;
  return true;
}

// PTX, E57 -> grid mesh of one scan (MeshLoadOptions::scan), shifted; LAS, an unorganized E57
// scan -> a cloud (no faces).
bool triangulateScan(const std::string& format, std::string_view bytes,
                     const MeshLoadOptions& options, io_detail::RawMesh& raw,
                     MeshLoadReport& report, std::string* why) {
  std::vector<io_detail::ScanData> scans;
  if (!io_detail::readScanFile(format, bytes, options.scan, scans, why)) return false;
  if (format == "ptx" || format == "e57") report.scans = scans.size();
  report.shift = io_detail::chooseShift(scans, options.shift);
  if (format == "las" || scans[0].height <= 1) {
    raw.has_face_element = false;
    raw.vertices.resize(scans[0].points.size());
    raw.variant = "unorganized";
    return true;
  }
  if (scans.size() > 1)
    return io_detail::fail(why, "the " + std::string(format == "e57" ? "E57" : "PTX") +
                                    " file holds " + std::to_string(scans.size()) +
                                    " scans, each its own grid: choose one with "
                                    "MeshLoadOptions::scan (0 to " +
                                    std::to_string(scans.size() - 1) +
                                    "; the app's --scan N), or load all of them as one cloud "
                                    "with pcl_spinrec::loadPointCloud()");
  const io_detail::ScanData& scan = scans[0];
  pcl::PointCloud<pcl::PointXYZ> grid(static_cast<std::uint32_t>(scan.width),
                                      static_cast<std::uint32_t>(scan.height));
  for (std::size_t i = 0; i < grid.size(); ++i)
    grid[i].getVector3fMap() = io_detail::shiftedPoint(scan.points[i], report.shift);
  meshGrid(grid, options, raw, report);
  if (!options.viewpoint && scan.scanner)
    report.viewpoint = io_detail::shiftedPoint(*scan.scanner, report.shift);
  return true;
}

bool parseFile(const std::string& path, const std::string& format, std::string_view bytes,
               const MeshLoadOptions& options, io_detail::RawMesh& raw, MeshLoadReport& report,
               std::string* why) {
  if (format == "ply") return io_detail::readPly(bytes, raw, why);
  if (format == "obj") return io_detail::readObj(bytes, raw, why);
  if (format == "stl") return io_detail::readStl(bytes, raw, why);
  if (format == "off") return io_detail::readOff(bytes, raw, why);
  if (format == "vtk") return io_detail::readVtk(bytes, raw, why);
  if (format == "ptx" || format == "las" || format == "e57")
    return triangulateScan(format, bytes, options, raw, report, why);
  return triangulatePcd(path, bytes, options, raw, report, why);
}

// Unit file normals for the final vertices, found by position (merging keeps the first of the
// coincident positions, cleaning only drops vertices). False when some vertex has none usable.
bool fileNormalsFor(const TriangleMesh& mesh, const io_detail::RawMesh& raw,
                    std::vector<Eigen::Vector3f>& normals) {
  auto unit = [](const Eigen::Vector3f& n, Eigen::Vector3f& out) {
    const float len = n.norm();
    if (!(len > 0.f) || !std::isfinite(len)) return false;
    out = n / len;
    return true;
  };
  // Nothing merged or dropped (a clean file, e.g. a scanner's mesh): the vertices are the file's
  // in its order, and a linear pass replaces the search by position.
  if (mesh.numVertices() == raw.vertices.size() &&
      std::equal(raw.vertices.begin(), raw.vertices.end(), mesh.vertices().begin())) {
    normals.resize(mesh.numVertices());
    for (std::size_t v = 0; v < mesh.numVertices(); ++v)
      if (!unit(raw.normals[v], normals[v])) return false;
    return true;
  }
  struct Hash {
    std::size_t operator()(const Eigen::Vector3f& p) const {
      const std::hash<float> h;
      return h(p.x()) * 73856093u ^ h(p.y()) * 19349663u ^ h(p.z()) * 83492791u;
    }
  };
  std::unordered_map<Eigen::Vector3f, Eigen::Vector3f, Hash> by_position;
  for (std::size_t v = 0; v < raw.vertices.size(); ++v)
    if (raw.vertices[v].allFinite()) by_position.emplace(raw.vertices[v], raw.normals[v]);
  normals.resize(mesh.numVertices());
  for (std::size_t v = 0; v < mesh.numVertices(); ++v) {
    const auto it = by_position.find(mesh.vertices()[v]);
    if (it == by_position.end() || !unit(it->second, normals[v])) return false;
  }
  return true;
}

// Applies the orientation policy; returns false (with *why) only for kTowardViewpoint without one.
bool orient(TriangleMesh& mesh, const io_detail::RawMesh& raw, const MeshLoadOptions& options,
            MeshLoadReport& report, std::string* why) {
  const std::optional<Eigen::Vector3f> viewpoint =
      options.viewpoint ? options.viewpoint : report.viewpoint;
  std::vector<Eigen::Vector3f> file_normals;
  const bool have_file_normals = !raw.normals.empty() && fileNormalsFor(mesh, raw, file_normals);
  for (int c = 0; c < mesh.numComponents(); ++c)
    if (!mesh.isComponentClosed(c)) ++report.open_components;

  if (options.orientation == Orientation::kKeepFile) {
    if (have_file_normals) {
      mesh.setNormals(std::move(file_normals));
      report.normal_orientation = "file normals (normalised)";
    } else {
      mesh.computeVertexNormals();
      report.normal_orientation = "computed from the file's winding";
    }
    return true;
  }
  const bool scan = report.from_point_cloud;
  const bool toward = options.orientation == Orientation::kTowardViewpoint ||
                      (options.orientation == Orientation::kAuto && scan);
  if (toward && !viewpoint)
    return io_detail::fail(why,
                           "normals should face a viewpoint but none is known; set "
                           "MeshLoadOptions::viewpoint");

  std::vector<char> flip(mesh.numComponents(), 0);
  if (toward) {
    const std::vector<double> facing = componentFacing(mesh, *viewpoint);
    for (int c = 0; c < mesh.numComponents(); ++c) flip[c] = facing[c] < 0.0;
  } else if (options.orientation == Orientation::kAuto) {
    // Open components: agree with the file's normals, else face the given viewpoint. Closed
    // components are handled by orientOutward() below.
    std::vector<double> vote(mesh.numComponents(), 0.0);
    if (have_file_normals) {
      mesh.computeVertexNormals();
      for (std::size_t v = 0; v < mesh.numVertices(); ++v)
        if (mesh.normals()[v].allFinite())
          vote[mesh.vertexComponents()[v]] += mesh.normals()[v].dot(file_normals[v]);
    } else if (options.viewpoint) {
      vote = componentFacing(mesh, *options.viewpoint);
    }
    for (int c = 0; c < mesh.numComponents(); ++c)
      flip[c] = !mesh.isComponentClosed(c) && vote[c] < 0.0;
  }
  const auto flipped = static_cast<std::size_t>(std::count(flip.begin(), flip.end(), 1));
  if (flipped > 0) mesh.flipComponentWinding(flip);
  report.components_flipped = flipped;
  if (toward) {
    mesh.computeVertexNormals();
    mesh.orientNormalsToward(*viewpoint);  // single vertices on folds still face the sensor
    report.viewpoint = viewpoint;
    report.normal_orientation = "toward the viewpoint";
  } else {
    report.components_flipped += mesh.orientOutward();  // also computes the normals
    report.viewpoint = options.orientation == Orientation::kAuto ? options.viewpoint : std::nullopt;
    report.normal_orientation =
        have_file_normals && options.orientation == Orientation::kAuto
            ? "closed components outward, open ones agree with the file normals"
            : "closed components outward";
  }
  return true;
}

/// The load's warnings from what the report counted.
void addLoadWarnings(MeshLoadReport& report) {
  if (report.clean.summary() != "clean") report.warnings.push_back(report.clean.summary());
  if (report.winding_triangles_flipped > 0)
    report.warnings.push_back(std::to_string(report.winding_triangles_flipped) +
                              " triangles flipped to make the winding consistent");
  if (report.winding_conflicts > 0)
    report.warnings.push_back(std::to_string(report.winding_conflicts) +
                              " edges cannot be oriented consistently (non-orientable surface)");
  if (report.polygons_triangulated > 0)
    report.warnings.push_back(std::to_string(report.polygons_triangulated) +
                              " polygons fan-triangulated");
  if (report.jump_edge_triangles_dropped > 0)
    report.warnings.push_back(std::to_string(report.jump_edge_triangles_dropped) +
                              " jump-edge triangles dropped");
}

/// Coincident vertices merged (MeshLoadOptions::merge_coincident_vertices), then the soup
/// cleaned; `vertices` and `triangles` start as the raw ones. The report counts both.
MeshCleanReport mergeAndClean(const io_detail::RawMesh& raw, const MeshLoadOptions& options,
                              std::vector<Eigen::Vector3f>& vertices,
                              std::vector<Eigen::Vector3i>& triangles) {
  std::size_t merged = 0;
  if (options.merge_coincident_vertices)
    merged = mergeCoincidentVertices(vertices, triangles, options.merge_tolerance);
  const std::size_t merged_degenerate = raw.triangles.size() - triangles.size();
  MeshCleanReport clean = cleanTriangleSoup(vertices, triangles);
  clean.merged_vertices = merged;
  clean.degenerate_triangles += merged_degenerate + raw.short_faces;
  return clean;
}

}  // namespace

bool MeshLoadOptions::validate(std::string* why) const {
  if (!(merge_tolerance >= 0.f) || !std::isfinite(merge_tolerance))
    return io_detail::fail(why, "merge_tolerance must be finite and >= 0");
  if (!(organized_max_edge_factor > 1.f) || !std::isfinite(organized_max_edge_factor))
    return io_detail::fail(why, "organized_max_edge_factor must be finite and > 1");
  if (viewpoint && !viewpoint->allFinite()) return io_detail::fail(why, "viewpoint must be finite");
  if (shift && !shift->allFinite()) return io_detail::fail(why, "shift must be finite");
  if (!(grid_max_spacing >= 0.f) || !std::isfinite(grid_max_spacing))
    return io_detail::fail(why,
                           "grid_max_spacing must be finite and >= 0 (metres; 0 keeps every "
                           "grid point)");
  if (grid_window && (grid_window->rows < 2 || grid_window->cols < 2))
    return io_detail::fail(why, "grid_window needs at least 2 rows and 2 columns (got " +
                                    std::to_string(grid_window->rows) + " x " +
                                    std::to_string(grid_window->cols) + ")");
  if (scan < -1)
    return io_detail::fail(why, "scan must be a scan index >= 0, or -1 for the only one (got " +
                                    std::to_string(scan) + ")");
  return true;
}

bool loadPcdGrid(const std::string& path, pcl::PointCloud<pcl::PointXYZ>& grid,
                 const std::optional<GridWindow>& window, std::string* error) {
  grid.clear();
  Eigen::Vector3f viewpoint;
  std::size_t width = 0, height = 0;
  std::string why;
  if (io_detail::lowerExtension(path) != "pcd") why = "not a .pcd file";
  if (why.empty() &&
      io_detail::readPcdGridWindow(path, window, grid, viewpoint, width, height, &why)) {
    grid.sensor_origin_ = Eigen::Vector4f(viewpoint.x(), viewpoint.y(), viewpoint.z(), 0.f);
    grid.is_dense = false;
    return true;
  }
  if (error) *error = io_detail::errorMessage("loadPcdGrid", path, why, "");
  return false;
}

bool loadMesh(const std::string& path, TriangleMesh& mesh, const MeshLoadOptions& options,
              MeshLoadReport* report_out, std::string* error) {
  mesh = TriangleMesh();
  MeshLoadReport report;
  report.path = path;
  auto failWith = [&](const std::string& problem, const char* hint) {
    if (error) *error = io_detail::errorMessage("loadMesh", path, problem, hint);
    if (report_out) *report_out = report;
    return false;
  };
  std::string why;
  if (!options.validate(&why)) return failWith("bad MeshLoadOptions: " + why, "");
  report.format = io_detail::lowerExtension(path);
  const std::string& format = report.format;
  if (format == "laz")
    return failWith("LAZ (compressed LAS) is not read",
                    "Decompress it first, e.g. `laszip -i scan.laz -o scan.las` or `pdal "
                    "translate scan.laz scan.las`, and load the .las");
  if (format != "ply" && format != "obj" && format != "stl" && format != "off" && format != "vtk" &&
      format != "pcd" && format != "ptx" && format != "las" && format != "e57")
    return failWith("unknown extension '" + format + "'", kFormats);
  io_detail::RawMesh raw;
  if (options.grid_window) {
    // One block of an organized binary PCD, read by rows.
    if (format != "pcd")
      return failWith("MeshLoadOptions::grid_window reads organized PCD files only, not ." + format,
                      "Load the whole file, or convert the scan to a binary PCD");
    pcl::PointCloud<pcl::PointXYZ> grid;
    Eigen::Vector3f viewpoint;
    std::size_t width = 0, height = 0;
    if (!io_detail::readPcdGridWindow(path, options.grid_window, grid, viewpoint, width, height,
                                      &why))
      return failWith(why, "");
    meshGrid(grid, options, raw, report, true, options.grid_window->row, options.grid_window->col);
    if (!options.viewpoint) report.viewpoint = viewpoint;
  } else {
    std::string bytes;
    if (!io_detail::readFileBytes(path, bytes, &why)) return failWith(why, "Check the path");
    if (bytes.empty()) return failWith("the file is empty (0 bytes)", "");
    if (!parseFile(path, format, bytes, options, raw, report, &why))
      return failWith(why, "Re-export or repair the file");
  }
  report.variant = raw.variant;
  report.file_normals = !raw.normals.empty();
  report.polygons_triangulated = raw.polygons_triangulated;
  report.short_faces_dropped = raw.short_faces;
  if (!raw.has_face_element)
    return failWith("this " +
                        std::string(format == "pcd"   ? "unorganized PCD"
                                    : format == "las" ? "LAS file"
                                    : format == "ptx" ? "PTX scan of one row"
                                    : format == "e57" ? "E57 scan without a grid"
                                                      : "PLY") +
                        " has " + std::to_string(raw.vertices.size()) +
                        " points and no faces: it is a point cloud, not a mesh",
                    "Load it with pcl_spinrec::loadPointCloud() and use the recognizer's "
                    "point-cloud path");
  const auto num_v = static_cast<int>(raw.vertices.size());
  for (std::size_t t = 0; t < raw.triangles.size() && !options.drop_out_of_range_faces; ++t)
    for (int k = 0; k < 3; ++k)
      if (raw.triangles[t][k] < 0 || raw.triangles[t][k] >= num_v)
        return failWith("triangle " + std::to_string(t) + " refers to vertex " +
                            std::to_string(raw.triangles[t][k]) + " but the file has only " +
                            std::to_string(num_v) + " vertices (corrupt face list)",
                        "Repair the file, or set MeshLoadOptions::drop_out_of_range_faces");

  std::vector<Eigen::Vector3f> vertices = raw.vertices;
  std::vector<Eigen::Vector3i> triangles = raw.triangles;
  report.clean = mergeAndClean(raw, options, vertices, triangles);
  if (triangles.empty())
    return failWith(raw.vertices.empty()
                        ? std::string("the file holds no vertices")
                        : "no valid triangle is left (" + std::to_string(raw.vertices.size()) +
                              " vertices, " + std::to_string(raw.triangles.size()) +
                              " triangles read; " + report.clean.summary() + ")",
                    "The mesh is empty");
  // A grid's triangles wind one way in the image plane and two triangles on an edge lie on its
  // two sides (triangulateOrganized()), so the winding is consistent already unless merged
  // vertices joined distinct grid points.
  const bool consistent_grid = raw.variant == "organized" && report.clean.merged_vertices == 0;
  if (options.orientation != Orientation::kKeepFile && !consistent_grid) {
    const WindingReport winding = makeWindingConsistent(triangles);
    report.winding_triangles_flipped = winding.triangles_flipped;
    report.winding_conflicts = winding.conflicting_edges;
  }
  mesh = TriangleMesh(std::move(vertices), std::move(triangles));
  if (!orient(mesh, raw, options, report, &why)) {
    mesh = TriangleMesh();
    return failWith(why, "");
  }

  addLoadWarnings(report);
  if (report_out) *report_out = report;
  return true;
}

}  // namespace pcl_spinrec
