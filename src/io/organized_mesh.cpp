#include "pcl_spinrec/mesh/organized_mesh.h"

#include <algorithm>
#include <limits>

namespace pcl_spinrec {

void triangulateOrganizedSoup(const pcl::PointCloud<pcl::PointXYZ>& grid, float max_edge_factor,
                              std::vector<Eigen::Vector3f>& vertices,
                              std::vector<Eigen::Vector3i>& triangles, std::size_t* dropped,
                              std::vector<int>* grid_index) {
  if (dropped) *dropped = 0;
  if (grid_index) grid_index->clear();
  vertices.clear();
  triangles.clear();
  const int rows = static_cast<int>(grid.height), cols = static_cast<int>(grid.width);
  if (rows < 2 || cols < 2 || !(max_edge_factor > 0.f) ||
      grid.size() != static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols))
    return;

  // Vertex index of each finite grid point, -1 for invalid ones.
  std::vector<int> vertex_of(grid.size(), -1);
  for (std::size_t i = 0; i < grid.size(); ++i) {
    if (!grid[i].getVector3fMap().allFinite()) continue;
    vertex_of[i] = static_cast<int>(vertices.size());
    vertices.push_back(grid[i].getVector3fMap());
    if (grid_index) grid_index->push_back(static_cast<int>(i));
  }

  // Local spacing: distance to the nearest finite 4-neighbour.
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<float> spacing(vertices.size(), inf);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const int v = vertex_of[static_cast<std::size_t>(r) * cols + c];
      if (v < 0) continue;
      const int dr[4] = {-1, 1, 0, 0}, dc[4] = {0, 0, -1, 1};
      for (int k = 0; k < 4; ++k) {
        const int rr = r + dr[k], cc = c + dc[k];
        if (rr < 0 || rr >= rows || cc < 0 || cc >= cols) continue;
        const int w = vertex_of[static_cast<std::size_t>(rr) * cols + cc];
        if (w >= 0) spacing[v] = std::min(spacing[v], (vertices[v] - vertices[w]).norm());
      }
    }
  auto edgeOk = [&](int a, int b) {
    return (vertices[a] - vertices[b]).norm() <= max_edge_factor * std::min(spacing[a], spacing[b]);
  };

  std::size_t jump = 0;
  auto emit = [&](int a, int b, int c) {
    if (edgeOk(a, b) && edgeOk(b, c) && edgeOk(c, a))
      triangles.emplace_back(a, b, c);
    else
      ++jump;
  };
  for (int r = 0; r + 1 < rows; ++r)
    for (int c = 0; c + 1 < cols; ++c) {
      // Cell corners: a (r,c), b (r,c+1), c (r+1,c), d (r+1,c+1). Every triangle below has the
      // same orientation in the image plane as (a, c, b).
      const int va = vertex_of[static_cast<std::size_t>(r) * cols + c];
      const int vb = vertex_of[static_cast<std::size_t>(r) * cols + c + 1];
      const int vc = vertex_of[static_cast<std::size_t>(r + 1) * cols + c];
      const int vd = vertex_of[static_cast<std::size_t>(r + 1) * cols + c + 1];
      const int valid = (va >= 0) + (vb >= 0) + (vc >= 0) + (vd >= 0);
      if (valid == 4) {
        // The shorter diagonal gives better-shaped triangles and follows creases.
        if ((vertices[va] - vertices[vd]).squaredNorm() <=
            (vertices[vb] - vertices[vc]).squaredNorm()) {
          emit(va, vc, vd);
          emit(va, vd, vb);
        } else {
          emit(va, vc, vb);
          emit(vb, vc, vd);
        }
      } else if (valid == 3) {
        if (va < 0) emit(vb, vc, vd);
        if (vb < 0) emit(va, vc, vd);
        if (vc < 0) emit(va, vd, vb);
        if (vd < 0) emit(va, vc, vb);
      }
    }
  if (dropped) *dropped = jump;
}

TriangleMesh triangulateOrganized(const pcl::PointCloud<pcl::PointXYZ>& grid, float max_edge_factor,
                                  std::size_t* dropped, std::vector<int>* grid_index) {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;
  triangulateOrganizedSoup(grid, max_edge_factor, vertices, triangles, dropped, grid_index);
  if (vertices.empty()) return TriangleMesh();
  return TriangleMesh(std::move(vertices), std::move(triangles));
}

double organizedMeshArea(const pcl::PointCloud<pcl::PointXYZ>& grid, float max_edge_factor,
                         std::size_t band_rows) {
  const std::size_t rows = grid.height, cols = grid.width;
  if (rows < 2 || cols < 2 || grid.size() != rows * cols || band_rows == 0) return 0.0;
  double area = 0.0;
  for (std::size_t r0 = 0; r0 + 1 < rows; r0 += band_rows) {
    // Cells with their top row in [r0, r1); their corners' spacing looks one row further out.
    const std::size_t r1 = std::min(rows - 1, r0 + band_rows);
    const std::size_t first = r0 > 0 ? r0 - 1 : 0, last = std::min(rows, r1 + 2);
    pcl::PointCloud<pcl::PointXYZ> band(static_cast<std::uint32_t>(cols),
                                        static_cast<std::uint32_t>(last - first));
    std::copy(grid.begin() + static_cast<std::ptrdiff_t>(first * cols),
              grid.begin() + static_cast<std::ptrdiff_t>(last * cols), band.begin());
    std::vector<int> index;
    std::vector<Eigen::Vector3f> vertices;
    std::vector<Eigen::Vector3i> triangles;
    triangulateOrganizedSoup(band, max_edge_factor, vertices, triangles, nullptr, &index);
    for (const Eigen::Vector3i& tri : triangles) {
      std::size_t top = rows;
      for (int k = 0; k < 3; ++k)
        top = std::min(
            top, first + static_cast<std::size_t>(index[static_cast<std::size_t>(tri[k])]) / cols);
      // TriangleMesh::triangleArea(), term for term.
      if (top >= r0 && top < r1)
        area +=
            0.5f *
            (vertices[tri[1]] - vertices[tri[0]]).cross(vertices[tri[2]] - vertices[tri[0]]).norm();
    }
  }
  return area;
}

}  // namespace pcl_spinrec
