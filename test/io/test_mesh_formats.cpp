// loadMesh()/loadPointCloud() on every format: the cube written in each, and real data from
// ../shared/data (CGAL OFF parts, gear STL binary vs ASCII, tum_rabbit.vtk, the UWA PLY, the
// organized milk scene). PCL's own readers serve as references where they work.
#include <gtest/gtest.h>
#include <pcl/io/ply_io.h>
#include <pcl/io/vtk_lib_io.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>

#include "io_test_util.h"
#include "pcl_spinrec/mesh/mesh_io.h"
#include "support/test_data.h"

namespace pcl_spinrec {
namespace {

using test::cubeTriangles;
using test::cubeVertices;
using test::writeTemp;

std::string cubeOff(bool inward = false) {
  std::ostringstream s;
  s << "OFF\n# a comment\n\n8 12 0\n";
  for (const auto& p : cubeVertices()) s << p.x() << ' ' << p.y() << ' ' << p.z() << "\n";
  for (const auto& t : cubeTriangles())
    s << "3 " << t[0] << ' ' << (inward ? t[2] : t[1]) << ' ' << (inward ? t[1] : t[2])
      << " 255 0 0\n";  // with a face colour
  return s.str();
}

// OBJ with quads (fan-triangulated on loading), "v//vn" corners and a negative index.
std::string cubeObjQuads() {
  std::ostringstream s;
  s << "# cube\no cube\n";
  for (const auto& p : cubeVertices()) s << "v " << p.x() << ' ' << p.y() << ' ' << p.z() << "\n";
  s << "vn 0 0 1\n";
  s << "f 1//1 3//1 4//1 2//1\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 -3\n";
  return s.str();
}

std::string cubeStlAscii() {
  std::ostringstream s;
  s << "solid cube\n";
  const auto v = cubeVertices();
  for (const auto& t : cubeTriangles()) {
    s << " facet normal 0 0 0\n  outer loop\n";
    for (int k = 0; k < 3; ++k)
      s << "   vertex " << v[t[k]].x() << ' ' << v[t[k]].y() << ' ' << v[t[k]].z() << "\n";
    s << "  endloop\n endfacet\n";
  }
  s << "endsolid cube\n";
  return s.str();
}

std::string cubeStlBinary() {
  std::string bytes(80, ' ');
  bytes.replace(0, 10, "solid cube");  // a binary header that starts like ASCII
  const auto v = cubeVertices();
  const auto tris = cubeTriangles();
  const auto count = static_cast<std::uint32_t>(tris.size());
  bytes.append(reinterpret_cast<const char*>(&count), 4);
  for (const auto& t : tris) {
    float facet[12] = {0, 0, 0};
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) facet[3 + 3 * k + d] = v[t[k]][d];
    bytes.append(reinterpret_cast<const char*>(facet), sizeof facet);
    bytes.append(2, '\0');
  }
  return bytes;
}

template <typename T>
void appendValue(std::string& bytes, T value, bool big_endian) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  if (big_endian) std::reverse(raw, raw + sizeof(T));
  bytes.append(raw, sizeof(T));
}

// PLY in the three encodings, with an extra vertex property and an extra element to skip.
std::string cubePly(const std::string& format) {
  std::ostringstream h;
  h << "ply\nformat " << format << " 1.0\ncomment test\nelement vertex 8\n"
    << "property float x\nproperty float y\nproperty float z\nproperty uchar red\n"
    << "element face 12\nproperty list uchar int vertex_indices\n"
    << "element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n";
  std::string bytes = h.str();
  const bool big = format == "binary_big_endian";
  const auto v = cubeVertices();
  if (format == "ascii") {
    std::ostringstream s;
    for (const auto& p : v) s << p.x() << ' ' << p.y() << ' ' << p.z() << " 7\n";
    for (const auto& t : cubeTriangles()) s << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << "\n";
    s << "0 1\n";
    return bytes + s.str();
  }
  for (const auto& p : v) {
    for (int d = 0; d < 3; ++d) appendValue(bytes, p[d], big);
    appendValue<std::uint8_t>(bytes, 7, big);
  }
  for (const auto& t : cubeTriangles()) {
    appendValue<std::uint8_t>(bytes, 3, big);
    for (int k = 0; k < 3; ++k) appendValue<std::int32_t>(bytes, t[k], big);
  }
  appendValue<std::int32_t>(bytes, 0, big);
  appendValue<std::int32_t>(bytes, 1, big);
  return bytes;
}

