// Conversions TriangleMesh <-> pcl::PolygonMesh / PointCloud<PointNormal> + polygons, saving
// PLY (read back by us and by PCL), winding repair, and grid triangulation of organized clouds
// against a brute-force check of the jump-edge rule.
#include <gtest/gtest.h>
#include <pcl/conversions.h>
#include <pcl/io/ply_io.h>

#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <random>

#include "io_test_util.h"
#include "pcl_spinrec/mesh/mesh_io.h"
#include "pcl_spinrec/mesh/mesh_winding.h"

namespace pcl_spinrec {
namespace {

TriangleMesh cubeWithNormals() {
  TriangleMesh mesh(test::cubeVertices(), test::cubeTriangles());
  mesh.computeVertexNormals();
  return mesh;
}

void expectSameMesh(const TriangleMesh& a, const TriangleMesh& b) {
  ASSERT_EQ(a.numVertices(), b.numVertices());
  ASSERT_EQ(a.numTriangles(), b.numTriangles());
  for (std::size_t v = 0; v < a.numVertices(); ++v) EXPECT_EQ(a.vertices()[v], b.vertices()[v]);
  for (std::size_t t = 0; t < a.numTriangles(); ++t) EXPECT_EQ(a.triangles()[t], b.triangles()[t]);
  ASSERT_EQ(a.hasNormals(), b.hasNormals());
  if (a.hasNormals()) {
    for (std::size_t v = 0; v < a.numVertices(); ++v)
      EXPECT_TRUE(a.normals()[v].isApprox(b.normals()[v], 1e-6f));
  }
}

TEST(MeshConversions, PolygonMeshRoundTripKeepsEverything) {
  const TriangleMesh cube = cubeWithNormals();
  const pcl::PolygonMesh polygon_mesh = toPolygonMesh(cube);
  EXPECT_EQ(polygon_mesh.cloud.width * polygon_mesh.cloud.height, 8u);
  EXPECT_EQ(polygon_mesh.polygons.size(), 12u);
  MeshCleanReport report;
  const TriangleMesh back = fromPolygonMesh(polygon_mesh, &report);
  EXPECT_EQ(report.summary(), "clean");
  expectSameMesh(cube, back);
}

TEST(MeshConversions, PolygonMeshWithoutNormalsGetsComputedOnes) {
  const TriangleMesh bare(test::cubeVertices(), test::cubeTriangles());
  const pcl::PolygonMesh polygon_mesh = toPolygonMesh(bare);
  for (const auto& field : polygon_mesh.cloud.fields) EXPECT_NE(field.name, "normal_x");
  const TriangleMesh back = fromPolygonMesh(polygon_mesh);
  ASSERT_TRUE(back.hasNormals());
  expectSameMesh(cubeWithNormals(), back);
}

TEST(MeshConversions, FromPolygonMeshCleansAndFanTriangulates) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  for (const auto& p : test::cubeVertices()) cloud.push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  cloud.push_back(pcl::PointXYZ(std::numeric_limits<float>::quiet_NaN(), 0.f, 0.f));  // vertex 8
  pcl::PolygonMesh polygon_mesh;
  pcl::toPCLPointCloud2(cloud, polygon_mesh.cloud);
  auto quad = [](pcl::index_t a, pcl::index_t b, pcl::index_t c, pcl::index_t d) {
    pcl::Vertices v;
    v.vertices = {a, b, c, d};
    return v;
  };
  polygon_mesh.polygons = {quad(0, 2, 3, 1), quad(4, 5, 7, 6), quad(0, 1, 5, 4),
                           quad(2, 6, 7, 3), quad(0, 4, 6, 2), quad(1, 3, 7, 5)};
  pcl::Vertices bad;
  bad.vertices = {0, 1, 8};  // uses the NaN vertex
  polygon_mesh.polygons.push_back(bad);
  bad.vertices = {0, 1, 42};  // out of range
  polygon_mesh.polygons.push_back(bad);
  MeshCleanReport report;
  const TriangleMesh mesh = fromPolygonMesh(polygon_mesh, &report);
  EXPECT_EQ(report.nonfinite_vertices, 1u);
  EXPECT_EQ(report.nonfinite_triangles, 1u);
  EXPECT_EQ(report.out_of_range_triangles, 1u);
  EXPECT_EQ(mesh.numVertices(), 8u);
  EXPECT_EQ(mesh.numTriangles(), 12u);
  EXPECT_NEAR(mesh.totalArea(), 6.0, 1e-6);
  EXPECT_TRUE(mesh.isComponentClosed(0));
}

TEST(MeshConversions, CloudAndPolygonsRoundTrip) {
  const TriangleMesh cube = cubeWithNormals();
  pcl::PointCloud<pcl::PointNormal> cloud;
  toCloud(cube, cloud);
  EXPECT_EQ(cloud.width, 8u);
  EXPECT_EQ(cloud.height, 1u);
  EXPECT_TRUE(cloud.is_dense);
  expectSameMesh(cube, fromCloudAndPolygons(cloud, toPolygons(cube)));

  const TriangleMesh bare(test::cubeVertices(), test::cubeTriangles());
  toCloud(bare, cloud);
  EXPECT_FALSE(cloud.is_dense);  // no normals: NaN
  EXPECT_TRUE(std::isnan(cloud[0].normal_x));
}

TEST(MeshIo, SavedPlyReadsBackExactlyByUsAndByPcl) {
  const TriangleMesh cube = cubeWithNormals();
  for (bool binary : {true, false}) {
    const std::string path =
        ::testing::TempDir() + (binary ? "/pcl_spinrec_saved_bin.ply" : "/pcl_spinrec_saved.ply");
    std::string error;
    ASSERT_TRUE(saveMeshPLY(path, cube, binary, &error)) << error;
    MeshLoadOptions keep;
    keep.orientation = MeshLoadOptions::NormalOrientation::kKeepFile;
    TriangleMesh back;
    ASSERT_TRUE(loadMesh(path, back, keep, nullptr, &error)) << error;
    expectSameMesh(cube, back);
    pcl::PolygonMesh reference;
    ASSERT_EQ(pcl::io::loadPLYFile(path, reference), 0);
    expectSameMesh(cube, fromPolygonMesh(reference));
  }
}

TEST(MeshIo, SaveFailsCleanlyInAMissingFolder) {
  std::string error;
  EXPECT_FALSE(
      saveMeshPLY(::testing::TempDir() + "/no/such/dir/m.ply", cubeWithNormals(), true, &error));
  EXPECT_NE(error.find("cannot create"), std::string::npos) << error;
}

TEST(MeshIo, PclWrittenPlyIsReadByOurReader) {
  const std::string path = ::testing::TempDir() + "/pcl_spinrec_pcl_written.ply";
  ASSERT_EQ(pcl::io::savePLYFileBinary(path, toPolygonMesh(cubeWithNormals())), 0);
  TriangleMesh mesh;
  std::string error;
  ASSERT_TRUE(loadMesh(path, mesh, {}, nullptr, &error)) << error;
  EXPECT_EQ(mesh.numVertices(), 8u);
  EXPECT_EQ(mesh.numTriangles(), 12u);
  EXPECT_NEAR(test::signedVolume(mesh), 1.0, 1e-6);
}

// ---- winding -----------------------------------------------------------------------------

// True when every edge with two triangles is traversed in opposite directions.
bool windingConsistent(const std::vector<Eigen::Vector3i>& triangles) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : triangles)
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  for (const auto& [edge, count] : directed)
    if (count > 1) return false;
  return true;
}

