// MeshLoadOptions::grid_window: a block of an organized binary PCD, read by rows, gives the
// whole grid's mesh inside the block (same vertices, triangles and normals after the same crop),
// and every file or block it cannot read that way is refused with the reason.
#include <gtest/gtest.h>

#include <pcl/io/pcd_io.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "io/io_test_util.h"
#include "pcl_spinrec/mesh/mesh_io.h"
#include "pcl_spinrec/recognition/recognizer.h"

namespace pcl_spinrec {
namespace {

/// A scanner's grid seen from (0, 0, 1.5): a floor, a wall and a box in front of the wall (jump
/// edges), with holes of no return.
pcl::PointCloud<pcl::PointXYZ> scannerGrid(int cols, int rows) {
  pcl::PointCloud<pcl::PointXYZ> grid(static_cast<std::uint32_t>(cols),
                                      static_cast<std::uint32_t>(rows));
  const Eigen::Vector3f eye(0.f, 0.f, 1.5f);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const float az = -0.8f + 1.6f * static_cast<float>(c) / static_cast<float>(cols - 1);
      const float el = -0.7f + 1.0f * static_cast<float>(r) / static_cast<float>(rows - 1);
      const Eigen::Vector3f dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                std::sin(el));
      float t = std::numeric_limits<float>::infinity();
      if (dir.z() < 0.f) t = std::min(t, -eye.z() / dir.z());  // floor z = 0
      if (dir.x() > 0.f) t = std::min(t, 4.f / dir.x());       // wall x = 4
      const float tb = 2.5f / dir.x();                         // box face x = 2.5
      const Eigen::Vector3f pb = eye + tb * dir;
      if (dir.x() > 0.f && std::abs(pb.y()) < 0.4f && pb.z() > 0.f && pb.z() < 0.8f)
        t = std::min(t, tb);
      const bool hole = (r * 7 + c * 13) % 97 == 0;
      if (!std::isfinite(t) || hole)
        grid.at(c, r).getVector3fMap() << nan, nan, nan;
      else
        grid.at(c, r).getVector3fMap() = eye + t * dir;
    }
  grid.sensor_origin_ = Eigen::Vector4f(eye.x(), eye.y(), eye.z(), 0.f);
  grid.is_dense = false;
  return grid;
}

/// cropSurface() of the mesh: the app's --crop and the campaign's tiles.
TriangleMesh cropped(const TriangleMesh& mesh, const Eigen::Vector3f& lo,
                     const Eigen::Vector3f& hi) {
  SurfaceInput s;
  s.mesh = mesh;
  cropSurface(s, lo, hi);
  EXPECT_TRUE(s.mesh.hasNormals());
  return s.mesh;
}

/// The block of rows and columns that holds every grid point inside the box, 2 cells more on each
/// side, within the grid.
GridWindow windowOf(const pcl::PointCloud<pcl::PointXYZ>& grid, const Eigen::Vector3f& lo,
                    const Eigen::Vector3f& hi) {
  long r0 = static_cast<long>(grid.height), r1 = -1, c0 = static_cast<long>(grid.width), c1 = -1;
  for (long r = 0; r < static_cast<long>(grid.height); ++r)
    for (long c = 0; c < static_cast<long>(grid.width); ++c) {
      const Eigen::Vector3f p = grid.at(static_cast<int>(c), static_cast<int>(r)).getVector3fMap();
      if (!p.allFinite() || !(p.array() >= lo.array()).all() || !(p.array() <= hi.array()).all())
        continue;
      r0 = std::min(r0, r);
      r1 = std::max(r1, r);
      c0 = std::min(c0, c);
      c1 = std::max(c1, c);
    }
  EXPECT_GE(r1, 0) << "the box holds no grid point";
  r0 = std::max(0L, r0 - 2);
  c0 = std::max(0L, c0 - 2);
  r1 = std::min(static_cast<long>(grid.height) - 1, r1 + 2);
  c1 = std::min(static_cast<long>(grid.width) - 1, c1 + 2);
  GridWindow w;
  w.row = static_cast<std::size_t>(r0);
  w.rows = static_cast<std::size_t>(r1 - r0 + 1);
  w.col = static_cast<std::size_t>(c0);
  w.cols = static_cast<std::size_t>(c1 - c0 + 1);
  return w;
}