std::string cubeVtk(bool vtk51) {
  std::ostringstream s;
  s << "# vtk DataFile Version " << (vtk51 ? "5.1" : "3.0") << "\ncube\nASCII\nDATASET POLYDATA\n"
    << "POINTS 8 float\n";
  for (const auto& p : cubeVertices()) s << p.x() << ' ' << p.y() << ' ' << p.z() << "\n";
  const auto tris = cubeTriangles();
  if (vtk51) {
    s << "POLYGONS 13 36\nOFFSETS vtktypeint64\n";
    for (int i = 0; i <= 12; ++i) s << 3 * i << ' ';
    s << "\nCONNECTIVITY vtktypeint64\n";
    for (const auto& t : tris) s << t[0] << ' ' << t[1] << ' ' << t[2] << "\n";
  } else {
    s << "LINES 1 3\n2 0 1\nPOLYGONS 12 48\n";
    for (const auto& t : tris) s << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << "\n";
  }
  return s.str();
}

struct CubeFile {
  const char* name;
  std::string (*make)();
  const char* variant;
};

class CubeInEveryFormat : public ::testing::TestWithParam<CubeFile> {};

TEST_P(CubeInEveryFormat, LoadsAsClosedOutwardCube) {
  const CubeFile& file = GetParam();
  const std::string path = writeTemp(file.name, file.make());
  TriangleMesh mesh;
  MeshLoadReport report;
  std::string error;
  ASSERT_TRUE(loadMesh(path, mesh, {}, &report, &error)) << error;
  EXPECT_EQ(report.variant, file.variant);
  EXPECT_EQ(mesh.numVertices(), 8u);
  EXPECT_EQ(mesh.numTriangles(), 12u);
  EXPECT_EQ(mesh.numComponents(), 1);
  EXPECT_TRUE(mesh.isComponentClosed(0));
  EXPECT_NEAR(mesh.totalArea(), 6.0, 1e-5);
  EXPECT_NEAR(test::signedVolume(mesh), 1.0, 1e-5);
  ASSERT_TRUE(mesh.hasNormals());
  EXPECT_EQ(test::fractionPointingOut(mesh), 1.0);
  for (const auto& n : mesh.normals()) EXPECT_NEAR(n.norm(), 1.f, 1e-5f);
}

INSTANTIATE_TEST_SUITE_P(
    Formats, CubeInEveryFormat,
    ::testing::Values(CubeFile{"cube.off", [] { return cubeOff(); }, "OFF"},
                      CubeFile{"cube_inward.off", [] { return cubeOff(true); }, "OFF"},
                      CubeFile{"cube.obj", cubeObjQuads, "ascii"},
                      CubeFile{"cube_ascii.stl", cubeStlAscii, "ascii"},
                      CubeFile{"cube_binary.stl", cubeStlBinary, "binary"},
                      CubeFile{"cube_ascii.ply", [] { return cubePly("ascii"); }, "ascii"},
                      CubeFile{"cube_le.ply", [] { return cubePly("binary_little_endian"); },
                               "binary_little_endian"},
                      CubeFile{"cube_be.ply", [] { return cubePly("binary_big_endian"); },
                               "binary_big_endian"},
                      CubeFile{"cube_legacy.vtk", [] { return cubeVtk(false); }, "ascii"},
                      CubeFile{"cube_51.vtk", [] { return cubeVtk(true); }, "ascii"}),
    [](const ::testing::TestParamInfo<CubeFile>& param) {
      std::string name = param.param.name;
      std::replace(name.begin(), name.end(), '.', '_');
      return name;
    });