TEST(MeshWinding, RandomFlipsAreUndoneKeepingTheMajority) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Eigen::Vector3i> triangles = test::cubeTriangles();
    std::vector<int> order(12);
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    const int flips = 1 + static_cast<int>(rng() % 5);  // fewer than half
    for (int i = 0; i < flips; ++i) std::swap(triangles[order[i]][1], triangles[order[i]][2]);
    const WindingReport report = makeWindingConsistent(triangles);
    EXPECT_EQ(report.triangles_flipped, static_cast<std::size_t>(flips));
    EXPECT_EQ(report.conflicting_edges, 0u);
    EXPECT_EQ(report.patches, 1u);
    EXPECT_TRUE(windingConsistent(triangles));
    EXPECT_EQ(triangles, test::cubeTriangles());  // the majority orientation was outward
  }
}

TEST(MeshWinding, MoebiusStripReportsAConflict) {
  // A strip of n quads whose ends are glued with a half twist.
  const int n = 8;
  std::vector<Eigen::Vector3i> triangles;
  for (int i = 0; i < n; ++i) {
    const int a = 2 * i, b = 2 * i + 1;
    int c = 2 * (i + 1), d = 2 * (i + 1) + 1;
    if (i == n - 1) {
      c = 1;  // the twist: top meets bottom
      d = 0;
    }
    triangles.emplace_back(a, c, b);
    triangles.emplace_back(b, c, d);
  }
  const WindingReport report = makeWindingConsistent(triangles);
  EXPECT_GE(report.conflicting_edges, 1u);
}

