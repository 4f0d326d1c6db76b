#pragma once
/// \file organized_mesh.h
/// Triangulating an organized cloud (a scanner's row x column grid) as a grid mesh.

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstddef>
#include <vector>

#include "pcl_spinrec/core/triangle_mesh.h"

namespace pcl_spinrec {

/// A block of an organized grid: rows [row, row + rows) and columns [col, col + cols).
struct GridWindow {
  std::size_t row = 0, rows = 0, col = 0, cols = 0;
};

/// Organized cloud (height > 1) -> TriangleMesh. Each grid cell with four finite corners gives two
/// triangles split along its shorter diagonal; a cell with three finite corners gives one. A
/// triangle is dropped when one of its edges (a, b) is longer than
/// `max_edge_factor * min(spacing(a), spacing(b))`, where spacing(p) is the distance from p to its
/// nearest finite 4-neighbour in the grid: such edges bridge depth discontinuities (jump edges)
/// between a foreground object and the background. Only finite points become vertices (in
/// row-major order; `grid_index`, when given, receives each vertex's index in the cloud). All
/// triangles wind the same way in the image (row, column) plane; orient them with
/// componentFacing() / orientNormalsToward(). Returns an empty mesh for an unorganized cloud or a
/// non-positive factor. `dropped` receives the number of jump-edge triangles removed.
///
/// We do not use pcl::OrganizedFastMesh: its jump test is a depth-dependent edge length
/// (a + b z + c z^2 from the sensor), not a multiple of the local grid spacing, and it keeps the
/// cloud's NaN points as vertices.
TriangleMesh triangulateOrganized(const pcl::PointCloud<pcl::PointXYZ>& grid, float max_edge_factor,
                                  std::size_t* dropped = nullptr,
                                  std::vector<int>* grid_index = nullptr);

/// triangulateOrganized() as a triangle soup, without the mesh topology TriangleMesh builds: the
/// same vertices and triangles in the same order (both empty for an unorganized grid). For a
/// caller that builds its own mesh from them (loadMesh()).
void triangulateOrganizedSoup(const pcl::PointCloud<pcl::PointXYZ>& grid, float max_edge_factor,
                              std::vector<Eigen::Vector3f>& vertices,
                              std::vector<Eigen::Vector3i>& triangles,
                              std::size_t* dropped = nullptr,
                              std::vector<int>* grid_index = nullptr);

/// triangulateOrganized(grid, max_edge_factor).totalArea(), computed in bands of `band_rows`
/// rows (each meshed with the rows around it that its jump test looks at) without building the
/// whole mesh: the same triangles, summed in the same order. For a scan too large to mesh whole.
double organizedMeshArea(const pcl::PointCloud<pcl::PointXYZ>& grid, float max_edge_factor,
                         std::size_t band_rows = 256);

}  // namespace pcl_spinrec