TEST(MeshFormats, QuadsAreFanTriangulatedAndCounted) {
  TriangleMesh mesh;
  MeshLoadReport report;
  ASSERT_TRUE(loadMesh(writeTemp("quads.obj", cubeObjQuads()), mesh, {}, &report));
  EXPECT_EQ(report.polygons_triangulated, 6u);
}

TEST(MeshFormats, InwardCubeIsTurnedOutward) {
  TriangleMesh mesh;
  MeshLoadReport report;
  ASSERT_TRUE(loadMesh(writeTemp("inward.off", cubeOff(true)), mesh, {}, &report));
  EXPECT_EQ(report.components_flipped, 1u);
  MeshLoadOptions keep;
  keep.orientation = MeshLoadOptions::NormalOrientation::kKeepFile;
  ASSERT_TRUE(loadMesh(writeTemp("inward.off", cubeOff(true)), mesh, keep, &report));
  EXPECT_NEAR(test::signedVolume(mesh), -1.0, 1e-5);  // kKeepFile leaves the winding alone
}

TEST(MeshFormats, StlWithoutMergingFallsApart) {
  MeshLoadOptions options;
  options.merge_coincident_vertices = false;
  TriangleMesh mesh;
  ASSERT_TRUE(loadMesh(writeTemp("nomerge.stl", cubeStlBinary()), mesh, options));
  EXPECT_EQ(mesh.numVertices(), 36u);
  EXPECT_EQ(mesh.numComponents(), 12);
}

TEST(MeshNormals, VertexNormalsAreAreaWeighted) {
  // A fold: a big triangle in z = 0 (area 8, normal +z) and a small one in x = 0 (area 2,
  // normal -x) share the edge v0-v2. Both meet v0 at 90 degrees, so an unweighted or
  // angle-weighted average would give (-1, 0, 1) / sqrt(2) there; area weighting gives
  // (-4, 0, 16) normalised.
  const std::string off = "OFF\n4 2 0\n0 0 0\n4 0 0\n0 4 0\n0 0 -1\n3 0 1 2\n3 0 2 3\n";
  TriangleMesh mesh;
  std::string error;
  ASSERT_TRUE(loadMesh(writeTemp("fold.off", off), mesh, {}, nullptr, &error)) << error;
  ASSERT_TRUE(mesh.hasNormals());
  EXPECT_TRUE(mesh.normals()[0].isApprox(Eigen::Vector3f(-4.f, 0.f, 16.f).normalized(), 1e-6f))
      << mesh.normals()[0].transpose();
  EXPECT_TRUE(mesh.normals()[1].isApprox(Eigen::Vector3f::UnitZ(), 1e-6f));
  EXPECT_TRUE(mesh.normals()[3].isApprox(-Eigen::Vector3f::UnitX(), 1e-6f));
}

// A 4 x 3 organized ASCII PCD of the plane z = 1 with one missing (NaN) point.
std::string planeGridPcd(const char* viewpoint) {
  std::ostringstream s;
  s << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
    << "WIDTH 4\nHEIGHT 3\nVIEWPOINT " << viewpoint << "\nPOINTS 12\nDATA ascii\n";
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) {
      if (r == 1 && c == 3)
        s << "nan nan nan\n";
      else
        s << 0.1 * c << ' ' << 0.1 * r << " 1\n";
    }
  return s.str();
}

