// MeshLoadOptions::grid_window: a block of an organized binary PCD, read by rows, gives the
// whole grid's mesh inside the block (same vertices, triangles and normals after the same crop),
// and every file or block it cannot read that way is refused with the reason. A grid denser than
// MeshLoadOptions::grid_max_spacing keeps every k-th row and m-th column of the file.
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

/// A wall x = 4 seen from the origin: 2 mm between rows (z), 1 mm between columns (y), with holes
/// of no return.
pcl::PointCloud<pcl::PointXYZ> denseWall(int cols, int rows) {
  pcl::PointCloud<pcl::PointXYZ> grid(static_cast<std::uint32_t>(cols),
                                      static_cast<std::uint32_t>(rows));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const bool hole = (r * 7 + c * 13) % 97 == 0;
      // A gentle bend so that the normals differ from vertex to vertex.
      const float y = 0.001f * static_cast<float>(c), z = 0.002f * static_cast<float>(r);
      if (hole)
        grid.at(c, r).getVector3fMap() << nan, nan, nan;
      else
        grid.at(c, r).getVector3fMap() << 4.f + 2.f * y * y, y, z;
    }
  grid.sensor_origin_ = Eigen::Vector4f::Zero();
  grid.is_dense = false;
  return grid;
}

TEST(GridWindow, ADenseGridIsThinnedByWholeRowsAndColumnsCountedFromTheFilesFirst) {
  const pcl::PointCloud<pcl::PointXYZ> grid = denseWall(90, 60);
  const std::string path = ::testing::TempDir() + "/pcl_spinrec_grid_dense.pcd";
  ASSERT_EQ(pcl::io::savePCDFileBinary(path, grid), 0);
  // The file of every 2nd row and every 4th column alone, meshed as it is.
  auto thinned = [&](int k, int m) {
    pcl::PointCloud<pcl::PointXYZ> thin(static_cast<std::uint32_t>((grid.width + m - 1) / m),
                                        static_cast<std::uint32_t>((grid.height + k - 1) / k));
    for (std::uint32_t r = 0; r < thin.height; ++r)
      for (std::uint32_t c = 0; c < thin.width; ++c)
        thin.at(static_cast<int>(c), static_cast<int>(r)) =
            grid.at(static_cast<int>(c) * m, static_cast<int>(r) * k);
    thin.sensor_origin_ = grid.sensor_origin_;
    const std::string thin_path = ::testing::TempDir() + "/pcl_spinrec_grid_thinned.pcd";
    EXPECT_EQ(pcl::io::savePCDFileBinary(thin_path, thin), 0);
    TriangleMesh mesh;
    std::string why;
    EXPECT_TRUE(loadMesh(thin_path, mesh, MeshLoadOptions(), nullptr, &why)) << why;
    return mesh;
  };
  std::string why;
  MeshLoadOptions options;
  MeshLoadReport report;
  TriangleMesh all, mesh;
  ASSERT_TRUE(loadMesh(path, all, options, &report, &why)) << why;
  EXPECT_EQ(report.grid_row_stride, 1u);
  EXPECT_EQ(report.grid_col_stride, 1u);
  // 4.5 mm: 2 rows (4 mm), 4 columns (4 mm).
  options.grid_max_spacing = 0.0045f;
  ASSERT_TRUE(loadMesh(path, mesh, options, &report, &why)) << why;
  EXPECT_EQ(report.grid_row_stride, 2u);
  EXPECT_EQ(report.grid_col_stride, 4u);
  EXPECT_EQ(report.grid_width, 90u);
  EXPECT_EQ(report.grid_height, 60u);
  const TriangleMesh expected = thinned(2, 4);
  EXPECT_GT(expected.numTriangles(), 300u);
  expectSameMesh(expected, mesh);
  // 3.9 mm: every row, 3 columns.
  options.grid_max_spacing = 0.0039f;
  ASSERT_TRUE(loadMesh(path, mesh, options, &report, &why)) << why;
  EXPECT_EQ(report.grid_row_stride, 1u);
  EXPECT_EQ(report.grid_col_stride, 3u);
  expectSameMesh(thinned(1, 3), mesh);
  // A block that starts off the strides keeps the same points of the file: its mesh inside the
  // box is the thinned whole grid's, 2 kept rows and columns in from the block's edges.
  options.grid_max_spacing = 0.0045f;
  const Eigen::Vector3f lo(3.9f, 0.021f, 0.033f), hi(4.2f, 0.061f, 0.081f);
  GridWindow w = windowOf(grid, lo, hi);
  w.row -= 8;
  w.col -= 8;
  w.rows += 16;
  w.cols += 16;
  ASSERT_TRUE(w.row % 2 != 0 || w.col % 4 != 0) << "the test wants a block off the strides";
  options.grid_window = w;
  options.grid_keep_box = std::make_pair(lo, hi);
  TriangleMesh block;
  ASSERT_TRUE(loadMesh(path, block, options, &report, &why)) << why;
  EXPECT_EQ(report.grid_row_stride, 2u);
  EXPECT_EQ(report.grid_col_stride, 4u);
  EXPECT_LT(block.numVertices(), expected.numVertices());
  const TriangleMesh inside = cropped(expected, lo, hi);
  EXPECT_GT(inside.numTriangles(), 50u);
  expectSameMesh(inside, cropped(block, lo, hi));
  // Through loadSurface(), as the campaign's tiles load.
  SurfaceLoadOptions surface_options;
  surface_options.grid_window = w;
  surface_options.grid_keep_box = options.grid_keep_box;
  surface_options.grid_max_spacing = 0.0045f;
  SurfaceInput surface;
  ASSERT_TRUE(loadSurface(path, surface, surface_options, &why)) << why;
  expectSameMesh(inside, cropped(surface.mesh, lo, hi));
  EXPECT_NE(surface.description.find("grid rows every 2, columns every 4"), std::string::npos)
      << surface.description;
  // Unusable values are refused.
  for (float bad :
       {-0.001f, std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    options.grid_max_spacing = bad;
    EXPECT_FALSE(loadMesh(path, mesh, options, nullptr, &why));
    EXPECT_NE(why.find("grid_max_spacing must be finite and >= 0"), std::string::npos) << why;
  }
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