void expectSameMesh(const TriangleMesh& a, const TriangleMesh& b) {
  ASSERT_EQ(a.numVertices(), b.numVertices());
  ASSERT_EQ(a.numTriangles(), b.numTriangles());
  for (std::size_t v = 0; v < a.numVertices(); ++v) {
    ASSERT_EQ(a.vertices()[v], b.vertices()[v]) << "vertex " << v;
    ASSERT_EQ(a.normals()[v], b.normals()[v]) << "normal " << v;
  }
  for (std::size_t t = 0; t < a.numTriangles(); ++t)
    ASSERT_EQ(a.triangles()[t], b.triangles()[t]) << "triangle " << t;
}

TEST(GridWindow, ABlockGivesTheWholeGridsMeshInsideIt) {
  const pcl::PointCloud<pcl::PointXYZ> grid = scannerGrid(160, 90);
  const std::string path = ::testing::TempDir() + "/pcl_spinrec_grid_window.pcd";
  ASSERT_EQ(pcl::io::savePCDFileBinary(path, grid), 0);
  TriangleMesh whole;
  std::string why;
  ASSERT_TRUE(loadMesh(path, whole, MeshLoadOptions(), nullptr, &why)) << why;
  // Boxes across the box's jump edges, the floor, the wall, and one at the grid's corner.
  const std::vector<std::pair<Eigen::Vector3f, Eigen::Vector3f>> boxes = {
      {{2.f, -0.6f, -1.f}, {3.f, 0.2f, 5.f}},
      {{0.5f, -1.f, -1.f}, {2.f, 0.5f, 5.f}},
      {{3.5f, 0.f, -1.f}, {5.f, 5.f, 5.f}},
      {{-10.f, -10.f, -10.f}, {10.f, 10.f, 10.f}},
  };
  for (const auto& [lo, hi] : boxes) {
    SCOPED_TRACE("box " + std::to_string(lo.x()) + ".." + std::to_string(hi.x()));
    MeshLoadOptions options;
    options.grid_window = windowOf(grid, lo, hi);
    TriangleMesh block;
    MeshLoadReport report;
    ASSERT_TRUE(loadMesh(path, block, options, &report, &why)) << why;
    EXPECT_EQ(report.grid_width, options.grid_window->cols);
    EXPECT_EQ(report.grid_height, options.grid_window->rows);
    ASSERT_TRUE(report.viewpoint);
    EXPECT_EQ(*report.viewpoint, Eigen::Vector3f(0.f, 0.f, 1.5f));
    const TriangleMesh a = cropped(whole, lo, hi), b = cropped(block, lo, hi);
    EXPECT_GT(a.numTriangles(), 100u);
    expectSameMesh(a, b);
    // Meshing only the grid near the box gives the same, from fewer vertices.
    options.grid_keep_box = std::make_pair(lo, hi);
    TriangleMesh near;
    ASSERT_TRUE(loadMesh(path, near, options, &report, &why)) << why;
    EXPECT_LE(near.numVertices(), block.numVertices());
    expectSameMesh(a, cropped(near, lo, hi));
  }
  // loadPcdGrid(): the whole grid as written, and a block of it.
  pcl::PointCloud<pcl::PointXYZ> read, block;
  ASSERT_TRUE(loadPcdGrid(path, read, std::nullopt, &why)) << why;
  ASSERT_EQ(read.width, grid.width);
  ASSERT_EQ(read.height, grid.height);
  EXPECT_EQ(read.sensor_origin_, grid.sensor_origin_);
  for (std::size_t i = 0; i < grid.size(); ++i) {
    const Eigen::Vector3f a = grid[i].getVector3fMap(), b = read[i].getVector3fMap();
    ASSERT_TRUE(a.allFinite() ? a == b : !b.allFinite()) << "point " << i;
  }
  ASSERT_TRUE(loadPcdGrid(path, block, GridWindow{10, 5, 20, 7}, &why)) << why;
  ASSERT_EQ(block.width, 7u);
  ASSERT_EQ(block.height, 5u);
  for (int r = 0; r < 5; ++r)
    for (int c = 0; c < 7; ++c) {
      const Eigen::Vector3f a = grid.at(20 + c, 10 + r).getVector3fMap(),
                            b = block.at(c, r).getVector3fMap();
      ASSERT_TRUE(a.allFinite() ? a == b : !b.allFinite()) << r << ", " << c;
    }
  // Through loadSurface(), as the campaign's tiles load.
  SurfaceLoadOptions surface_options;
  surface_options.grid_window = windowOf(grid, boxes[0].first, boxes[0].second);
  SurfaceInput surface;
  ASSERT_TRUE(loadSurface(path, surface, surface_options, &why)) << why;
  ASSERT_TRUE(surface.isMesh());
  ASSERT_TRUE(surface.viewpoint);
  expectSameMesh(cropped(whole, boxes[0].first, boxes[0].second),
                 cropped(surface.mesh, boxes[0].first, boxes[0].second));
}