TEST(MeshNormals, ScanNormalsFaceThePcdViewpointOrTheCallersViewpoint) {
  const std::string path = writeTemp("plane_grid.pcd", planeGridPcd("0.1 0.1 5 1 0 0 0"));
  TriangleMesh mesh;
  MeshLoadReport report;
  std::string error;
  ASSERT_TRUE(loadMesh(path, mesh, {}, &report, &error)) << error;
  EXPECT_TRUE(report.organized);
  EXPECT_EQ(mesh.numVertices(), 11u);                 // the NaN point is not a vertex
  EXPECT_EQ(mesh.numTriangles(), 2u * 3u * 2u - 2u);  // the two cells at the hole keep one each
  ASSERT_TRUE(report.viewpoint.has_value());
  EXPECT_EQ(*report.viewpoint, Eigen::Vector3f(0.1f, 0.1f, 5.f));
  for (const auto& n : mesh.normals()) EXPECT_TRUE(n.isApprox(Eigen::Vector3f::UnitZ(), 1e-5f));

  MeshLoadOptions below;  // the caller's viewpoint wins over the file's
  below.viewpoint = Eigen::Vector3f(0.f, 0.f, -3.f);
  ASSERT_TRUE(loadMesh(path, mesh, below, &report, &error)) << error;
  EXPECT_EQ(*report.viewpoint, *below.viewpoint);
  for (const auto& n : mesh.normals()) EXPECT_TRUE(n.isApprox(-Eigen::Vector3f::UnitZ(), 1e-5f));

  pcl::PointCloud<pcl::PointNormal> cloud;  // the cloud keeps the VIEWPOINT as sensor origin
  ASSERT_TRUE(loadPointCloud(path, cloud, nullptr, &error)) << error;
  EXPECT_EQ(cloud.sensor_origin_.head<3>(), Eigen::Vector3f(0.1f, 0.1f, 5.f));
  EXPECT_EQ(cloud.height, 3u);
}

TEST(MeshNormals, OpenMeshFacesTheCallersViewpointWhenAsked) {
  // A square in z = 0 wound to face -z; the viewpoint is above it.
  const std::string off = "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 2 1\n3 0 3 2\n";
  const std::string path = writeTemp("square.off", off);
  TriangleMesh mesh;
  std::string error;
  ASSERT_TRUE(loadMesh(path, mesh, {}, nullptr, &error)) << error;  // no viewpoint: file winding
  for (const auto& n : mesh.normals()) EXPECT_TRUE(n.isApprox(-Eigen::Vector3f::UnitZ(), 1e-6f));
  MeshLoadOptions toward;
  toward.orientation = MeshLoadOptions::NormalOrientation::kTowardViewpoint;
  toward.viewpoint = Eigen::Vector3f(0.5f, 0.5f, 2.f);
  MeshLoadReport report;
  ASSERT_TRUE(loadMesh(path, mesh, toward, &report, &error)) << error;
  EXPECT_EQ(report.components_flipped, 1u);
  for (const auto& n : mesh.normals()) EXPECT_TRUE(n.isApprox(Eigen::Vector3f::UnitZ(), 1e-6f));
  EXPECT_GT(mesh.faceNormal(0).z(), 0.f);  // the triangles were flipped too, not only normals
}

// ---- real data ---------------------------------------------------------------------------

struct CgalPart {
  const char* file;
  std::size_t vertices, faces;  // from cgal_meshes/README.md
  bool closed;
};

class CgalOffParts : public ::testing::TestWithParam<CgalPart> {};

// Median of the unique edge lengths, computed independently of TriangleMesh.
float medianEdgeLength(const TriangleMesh& mesh) {
  std::vector<std::pair<int, int>> edges;
  for (const auto& t : mesh.triangles())
    for (int k = 0; k < 3; ++k)
      edges.emplace_back(std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3]));
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  std::vector<float> lengths;
  for (const auto& [a, b] : edges)
    lengths.push_back((mesh.vertices()[a] - mesh.vertices()[b]).norm());
  std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
  return lengths[lengths.size() / 2];
}

