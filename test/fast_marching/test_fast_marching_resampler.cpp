// pcl::Filter adapter FastMarchingResampler and resampling of the real test meshes.
#include <gtest/gtest.h>
#include <pcl/common/point_tests.h>
#include <pcl/point_types.h>

#include <Eigen/Geometry>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <string>

#include "fm_test_meshes.h"
#include "pcl_spinrec/core/mesh_resampling.h"
#include "pcl_spinrec/filters/fast_marching_resampler.h"
#include "pcl_spinrec/mesh/mesh_conversions.h"
#include "pcl_spinrec/mesh/mesh_io.h"
#include "support/test_data.h"
#include "support/typed_test_names.h"

namespace pcl_spinrec {
namespace {

std::shared_ptr<const TriangleMesh> plate() {
  TriangleMesh mesh = test::jitteredGrid(30, 20, 0.1f, 0.3f, 11);
  mesh.computeVertexNormals();
  return std::make_shared<const TriangleMesh>(std::move(mesh));
}

TEST(FastMarchingResampler, MatchesTheCoreAndReportsTriangles) {
  const auto mesh = plate();
  FastMarchingResampler<pcl::PointNormal> filter;
  filter.setInputMesh(mesh);
  filter.setSamplingInterval(0.07f);
  pcl::PointCloud<pcl::PointNormal> out;
  filter.filter(out);
  ResampleParams params;
  params.sampling_interval = 0.07f;
  const ResampleResult core = resampleMesh(*mesh, params);
  ASSERT_EQ(out.size(), core.points.size());
  ASSERT_GT(out.size(), 100u);
  ASSERT_EQ(filter.getSampleTriangles().size(), out.size());
  EXPECT_EQ(out.width, out.size());
  EXPECT_EQ(out.height, 1u);
  EXPECT_TRUE(out.is_dense);
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].getVector3fMap(), core.points[i]);
    EXPECT_EQ(out[i].getNormalVector3fMap(), core.normals[i]);
    EXPECT_EQ(filter.getSampleTriangles()[i], core.triangles[i]);
  }
  EXPECT_EQ(filter.getLastResult().components_processed, 1u);
  EXPECT_TRUE(filter.getLastResult().points.empty());
}

// Every explicitly instantiated point type gives the core's points (and normals when it has
// them).
template <typename PointT>
class FastMarchingResamplerTyped : public ::testing::Test {};
using InstantiatedTypes =
    ::testing::Types<pcl::PointNormal, pcl::PointXYZRGBNormal, pcl::PointXYZINormal, pcl::PointXYZ>;
TYPED_TEST_SUITE(FastMarchingResamplerTyped, InstantiatedTypes, pcl_spinrec::test::TypeIndexNames);

TYPED_TEST(FastMarchingResamplerTyped, MatchesTheCore) {
  const auto mesh = plate();
  FastMarchingResampler<TypeParam> filter;
  filter.setInputMesh(mesh);
  filter.setSamplingInterval(0.09f);
  EXPECT_FLOAT_EQ(filter.getSamplingInterval(), 0.09f);
  pcl::PointCloud<TypeParam> out;
  filter.filter(out);
  ResampleParams params;
  params.sampling_interval = 0.09f;
  const ResampleResult core = resampleMesh(*mesh, params);
  ASSERT_EQ(out.size(), core.points.size());
  ASSERT_FALSE(out.empty());
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].getVector3fMap(), core.points[i]);
    if constexpr (pcl::traits::has_normal_v<TypeParam>) {
      EXPECT_EQ(out[i].getNormalVector3fMap(), core.normals[i]);
    }
  }
}

TEST(FastMarchingResampler, AcceptsPolygonMeshAndPointXYZ) {
  const auto mesh = plate();
  pcl::PolygonMesh polygons = toPolygonMesh(*mesh);
  polygons.header.frame_id = "scanner";
  FastMarchingResampler<pcl::PointXYZ> filter;
  filter.setInputMesh(polygons);
  filter.setSamplingInterval(0.07f);
  pcl::PointCloud<pcl::PointXYZ> out;
  filter.filter(out);
  FastMarchingResampler<pcl::PointNormal> reference;
  reference.setInputMesh(mesh);
  reference.setSamplingInterval(0.07f);
  pcl::PointCloud<pcl::PointNormal> expected;
  reference.filter(expected);
  ASSERT_EQ(out.size(), expected.size());
  for (std::size_t i = 0; i < out.size(); ++i)
    EXPECT_LT((out[i].getVector3fMap() - expected[i].getVector3fMap()).norm(), 1e-6f);
  EXPECT_EQ(out.header.frame_id, "scanner");
  // pcl::PointXYZI (the usual TLS point type) is instantiated like pcl::PointXYZ.
  FastMarchingResampler<pcl::PointXYZI> with_intensity;
  with_intensity.setInputMesh(polygons);
  with_intensity.setSamplingInterval(0.07f);
  pcl::PointCloud<pcl::PointXYZI> out_i;
  with_intensity.filter(out_i);
  ASSERT_EQ(out_i.size(), expected.size());
  for (std::size_t i = 0; i < out_i.size(); ++i)
    EXPECT_LT((out_i[i].getVector3fMap() - expected[i].getVector3fMap()).norm(), 1e-6f);
}