// ---- organized grids ---------------------------------------------------------------------

// rows x cols grid with spacing h; columns >= step_col are `depth_jump` farther away.
pcl::PointCloud<pcl::PointXYZ> stepGrid(int rows, int cols, float h, int step_col,
                                        float depth_jump) {
  pcl::PointCloud<pcl::PointXYZ> grid(cols, rows);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      grid.at(c, r) = pcl::PointXYZ(c * h, r * h, 1.f + (c >= step_col ? depth_jump : 0.f));
  return grid;
}

TEST(OrganizedMesh, FlatGridGivesTwoTrianglesPerCell) {
  std::size_t dropped = 0;
  const TriangleMesh mesh = triangulateOrganized(stepGrid(6, 7, 0.01f, 99, 0.f), 5.f, &dropped);
  EXPECT_EQ(mesh.numVertices(), 42u);
  EXPECT_EQ(mesh.numTriangles(), 2u * 5u * 6u);
  EXPECT_EQ(dropped, 0u);
  EXPECT_EQ(mesh.numComponents(), 1);
  EXPECT_NEAR(mesh.totalArea(), 0.05 * 0.06, 1e-7);
  EXPECT_TRUE(windingConsistent(mesh.triangles()));
}

TEST(OrganizedMesh, JumpEdgesAtADepthStepAreDropped) {
  const int rows = 10, cols = 10;
  std::size_t dropped = 0;
  const TriangleMesh mesh =
      triangulateOrganized(stepGrid(rows, cols, 0.01f, 5, 0.5f), 5.f, &dropped);
  // The column of cells between columns 4 and 5 bridges the step: 2 triangles per row of cells.
  EXPECT_EQ(dropped, 2u * (rows - 1));
  EXPECT_EQ(mesh.numTriangles(), 2u * (rows - 1) * (cols - 1) - dropped);
  EXPECT_EQ(mesh.numComponents(), 2);
  // A small step (within 5x the spacing) is a slanted surface, not a jump.
  triangulateOrganized(stepGrid(rows, cols, 0.01f, 5, 0.02f), 5.f, &dropped);
  EXPECT_EQ(dropped, 0u);
}

TEST(OrganizedMesh, HolesGiveSingleTrianglesAndRandomGridsObeyTheEdgeRule) {
  auto grid = stepGrid(5, 5, 0.01f, 99, 0.f);
  grid.at(2, 2).x = std::numeric_limits<float>::quiet_NaN();
  std::vector<int> index;
  const TriangleMesh holed = triangulateOrganized(grid, 5.f, nullptr, &index);
  EXPECT_EQ(holed.numVertices(), 24u);
  EXPECT_EQ(index.size(), 24u);
  EXPECT_EQ(index[12], 13);                        // grid point 12 is the hole
  EXPECT_EQ(holed.numTriangles(), 2u * 16u - 4u);  // the 4 cells around it keep one each

  // Brute-force oracle on random depth maps: every kept edge passes, every dropped cell fails.
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> depth(1.f, 1.2f);
  for (int trial = 0; trial < 5; ++trial) {
    pcl::PointCloud<pcl::PointXYZ> random(12, 9);
    for (int r = 0; r < 9; ++r)
      for (int c = 0; c < 12; ++c) {
        const float z = (rng() % 4 == 0) ? depth(rng) + 1.f : depth(rng);
        random.at(c, r) = pcl::PointXYZ(c * 0.01f * z, r * 0.01f * z, z);
      }
    std::size_t dropped = 0;
    const TriangleMesh mesh = triangulateOrganized(random, 5.f, &dropped);
    std::vector<float> spacing(mesh.numVertices(), std::numeric_limits<float>::infinity());
    for (int r = 0; r < 9; ++r)
      for (int c = 0; c < 12; ++c)
        for (auto [dr, dc] :
             {std::pair{0, 1}, std::pair{1, 0}, std::pair{0, -1}, std::pair{-1, 0}}) {
          if (r + dr < 0 || r + dr >= 9 || c + dc < 0 || c + dc >= 12) continue;
          const float d =
              (random.at(c, r).getVector3fMap() - random.at(c + dc, r + dr).getVector3fMap())
                  .norm();
          spacing[r * 12 + c] = std::min(spacing[r * 12 + c], d);
        }
    for (const auto& t : mesh.triangles())
      for (int k = 0; k < 3; ++k) {
        const int a = t[k], b = t[(k + 1) % 3];
        EXPECT_LE((mesh.vertices()[a] - mesh.vertices()[b]).norm(),
                  5.f * std::min(spacing[a], spacing[b]));
      }
    EXPECT_EQ(mesh.numTriangles() + dropped, 2u * 8u * 11u);
  }
}

