// Bad input: every case gives false and a message naming the file and the problem (or, for the
// repairable cases, a loaded mesh with the repair counted), and never a crash or a print from
// our code.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "io_test_util.h"
#include "pcl_spinrec/mesh/mesh_io.h"
#include "support/test_data.h"

namespace pcl_spinrec {
namespace {

using test::writeTemp;

// Expects loadMesh to fail with a message that names the file and contains `problem`.
void expectLoadError(const std::string& path, const std::string& problem,
                     const MeshLoadOptions& options = {}) {
  TriangleMesh mesh;
  std::string error;
  EXPECT_FALSE(loadMesh(path, mesh, options, nullptr, &error)) << path;
  EXPECT_NE(error.find("'" + path + "'"), std::string::npos) << error;
  EXPECT_NE(error.find(problem), std::string::npos) << "expected '" << problem << "' in: " << error;
  EXPECT_TRUE(mesh.empty());
}

const char* kTetraOff =
    "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

TEST(MeshBadInput, MissingFile) {
  expectLoadError(::testing::TempDir() + "/no_such_mesh.off", "the file does not exist");
}

TEST(MeshBadInput, DirectoryInsteadOfFile) {
  const std::string dir = ::testing::TempDir() + "/pcl_spinrec_io_dir.off";
  std::filesystem::create_directories(dir);
  expectLoadError(dir, "this is a directory");
}

TEST(MeshBadInput, UnknownExtension) {
  expectLoadError(writeTemp("mesh.xyz", kTetraOff), "unknown extension 'xyz'");
  expectLoadError(writeTemp("mesh_without_extension", kTetraOff), "unknown extension ''");
}

TEST(MeshBadInput, EmptyFileAndEmptyMesh) {
  expectLoadError(writeTemp("empty.off", ""), "the file is empty");
  expectLoadError(writeTemp("novertices.off", "OFF\n0 0 0\n"), "no vertices");
  expectLoadError(writeTemp("nofaces.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n"),
                  "no valid triangle is left");
  expectLoadError(writeTemp("nofaces.obj", "v 0 0 0\nv 1 0 0\n"), "no valid triangle is left");
  expectLoadError(writeTemp("empty_solid.stl", "solid x\nendsolid x\n"), "no vertices");
}

TEST(MeshBadInput, NonFiniteCoordinatesAreDroppedAndCounted) {
  // Vertex 4 is NaN, vertex 5 infinite; the two triangles using them are dropped.
  const std::string off =
      "OFF\n6 6 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\nnan 0 0\n0 1e999 0\n"
      "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n3 0 1 4\n3 1 2 5\n";
  TriangleMesh mesh;
  MeshLoadReport report;
  std::string error;
  ASSERT_TRUE(loadMesh(writeTemp("nonfinite.off", off), mesh, {}, &report, &error)) << error;
  EXPECT_EQ(report.clean.nonfinite_vertices, 2u);
  EXPECT_EQ(report.clean.nonfinite_triangles, 2u);
  EXPECT_EQ(mesh.numVertices(), 4u);
  EXPECT_EQ(mesh.numTriangles(), 4u);
  ASSERT_FALSE(report.warnings.empty());
  EXPECT_NE(report.warnings[0].find("non-finite vertices dropped"), std::string::npos);
}

TEST(MeshBadInput, DegenerateTrianglesAreDroppedAndCounted) {
  // A repeated index, a collinear triangle (vertex 4 on edge 0-1) and a 2-corner face.
  const std::string off =
      "OFF\n5 7 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0.5 0 0\n"
      "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n3 0 0 2\n3 0 4 1\n2 0 1\n";
  TriangleMesh mesh;
  MeshLoadReport report;
  ASSERT_TRUE(loadMesh(writeTemp("degenerate.off", off), mesh, {}, &report));
  EXPECT_EQ(report.clean.degenerate_triangles, 3u);
  EXPECT_EQ(report.short_faces_dropped, 1u);
  EXPECT_EQ(mesh.numTriangles(), 4u);
  EXPECT_EQ(report.clean.isolated_vertices, 1u);
}

TEST(MeshBadInput, OutOfRangeIndicesRefuseTheFileUnlessAskedToDrop) {
  const std::string off = std::string(kTetraOff).replace(0, 9, "OFF\n4 5 0") + "3 0 1 99\n";
  const std::string path = writeTemp("outofrange.off", off);
  expectLoadError(path, "refers to vertex 99 but the file has only 4 vertices");
  expectLoadError(writeTemp("outofrange.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n"),
                  "refers to vertex 6");
  expectLoadError(writeTemp("negative.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -5\n"),
                  "refers to vertex -2");
  MeshLoadOptions drop;
  drop.drop_out_of_range_faces = true;
  TriangleMesh mesh;
  MeshLoadReport report;
  ASSERT_TRUE(loadMesh(path, mesh, drop, &report));
  EXPECT_EQ(report.clean.out_of_range_triangles, 1u);
  EXPECT_EQ(mesh.numTriangles(), 4u);
}

TEST(MeshBadInput, NonManifoldEdgesAreKeptAndReported) {
  // Three triangles on edge 0-1.
  const std::string off =
      "OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n";
  TriangleMesh mesh;
  MeshLoadReport report;
  ASSERT_TRUE(loadMesh(writeTemp("nonmanifold.off", off), mesh, {}, &report));
  EXPECT_EQ(mesh.numTriangles(), 3u);
  EXPECT_EQ(report.clean.non_manifold_edges, 1u);
  EXPECT_EQ(mesh.numNonManifoldEdges(), 1u);
  EXPECT_NE(report.clean.summary().find("non-manifold edges (kept)"), std::string::npos);
}

TEST(MeshBadInput, TruncatedTextFiles) {
  const std::string off(kTetraOff);
  expectLoadError(writeTemp("cut_vertices.off", off.substr(0, 16)),
                  "the file ends after 1 of 4 vertices (truncated?)");
  expectLoadError(writeTemp("cut_midline.off", off.substr(0, 20)),
                  "vertex 1 is not 'x y z' (the file ends here: truncated?)");
  expectLoadError(writeTemp("cut_faces.off", off.substr(0, off.size() - 8)), "faces (truncated?)");
  expectLoadError(writeTemp("cut.stl", "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"),
                  "before 'endsolid'");
  expectLoadError(writeTemp("cut.vtk",
                            "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\n"
                            "POINTS 3 float\n0 0 0 1 0 0 0 1 0\nPOLYGONS 1 4\n3 0 1\n"),
                  "ends inside cells");
  expectLoadError(writeTemp("cut.ply",
                            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                            "property float y\nproperty float z\nelement face 1\n"
                            "property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n"),
                  "the data ends inside vertex 2 of 3");
}

TEST(MeshBadInput, TruncatedBinaryFiles) {
  std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n";
  ply.append(36, '\0');  // three vertices, then the face is missing
  expectLoadError(writeTemp("cut_binary.ply", ply),
                  "element 'face' announces 1 records but only 0 bytes remain (truncated?)");
  std::string stl(80, ' ');
  const std::uint32_t count = 2;
  stl.append(reinterpret_cast<const char*>(&count), 4);
  stl.append(70, '\0');  // 1.4 of 2 facets
  expectLoadError(writeTemp("cut_binary.stl", stl), "truncated or not STL");
}

TEST(MeshBadInput, TruncatedRealFiles) {
  PCL_SPINREC_REQUIRE_DATA("pcl/tum_rabbit.vtk");
  const std::string vtk = test::readAll(test::dataPath("pcl/tum_rabbit.vtk"));
  expectLoadError(writeTemp("rabbit_cut.vtk", vtk.substr(0, 300000)), "(truncated?)");
  PCL_SPINREC_REQUIRE_DATA("npm_stl_models_gearwheel/gearwheel.bin.stl");
  const std::string stl =
      test::readAll(test::dataPath("npm_stl_models_gearwheel/gearwheel.bin.stl"));
  expectLoadError(writeTemp("gear_cut.stl", stl.substr(0, stl.size() / 2)), "truncated or not STL");
  PCL_SPINREC_REQUIRE_DATA("uwa_parasaurolophus_model/parasaurolophus_6700.ply");
  const std::string ply =
      test::readAll(test::dataPath("uwa_parasaurolophus_model/parasaurolophus_6700.ply"));
  expectLoadError(writeTemp("uwa_cut.ply", ply.substr(0, ply.size() / 2)), "(truncated?)");
  PCL_SPINREC_REQUIRE_DATA("pcl/milk_cartoon_all_small_clorox.pcd");
  const std::string pcd = test::readAll(test::dataPath("pcl/milk_cartoon_all_small_clorox.pcd"));
  expectLoadError(writeTemp("milk_cut.pcd", pcd.substr(0, 200000)), "the compressed PCD body has");
}

TEST(MeshBadInput, BinaryGarbageWithAMeshExtension) {
  std::mt19937 rng(7);
  std::string garbage(4096, '\0');
  for (char& c : garbage) c = static_cast<char>(rng() & 0xff);
  for (const char* ext : {"ply", "obj", "stl", "off", "vtk", "pcd"}) {
    const std::string path = writeTemp(std::string("garbage.") + ext, garbage);
    TriangleMesh mesh;
    std::string error;
    EXPECT_FALSE(loadMesh(path, mesh, {}, nullptr, &error)) << ext;
    EXPECT_NE(error.find(path), std::string::npos) << error;
    pcl::PointCloud<pcl::PointNormal> cloud;
    EXPECT_FALSE(loadPointCloud(path, cloud, nullptr, &error)) << ext;
  }
  expectLoadError(writeTemp("garbage.ply", garbage), "not a PLY file");
  expectLoadError(writeTemp("garbage.obj", garbage), "binary data");
  expectLoadError(writeTemp("garbage.off", garbage), "binary data");
  expectLoadError(writeTemp("garbage.vtk", garbage), "not a legacy VTK file");
  expectLoadError(writeTemp("garbage.stl", garbage), "not a valid STL file");
  expectLoadError(writeTemp("solid_garbage.stl", "solid " + garbage), "binary data");
  expectLoadError(writeTemp("garbage.pcd", garbage), "PCD header");
}

TEST(MeshBadInput, HeadersThatPromiseMoreThanTheFileHolds) {
  expectLoadError(writeTemp("huge.ply",
                            "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\n"
                            "property float x\nproperty float y\nproperty float z\nend_header\n"),
                  "announces 4000000000 records");
  expectLoadError(writeTemp("huge.off", "OFF\n900000000 900000000 0\n0 0 0\n"),
                  "more than the file can hold");
  expectLoadError(writeTemp("huge.vtk",
                            "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\n"
                            "POINTS 99999999999 float\n0 0 0\n"),
                  "more than the file can hold");
}

TEST(MeshBadInput, PointCloudsAreNotMeshes) {
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n0 0 0\n1 0 0\n";
  expectLoadError(writeTemp("cloud.ply", ply), "it is a point cloud, not a mesh");
  PCL_SPINREC_REQUIRE_DATA("pcl/bun0.pcd");
  expectLoadError(test::dataPath("pcl/bun0.pcd"), "loadPointCloud()");
}

TEST(MeshBadInput, BadOptions) {
  MeshLoadOptions options;
  options.organized_max_edge_factor = 0.5f;
  expectLoadError(writeTemp("tetra.off", kTetraOff), "organized_max_edge_factor", options);
  MeshLoadOptions toward;
  toward.orientation = MeshLoadOptions::NormalOrientation::kTowardViewpoint;
  expectLoadError(writeTemp("tetra.off", kTetraOff), "none is known", toward);
}

TEST(CloudBadInput, MissingAndUnsupported) {
  pcl::PointCloud<pcl::PointNormal> cloud;
  std::string error;
  EXPECT_FALSE(loadPointCloud(::testing::TempDir() + "/missing.pcd", cloud, nullptr, &error));
  EXPECT_NE(error.find("does not exist"), std::string::npos) << error;
  EXPECT_FALSE(loadPointCloud(writeTemp("tetra2.off", kTetraOff), cloud, nullptr, &error));
  EXPECT_NE(error.find("loadMesh()"), std::string::npos) << error;
  EXPECT_FALSE(loadPointCloud(writeTemp("bad_header.pcd",
                                        "VERSION 0.7\nFIELDS x y z\nSIZE 4 4\nTYPE F F F\n"
                                        "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n0 0 0\n"),
                              cloud, nullptr, &error));
  EXPECT_NE(error.find("differ in length"), std::string::npos) << error;
}

// Fuzz regression (test/fuzz/regressions/fuzz_cloud_load/ply_two_vertex_elements): a PLY with a
// second 'vertex' element (the first with normals, the second without) left fewer normals than
// vertices, and loadPointCloud() read past the end of the normals (heap overflow under ASan).
TEST(MeshBadInput, PlyWithTwoVertexElementsIsRefused) {
  const std::string path = writeTemp(
      "two_vertex_elements.ply",
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
      "element vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
      "0 0 0 0 0 1\n1 0 0\n0 1 0\n");
  pcl::PointCloud<pcl::PointNormal> cloud;
  std::string error;
  EXPECT_FALSE(loadPointCloud(path, cloud, nullptr, &error));
  EXPECT_NE(error.find("more than one 'vertex' element"), std::string::npos) << error;
  expectLoadError(path, "more than one 'vertex' element");
}

// Fuzz regression (test/fuzz/regressions/fuzz_mesh_load/pcd_body_starts_with_keyword): PCL's
// PCD reader parsed a binary body beginning with a header keyword as more header and asked for a
// 100 TB string (an abort). Refused by our header check before PCL reads the file.
TEST(MeshBadInput, PcdBodyStartingWithAHeaderKeywordIsRefused) {
  std::string pcd =
      "# .PCD v0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 4\nHEIGHT 3\n"
      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 12\nDATA binary\nCOLUMNS";
  pcd.append(12 * 12, '\xff');
  const std::string path = writeTemp("body_keyword.pcd", pcd);
  pcl::PointCloud<pcl::PointNormal> cloud;
  std::string error;
  EXPECT_FALSE(loadPointCloud(path, cloud, nullptr, &error));
  EXPECT_NE(error.find("starts like a header line"), std::string::npos) << error;
  expectLoadError(path, "starts like a header line");
}

// Fuzz regression (test/fuzz/regressions/fuzz_cloud_load/pcd_repeated_fields): a header with
// FIELDS (of different lengths) on two lines got past our check, and PCL's reader, which lets the
// later line override, threw std::length_error out of loadPointCloud (terminate). Each keyword
// may appear once; an exception from PCL's reader becomes an error message.
TEST(MeshBadInput, PcdHeaderRepeatingAKeywordIsRefused) {
  std::string pcd =
      "# .PCD v0.7\nFIELDS x y z normal_x\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
      "COUNT 1 1 1\nWIDTH 4\nHEIGHT 3\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 12\nDATA binary\n";
  pcd.append(12 * 12, '\0');
  const std::string path = writeTemp("repeated_fields.pcd", pcd);
  pcl::PointCloud<pcl::PointNormal> cloud;
  std::string error;
  EXPECT_FALSE(loadPointCloud(path, cloud, nullptr, &error));
  EXPECT_NE(error.find("repeats 'FIELDS'"), std::string::npos) << error;
  expectLoadError(path, "repeats 'FIELDS'");
}

// Fuzz regression (test/fuzz/regressions/fuzz_cloud_load/pcd_blank_first_line): PCL's reader
// stops parsing the header at a line of only blanks; as the first line it then crashed (SEGV in
// PCDReader::read), elsewhere it loaded 0 points without a word. Such a header is refused.
TEST(MeshBadInput, PcdHeaderLineOfOnlyBlanksIsRefused) {
  const std::string rest =
      "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 4\nHEIGHT 3\n"
      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 12\nDATA binary\n" +
      std::string(12 * 12, '\0');
  // A lone CR as the first line (pcd_lone_cr_first_line) is a blank line to PCL's reader too.
  for (const std::string& pcd : {"  \n" + rest, "\t\n" + rest, "# .PCD v0.7\n \t \n" + rest,
                                 "\r\n" + rest, "# .PCD v0.7\r\n\r\n" + rest}) {
    const std::string path = writeTemp("blank_line.pcd", pcd);
    pcl::PointCloud<pcl::PointNormal> cloud;
    std::string error;
    EXPECT_FALSE(loadPointCloud(path, cloud, nullptr, &error));
    EXPECT_NE(error.find("holds only blanks"), std::string::npos) << error;
    expectLoadError(path, "holds only blanks");
  }
  // An empty line stays fine (PCL's reader skips it).
  pcl::PointCloud<pcl::PointNormal> cloud;
  std::string error;
  const std::string path = writeTemp("empty_line.pcd", "\n" + rest);
  EXPECT_TRUE(loadPointCloud(path, cloud, nullptr, &error)) << error;
  EXPECT_EQ(cloud.size(), 12u);
}

// Fuzz regression (test/fuzz/regressions/fuzz_cloud_load/tiny_normal): a normal with components
// near 1e-22 was normalised in float, where their squares are denormal, and came out percents
// away from unit length. Normalised in double now.
TEST(MeshBadInput, TinyPlyNormalsAreNormalisedToUnitLength) {
  const std::string path =
      writeTemp("tiny_normal.ply",
                "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
                "end_header\n0 0 0 3e-22 4e-22 0\n");
  pcl::PointCloud<pcl::PointNormal> cloud;
  std::string error;
  ASSERT_TRUE(loadPointCloud(path, cloud, nullptr, &error)) << error;
  ASSERT_EQ(cloud.size(), 1u);
  EXPECT_NEAR(cloud[0].getNormalVector3fMap().norm(), 1.f, 1e-6f);
  EXPECT_NEAR(cloud[0].normal_x, 0.6f, 1e-6f);
}

// Fuzz findings (fuzz_cloud_load, fuzz_mesh_load; artifacts not committed): COUNT 5.6e18 made
// the header check's SIZE x COUNT overflow (undefined behaviour), and an ASCII header announcing
// billions of points made PCL's reader allocate the whole cloud (48 GB) before reading the body.
TEST(MeshBadInput, PcdHeaderWithHugeCountsOrPointsIsRefused) {
  struct Case {
    const char* name;
    std::string header;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"huge_count.pcd",
       "FIELDS x\nSIZE 4\nTYPE F\nCOUNT 5600000000000000000\nWIDTH 1\nHEIGHT 1\nPOINTS 1\n"
       "DATA binary\n",
       "bad COUNT value"},
      {"huge_width.pcd",
       "FIELDS x\nSIZE 4\nTYPE F\nWIDTH 4611686018427387904\nHEIGHT 4\nPOINTS 0\n"
       "DATA ascii\n",
       "WIDTH needs one integer from 0 to 2^40"},
      {"overflowing_product.pcd",
       "FIELDS x\nSIZE 4\nTYPE F\nWIDTH 1099511627776\nHEIGHT 1099511627776\nPOINTS 0\n"
       "DATA ascii\n",
       "but POINTS = 0"},
      {"ascii_too_short.pcd",
       "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 4000000000\nHEIGHT 1\n"
       "POINTS 4000000000\nDATA ascii\n0 0 0\n",
       "too few for 4000000000 points"},
  };
  for (const Case& c : cases) {
    const std::string path = writeTemp(c.name, c.header);
    pcl::PointCloud<pcl::PointNormal> cloud;
    std::string error;
    EXPECT_FALSE(loadPointCloud(path, cloud, nullptr, &error)) << c.name;
    EXPECT_NE(error.find(c.message), std::string::npos) << c.name << ": " << error;
    expectLoadError(path, c.message);
  }
}

}  // namespace
}  // namespace pcl_spinrec