TEST(GridWindow, TheAreaOfTheGridMeshIsSummedBandByBandAsWhole) {
  const pcl::PointCloud<pcl::PointXYZ> grid = scannerGrid(160, 90);
  const double whole = triangulateOrganized(grid, 5.f).totalArea();
  EXPECT_GT(whole, 1.0);
  for (std::size_t band : {1, 2, 7, 64, 89, 90, 1000}) {
    SCOPED_TRACE("bands of " + std::to_string(band) + " rows");
    EXPECT_EQ(organizedMeshArea(grid, 5.f, band), whole);
  }
  EXPECT_EQ(organizedMeshArea(grid, 5.f, 0), 0.0);
}

TEST(GridWindow, WhatCannotBeReadByRowsIsRefused) {
  const pcl::PointCloud<pcl::PointXYZ> grid = scannerGrid(40, 30);
  const std::string binary = ::testing::TempDir() + "/pcl_spinrec_grid_window_small.pcd";
  const std::string ascii = ::testing::TempDir() + "/pcl_spinrec_grid_window_ascii.pcd";
  const std::string flat = ::testing::TempDir() + "/pcl_spinrec_grid_window_flat.pcd";
  ASSERT_EQ(pcl::io::savePCDFileBinary(binary, grid), 0);
  ASSERT_EQ(pcl::io::savePCDFileASCII(ascii, grid), 0);
  pcl::PointCloud<pcl::PointXYZ> list = grid;
  list.width = static_cast<std::uint32_t>(list.size());
  list.height = 1;
  ASSERT_EQ(pcl::io::savePCDFileBinary(flat, list), 0);
  const std::string ply =
      test::writeTemp("grid_window.ply",
                      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                      "property float y\nproperty float z\nelement face 1\n"
                      "property list uchar int vertex_indices\nend_header\n"
                      "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  auto refused = [](const std::string& path, GridWindow w, const std::string& expected) {
    MeshLoadOptions options;
    options.grid_window = w;
    TriangleMesh mesh;
    std::string why;
    EXPECT_FALSE(loadMesh(path, mesh, options, nullptr, &why)) << path;
    EXPECT_NE(why.find(expected), std::string::npos) << why;
    EXPECT_NE(why.find(path), std::string::npos) << why;
    // loadSurface() does not fall back to reading the file whole.
    SurfaceLoadOptions surface_options;
    surface_options.grid_window = w;
    SurfaceInput surface;
    std::string surface_why;
    EXPECT_FALSE(loadSurface(path, surface, surface_options, &surface_why)) << path;
    EXPECT_NE(surface_why.find(expected), std::string::npos) << surface_why;
  };
  refused(ascii, {0, 10, 0, 10}, "DATA ascii");
  refused(flat, {0, 10, 0, 10}, "not organized");
  refused(ply, {0, 10, 0, 10}, "organized PCD files only");
  refused(binary, {25, 10, 0, 10}, "not inside the 40 x 30 grid");
  refused(binary, {0, 10, 35, 6}, "not inside the 40 x 30 grid");
  refused(binary, {0, 1, 0, 10}, "at least 2 rows and 2 columns");
  // A body shorter than the header says.
  const std::string bytes = test::readAll(binary);
  const std::string cut =
      test::writeTemp("grid_window_cut.pcd", bytes.substr(0, bytes.size() - 64));
  refused(cut, {0, 10, 0, 10}, "truncated");
}

}  // namespace
}  // namespace pcl_spinrec