// loadMesh() skips the winding repair for a grid and flips components in place: both must give
// what the general path gives. Random depth maps with holes and jumps.
TEST(OrganizedMesh, GridsNeedNoWindingRepairAndFlippingInPlaceEqualsARebuild) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<float> depth(1.f, 1.2f);
  for (int trial = 0; trial < 8; ++trial) {
    SCOPED_TRACE(trial);
    pcl::PointCloud<pcl::PointXYZ> grid(17, 13);
    for (int r = 0; r < 13; ++r)
      for (int c = 0; c < 17; ++c) {
        const float z = (rng() % 5 == 0) ? depth(rng) + 1.f : depth(rng);
        grid.at(c, r) = pcl::PointXYZ(c * 0.01f * z, r * 0.01f * z, z);
        if (rng() % 9 == 0) grid.at(c, r).x = std::numeric_limits<float>::quiet_NaN();
      }
    std::vector<int> index, soup_index;
    const TriangleMesh mesh = triangulateOrganized(grid, 5.f, nullptr, &index);
    std::vector<Eigen::Vector3f> vertices;
    std::vector<Eigen::Vector3i> triangles;
    std::size_t dropped = 0, soup_dropped = 0;
    triangulateOrganized(grid, 5.f, &dropped);
    triangulateOrganizedSoup(grid, 5.f, vertices, triangles, &soup_dropped, &soup_index);
    EXPECT_EQ(vertices, mesh.vertices());
    EXPECT_EQ(triangles, mesh.triangles());
    EXPECT_EQ(soup_index, index);
    EXPECT_EQ(soup_dropped, dropped);
    const WindingReport winding = makeWindingConsistent(triangles);
    EXPECT_EQ(winding.triangles_flipped, 0u);
    EXPECT_EQ(winding.conflicting_edges, 0u);
    ASSERT_GT(mesh.numComponents(), 1);

    std::vector<char> flip(mesh.numComponents(), 0);
    for (int c = 0; c < mesh.numComponents(); c += 2) flip[c] = 1;
    TriangleMesh with_normals = mesh;
    with_normals.computeVertexNormals();
    const TriangleMesh rebuilt = flipComponents(with_normals, flip);
    TriangleMesh in_place = with_normals;
    in_place.flipComponentWinding(flip);
    ASSERT_EQ(in_place.triangles(), rebuilt.triangles());
    for (int t = 0; t < static_cast<int>(rebuilt.numTriangles()); ++t)
      EXPECT_EQ(in_place.triangleNeighbors(t), rebuilt.triangleNeighbors(t)) << t;
    EXPECT_EQ(in_place.triangleComponents(), rebuilt.triangleComponents());
    EXPECT_EQ(in_place.numBoundaryEdges(), rebuilt.numBoundaryEdges());
    EXPECT_EQ(in_place.resolution(), rebuilt.resolution());
    for (std::size_t v = 0; v < rebuilt.numVertices(); ++v) {
      EXPECT_EQ(in_place.vertexNeighbors(static_cast<int>(v)).size(),
                rebuilt.vertexNeighbors(static_cast<int>(v)).size());
      const Eigen::Vector3f a = in_place.normals()[v], b = rebuilt.normals()[v];
      EXPECT_TRUE((a.array() == b.array()).all() || (!a.allFinite() && !b.allFinite())) << v;
    }
    EXPECT_NE(in_place.triangles(), mesh.triangles());
  }
}

TEST(OrganizedMesh, UnorganizedOrBadFactorGivesEmptyMesh) {
  pcl::PointCloud<pcl::PointXYZ> line(5, 1);
  EXPECT_TRUE(triangulateOrganized(line, 5.f).empty());
  EXPECT_TRUE(triangulateOrganized(stepGrid(3, 3, 1.f, 9, 0.f), 0.f).empty());
}

}  // namespace
}  // namespace pcl_spinrec