TEST_P(CgalOffParts, CountsComponentsResolutionAndOutwardNormals) {
  const std::string rel = std::string("cgal_meshes/meshes/") + GetParam().file;
  PCL_SPINREC_REQUIRE_DATA(rel);
  TriangleMesh mesh;
  MeshLoadReport report;
  std::string error;
  ASSERT_TRUE(loadMesh(test::dataPath(rel), mesh, {}, &report, &error)) << error;
  EXPECT_EQ(report.format, "off");
  EXPECT_EQ(mesh.numVertices(), GetParam().vertices);
  EXPECT_EQ(mesh.numTriangles(), GetParam().faces);
  EXPECT_EQ(report.clean.summary(), "clean");
  EXPECT_EQ(mesh.numComponents(), 1);
  EXPECT_EQ(mesh.isComponentClosed(0), GetParam().closed);
  EXPECT_FLOAT_EQ(mesh.resolution(), medianEdgeLength(mesh));
  if (GetParam().closed) {
    EXPECT_GT(test::signedVolume(mesh), 0.0);
    // Outward: a small step along each sampled normal leaves the solid, one against it enters.
    EXPECT_GT(test::fractionNormalsOutOfSolid(mesh, 1 + mesh.numVertices() / 150), 0.95);
  }
}

INSTANTIATE_TEST_SUITE_P(Parts, CgalOffParts,
                         ::testing::Values(CgalPart{"fandisk.off", 6475, 12946, true},
                                           CgalPart{"couplingdown.off", 1841, 3714, true},
                                           CgalPart{"anchor_dense.off", 3793, 7598, true},
                                           CgalPart{"pinion.off", 650, 1300, true},
                                           CgalPart{"joint.off", 221, 446, true},
                                           CgalPart{"spool.off", 649, 1294, true},
                                           CgalPart{"blade.off", 8231, 16222, false}),
                         [](const ::testing::TestParamInfo<CgalPart>& param) {
                           std::string name = param.param.file;
                           name = name.substr(0, name.find('.'));
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

TEST(MeshFormatsData, GearBinaryAndAsciiStlGiveTheSameConnectedMesh) {
  PCL_SPINREC_REQUIRE_DATA("npm_stl_models_gearwheel/gearwheel.bin.stl");
  TriangleMesh bin, ascii;
  MeshLoadReport bin_report, ascii_report;
  std::string error;
  ASSERT_TRUE(loadMesh(test::dataPath("npm_stl_models_gearwheel/gearwheel.bin.stl"), bin, {},
                       &bin_report, &error))
      << error;
  ASSERT_TRUE(loadMesh(test::dataPath("npm_stl_models_gearwheel/gearwheel.ascii.stl"), ascii, {},
                       &ascii_report, &error))
      << error;
  EXPECT_EQ(bin_report.variant, "binary");
  EXPECT_EQ(ascii_report.variant, "ascii");
  for (const TriangleMesh* m : {&bin, &ascii}) {
    EXPECT_EQ(m->numTriangles(), 2444u);  // README: 2444 triangles, 1222 unique vertices
    EXPECT_EQ(m->numVertices(), 1222u);
    EXPECT_EQ(m->numComponents(), 1);
    EXPECT_TRUE(m->isComponentClosed(0));
    EXPECT_GT(test::signedVolume(*m), 0.0);
  }
  EXPECT_EQ(bin_report.clean.merged_vertices, 3 * 2444u - 1222u);
  EXPECT_NEAR(bin.totalArea(), ascii.totalArea(), 1e-4 * bin.totalArea());
  // Same vertices (ASCII rounds the coordinates when printing them).
  std::vector<std::array<float, 3>> a, b;
  for (const auto& p : bin.vertices()) a.push_back({p.x(), p.y(), p.z()});
  for (const auto& p : ascii.vertices()) b.push_back({p.x(), p.y(), p.z()});
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  float worst = 0.f;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (int d = 0; d < 3; ++d) worst = std::max(worst, std::abs(a[i][d] - b[i][d]));
  EXPECT_LT(worst, 1e-4f);
}

TEST(MeshFormatsData, TumRabbitVtkCountsAndComponents) {
  PCL_SPINREC_REQUIRE_DATA("pcl/tum_rabbit.vtk");
  const std::string path = test::dataPath("pcl/tum_rabbit.vtk");
  MeshLoadOptions raw_options;
  raw_options.merge_coincident_vertices = false;
  raw_options.orientation = MeshLoadOptions::NormalOrientation::kKeepFile;
  TriangleMesh mesh;
  MeshLoadReport report;
  std::string error;
  ASSERT_TRUE(loadMesh(path, mesh, raw_options, &report, &error)) << error;
  EXPECT_EQ(report.format, "vtk");
  EXPECT_EQ(mesh.numVertices(), 10429u);  // README: 10429 vertices, 20715 polygons
  EXPECT_EQ(mesh.numTriangles(), 20715u);
  EXPECT_TRUE(report.file_normals);

  TriangleMesh oriented;  // default options: one open component, normals follow the file's
  ASSERT_TRUE(loadMesh(path, oriented, {}, &report, &error)) << error;
  EXPECT_EQ(oriented.numComponents(), 1);
  EXPECT_FALSE(oriented.isComponentClosed(0));
  EXPECT_FLOAT_EQ(oriented.resolution(), medianEdgeLength(oriented));
}

TEST(MeshFormatsData, TumRabbitVtkMatchesPclsVtkReader) {
#if defined(__SANITIZE_ADDRESS__)
  // Under ASan, Eigen turns off EIGEN_MALLOC_ALREADY_ALIGNED, and the offset-aligned
  // Eigen::internal::aligned_malloc instantiated in our instrumented code is interposed into
  // Debian's uninstrumented libpcl_surface, whose inlined aligned_free then free()s a pointer it
  // did not get from malloc inside pcl::io::vtk2mesh. Not our reader: the Release run compares.
  GTEST_SKIP() << "pcl::io::loadPolygonFileVTK mixes Eigen allocators under ASan";
#endif
  PCL_SPINREC_REQUIRE_DATA("pcl/tum_rabbit.vtk");
  const std::string path = test::dataPath("pcl/tum_rabbit.vtk");
  MeshLoadOptions raw_options;
  raw_options.merge_coincident_vertices = false;
  raw_options.orientation = MeshLoadOptions::NormalOrientation::kKeepFile;
  TriangleMesh mesh;
  std::string error;
  ASSERT_TRUE(loadMesh(path, mesh, raw_options, nullptr, &error)) << error;
  pcl::PolygonMesh reference;  // PCL/VTK reads a valid file fine
  ASSERT_GT(pcl::io::loadPolygonFileVTK(path, reference), 0);
  pcl::PointCloud<pcl::PointXYZ> points;
  pcl::fromPCLPointCloud2(reference.cloud, points);
  ASSERT_EQ(points.size(), mesh.numVertices());
  ASSERT_EQ(reference.polygons.size(), mesh.numTriangles());
  for (std::size_t v = 0; v < points.size(); ++v)
    ASSERT_TRUE(points[v].getVector3fMap().isApprox(mesh.vertices()[v], 1e-6f)) << v;
  for (std::size_t t = 0; t < mesh.numTriangles(); ++t)
    for (int k = 0; k < 3; ++k)
      ASSERT_EQ(static_cast<int>(reference.polygons[t].vertices[k]), mesh.triangles()[t][k]);
}

TEST(MeshFormatsData, UwaPlyMatchesPclsPlyReaderAndFileNormals) {
  PCL_SPINREC_REQUIRE_DATA("uwa_parasaurolophus_model/parasaurolophus_6700.ply");
  const std::string path = test::dataPath("uwa_parasaurolophus_model/parasaurolophus_6700.ply");
  MeshLoadOptions raw_options;
  raw_options.merge_coincident_vertices = false;
  raw_options.orientation = MeshLoadOptions::NormalOrientation::kKeepFile;
  TriangleMesh mesh;
  MeshLoadReport report;
  std::string error;
  ASSERT_TRUE(loadMesh(path, mesh, raw_options, &report, &error)) << error;
  EXPECT_EQ(mesh.numVertices(), 6700u);  // README: 6700 vertices, 9140 faces
  EXPECT_EQ(mesh.numTriangles(), 9140u);
  ASSERT_TRUE(report.file_normals);
  for (const auto& n : mesh.normals()) EXPECT_NEAR(n.norm(), 1.f, 1e-5f);  // normalised

  pcl::PolygonMesh reference;
  ASSERT_EQ(pcl::io::loadPLYFile(path, reference), 0);
  pcl::PointCloud<pcl::PointXYZ> points;
  pcl::fromPCLPointCloud2(reference.cloud, points);
  ASSERT_EQ(points.size(), mesh.numVertices());
  ASSERT_EQ(reference.polygons.size(), mesh.numTriangles());
  for (std::size_t v = 0; v < points.size(); ++v)
    ASSERT_EQ(points[v].getVector3fMap(), mesh.vertices()[v]) << v;

  // Default loading: area-weighted normals that agree with the file's on nearly every vertex.
  TriangleMesh loaded;
  ASSERT_TRUE(loadMesh(path, loaded, {}, &report, &error)) << error;
  std::size_t agree = 0;
  for (std::size_t v = 0; v < loaded.numVertices(); ++v)
    if (loaded.normals()[v].dot(mesh.normals()[v]) > 0.f) ++agree;
  EXPECT_GT(static_cast<double>(agree) / loaded.numVertices(), 0.95);
  EXPECT_GT(loaded.resolution(), 0.5f);  // millimetres; README: 230 x 262 x 103 mm, 6700 vertices
  EXPECT_LT(loaded.resolution(), 5.f);
}

TEST(MeshFormatsData, UwaGeometryWrittenAsObjReadsBackExactly) {
  // No OBJ in ../shared/data: the UWA model is written as OBJ here (9 significant digits give
  // every float back exactly) and must read back as the same vertices and triangles.
  PCL_SPINREC_REQUIRE_DATA("uwa_parasaurolophus_model/parasaurolophus_6700.ply");
  MeshLoadOptions raw_options;
  raw_options.merge_coincident_vertices = false;
  raw_options.orientation = MeshLoadOptions::NormalOrientation::kKeepFile;
  TriangleMesh ply, obj;
  std::string error;
  ASSERT_TRUE(loadMesh(test::dataPath("uwa_parasaurolophus_model/parasaurolophus_6700.ply"), ply,
                       raw_options, nullptr, &error))
      << error;
  std::ostringstream s;
  s.precision(9);
  for (const auto& p : ply.vertices()) s << "v " << p.x() << ' ' << p.y() << ' ' << p.z() << "\n";
  for (const auto& t : ply.triangles())
    s << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << "\n";
  ASSERT_TRUE(loadMesh(writeTemp("uwa.obj", s.str()), obj, raw_options, nullptr, &error)) << error;
  ASSERT_EQ(obj.numVertices(), ply.numVertices());
  ASSERT_EQ(obj.numTriangles(), ply.numTriangles());
  EXPECT_EQ(obj.vertices(), ply.vertices());
  EXPECT_EQ(obj.triangles(), ply.triangles());
  EXPECT_EQ(obj.numComponents(), ply.numComponents());
}

TEST(MeshFormatsData, OrganizedMilkSceneBecomesGridMeshFacingTheSensor) {
  PCL_SPINREC_REQUIRE_DATA("pcl/milk_cartoon_all_small_clorox.pcd");
  TriangleMesh mesh;
  MeshLoadReport report;
  std::string error;
  ASSERT_TRUE(
      loadMesh(test::dataPath("pcl/milk_cartoon_all_small_clorox.pcd"), mesh, {}, &report, &error))
      << error;
  EXPECT_TRUE(report.organized);
  EXPECT_TRUE(report.from_point_cloud);
  EXPECT_EQ(report.grid_width, 640u);
  EXPECT_EQ(report.grid_height, 480u);
  EXPECT_EQ(mesh.numVertices(), 241407u);  // README: 241407 finite points
  EXPECT_GT(report.jump_edge_triangles_dropped, 0u);
  EXPECT_LE(mesh.numTriangles() + report.jump_edge_triangles_dropped, 2u * 639u * 479u);
  EXPECT_GT(mesh.numTriangles(), 400000u);
  ASSERT_TRUE(report.viewpoint.has_value());
  EXPECT_EQ(*report.viewpoint, Eigen::Vector3f::Zero());  // VIEWPOINT 0 0 0 1 0 0 0
  std::size_t used = 0;
  for (std::size_t v = 0; v < mesh.numVertices(); ++v) {
    if (mesh.vertexTriangles(static_cast<int>(v)).empty()) continue;
    ++used;
    ASSERT_TRUE(mesh.normals()[v].allFinite()) << v;
    ASSERT_GE(mesh.normals()[v].dot(-mesh.vertices()[v]), 0.f) << v;
  }
  EXPECT_GT(used, 240000u);
  // Millimetre-scale Kinect grid (README: mean nearest-neighbour distance 1.8 mm).
  EXPECT_GT(mesh.resolution(), 0.001f);
  EXPECT_LT(mesh.resolution(), 0.004f);
}

TEST(PointCloudLoading, PcdWithNormalsAndOrganizedPcd) {
  PCL_SPINREC_REQUIRE_DATA("pcl/bun0.pcd");
  pcl::PointCloud<pcl::PointNormal> cloud;
  CloudLoadReport report;
  std::string error;
  ASSERT_TRUE(loadPointCloud(test::dataPath("pcl/bun0.pcd"), cloud, &report, &error)) << error;
  EXPECT_EQ(cloud.size(), 397u);
  EXPECT_TRUE(report.has_normals);
  EXPECT_FALSE(report.organized);
  for (const auto& p : cloud) EXPECT_NEAR(p.getNormalVector3fMap().norm(), 1.f, 1e-4f);

  PCL_SPINREC_REQUIRE_DATA("pcl/milk_cartoon_all_small_clorox.pcd");
  ASSERT_TRUE(loadPointCloud(test::dataPath("pcl/milk_cartoon_all_small_clorox.pcd"), cloud,
                             &report, &error))
      << error;
  EXPECT_EQ(cloud.width, 640u);
  EXPECT_EQ(cloud.height, 480u);
  EXPECT_TRUE(report.organized);
  EXPECT_FALSE(report.has_normals);
  EXPECT_EQ(report.nonfinite_points, 307200u - 241407u);
  EXPECT_FALSE(cloud.is_dense);
}

TEST(PointCloudLoading, PlyVerticesWithNormalisedNormalsAndFacelessPly) {
  PCL_SPINREC_REQUIRE_DATA("uwa_parasaurolophus_model/parasaurolophus_6700.ply");
  pcl::PointCloud<pcl::PointNormal> cloud;
  CloudLoadReport report;
  std::string error;
  ASSERT_TRUE(loadPointCloud(test::dataPath("uwa_parasaurolophus_model/parasaurolophus_6700.ply"),
                             cloud, &report, &error))
      << error;
  EXPECT_EQ(cloud.size(), 6700u);
  EXPECT_TRUE(report.has_normals);
  EXPECT_EQ(report.warnings.size(), 1u);  // "has faces; only its vertices were loaded"
  for (const auto& p : cloud) EXPECT_NEAR(p.getNormalVector3fMap().norm(), 1.f, 1e-5f);

  PCL_SPINREC_REQUIRE_DATA("cgal_meshes/points_3/b9_training.ply");  // binary, double x y z
  ASSERT_TRUE(loadPointCloud(test::dataPath("cgal_meshes/points_3/b9_training.ply"), cloud, &report,
                             &error))
      << error;
  EXPECT_EQ(cloud.size(), 22300u);
  EXPECT_FALSE(report.has_normals);
  EXPECT_NEAR(cloud[0].x, 596648.f, 200.f);  // georeferenced (README: x around 596648)
}

}  // namespace
}  // namespace pcl_spinrec