TEST(FastMarchingResampler, BadInputGivesAnEmptyCloud) {
  pcl::PointCloud<pcl::PointNormal> out;
  out.resize(5);
  FastMarchingResampler<pcl::PointNormal> no_mesh;
  no_mesh.setInputCloud(std::make_shared<pcl::PointCloud<pcl::PointNormal>>(3, 1));
  no_mesh.setSamplingInterval(1.f);
  no_mesh.filter(out);
  EXPECT_TRUE(out.empty());
  for (float d : {0.f, -0.5f, std::numeric_limits<float>::quiet_NaN(),
                  std::numeric_limits<float>::infinity()}) {
    FastMarchingResampler<pcl::PointNormal> filter;
    filter.setInputMesh(plate());
    filter.setSamplingInterval(d);
    out.resize(5);
    filter.filter(out);
    EXPECT_TRUE(out.empty()) << d;
    EXPECT_TRUE(filter.getSampleTriangles().empty());
  }
  FastMarchingResampler<pcl::PointNormal> empty;
  empty.setInputMesh(std::make_shared<const TriangleMesh>());
  empty.setSamplingInterval(1.f);
  empty.filter(out);
  EXPECT_TRUE(out.empty());
  // d larger than the mesh: one sample and a warning.
  FastMarchingResampler<pcl::PointNormal> huge;
  huge.setInputMesh(plate());
  huge.setSamplingInterval(100.f);
  huge.filter(out);
  EXPECT_EQ(out.size(), 1u);
  EXPECT_EQ(huge.getLastResult().components_below_interval, 1u);
  EXPECT_FALSE(huge.getLastResult().warnings.empty());
}

// Real meshes: the count follows area / (c·d²) with the packing constant c = 1 of the iso-line
// grid (lines d apart, samples d apart along them), samples lie on their triangles, no NaN.
void checkRealMesh(const std::string& relative, double samples_wanted) {
  TriangleMesh mesh;
  std::string error;
  ASSERT_TRUE(loadMesh(test::dataPath(relative), mesh, {}, nullptr, &error)) << error;
  const double area = mesh.totalArea();
  const float d = static_cast<float>(std::sqrt(area / samples_wanted));
  auto shared = std::make_shared<const TriangleMesh>(std::move(mesh));
  FastMarchingResampler<pcl::PointNormal> filter;
  filter.setInputMesh(shared);
  filter.setSamplingInterval(d);
  pcl::PointCloud<pcl::PointNormal> out;
  filter.filter(out);
  const ResampleResult& info = filter.getLastResult();
  const double c = area / (static_cast<double>(d) * d * static_cast<double>(out.size()));
  std::cout << relative << ": " << shared->numVertices() << " vertices, " << shared->numTriangles()
            << " triangles, " << shared->numComponents() << " components, d = " << d << " -> "
            << out.size() << " samples, c = " << c << " (" << info.components_below_interval
            << " components below d, " << info.skipped_degenerate << " degenerate triangles)\n";
  ASSERT_FALSE(out.empty());
  Eigen::AlignedBox3f box;
  for (const auto& v : shared->vertices()) box.extend(v);
  const double size = box.diagonal().norm();
  double worst_off = 0.0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    ASSERT_TRUE(pcl::isFinite(out[i]));
    ASSERT_TRUE(out[i].getNormalVector3fMap().allFinite());
    EXPECT_NEAR(out[i].getNormalVector3fMap().norm(), 1.f, 1e-5f);
    const int t = filter.getSampleTriangles()[i];
    ASSERT_GE(t, 0);
    ASSERT_LT(t, static_cast<int>(shared->numTriangles()));
    const Eigen::Vector3i& f = shared->triangles()[t];
    const Eigen::Vector3d a = shared->vertices()[f[0]].cast<double>();
    const Eigen::Vector3d n = (shared->vertices()[f[1]].cast<double>() - a)
                                  .cross(shared->vertices()[f[2]].cast<double>() - a)
                                  .normalized();
    worst_off = std::max(worst_off, std::abs((out[i].getVector3fMap().cast<double>() - a).dot(n)));
  }
  EXPECT_LE(worst_off, 1e-6 * size);  // on the surface within 1e-6 of the mesh size
  // Small components (fragments below d) add their minimum sample on top of the area share.
  EXPECT_NEAR(c, 1.0, 0.1);
}

TEST(FastMarchingResampler, TumRabbit) {
  PCL_SPINREC_REQUIRE_DATA("pcl/tum_rabbit.vtk");
  checkRealMesh("pcl/tum_rabbit.vtk", 4000);
}

TEST(FastMarchingResampler, CgalFandisk) {
  PCL_SPINREC_REQUIRE_DATA("cgal_meshes/meshes/fandisk.off");
  checkRealMesh("cgal_meshes/meshes/fandisk.off", 4000);
}

TEST(FastMarchingResampler, UwaParasaurolophus) {
  PCL_SPINREC_REQUIRE_DATA("uwa_parasaurolophus_model/parasaurolophus_low_normals2.ply");
  checkRealMesh("uwa_parasaurolophus_model/parasaurolophus_low_normals2.ply", 4000);
}

}  // namespace
}  // namespace pcl_spinrec
