// NormalAveraging through PCL's Filter API.
#include <gtest/gtest.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <cmath>
#include <limits>
#include <random>

#include "pcl_spinrec/filters/normal_averaging.h"
#include "support/meshes.h"

namespace pcl_spinrec {
namespace {

template <typename PointT>
typename pcl::PointCloud<PointT>::Ptr noisyCloud(const TriangleMesh& mesh, float sigma) {
  std::mt19937 rng(1);
  std::normal_distribution<float> noise(0.f, sigma);
  typename pcl::PointCloud<PointT>::Ptr cloud(new pcl::PointCloud<PointT>);
  for (const auto& p : mesh.vertices()) {
    PointT point;
    point.getVector3fMap() = p;
    point.getNormalVector3fMap() = Eigen::Vector3f(noise(rng), noise(rng), 1.f).normalized();
    cloud->push_back(point);
  }
  return cloud;
}

TEST(NormalAveragingFilter, OneRingAndRadiusModesAgreeOnARegularLattice) {
  // On an equilateral lattice the one-ring is exactly the set of points within h.
  const float h = 0.01f;
  auto mesh = std::make_shared<TriangleMesh>(test::makeTriangularLattice(20, 20, h));
  const auto cloud = noisyCloud<pcl::PointNormal>(*mesh, 0.3f);

  NormalAveraging<pcl::PointNormal> by_mesh;
  by_mesh.setInputCloud(cloud);
  by_mesh.setInputMesh(mesh);
  by_mesh.setIterations(3);
  pcl::PointCloud<pcl::PointNormal> out_mesh;
  by_mesh.filter(out_mesh);

  NormalAveraging<pcl::PointNormal> by_radius;
  by_radius.setInputCloud(cloud);
  by_radius.setSearchMethod(
      pcl::search::KdTree<pcl::PointNormal>::Ptr(new pcl::search::KdTree<pcl::PointNormal>));
  by_radius.setRadiusSearch(1.01 * h);
  by_radius.setIterations(3);
  pcl::PointCloud<pcl::PointNormal> out_radius;
  by_radius.filter(out_radius);

  ASSERT_EQ(out_mesh.size(), cloud->size());
  ASSERT_EQ(out_radius.size(), cloud->size());
  for (std::size_t i = 0; i < cloud->size(); ++i) {
    EXPECT_LT((out_mesh[i].getNormalVector3fMap() - out_radius[i].getNormalVector3fMap()).norm(),
              1e-5f)
        << i;
    EXPECT_EQ(out_mesh[i].getVector3fMap(), (*cloud)[i].getVector3fMap());  // positions kept
  }
}

TEST(NormalAveragingFilter, KSearchSmoothsAndIndicesSelectOutput) {
  const TriangleMesh grid = test::makeGridMesh(20, 20, 0.01f);
  const auto cloud = noisyCloud<pcl::PointXYZRGBNormal>(grid, 0.3f);
  NormalAveraging<pcl::PointXYZRGBNormal> filter;
  filter.setInputCloud(cloud);
  filter.setKSearch(8);
  filter.setIterations(2);
  pcl::IndicesPtr indices(new pcl::Indices{5, 50, 150});
  filter.setIndices(indices);
  pcl::PointCloud<pcl::PointXYZRGBNormal> out;
  filter.filter(out);
  ASSERT_EQ(out.size(), 3u);
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].getVector3fMap(), (*cloud)[(*indices)[i]].getVector3fMap());
    EXPECT_GT(out[i].normal_z, (*cloud)[(*indices)[i]].normal_z - 0.05f);
    EXPECT_NEAR(out[i].getNormalVector3fMap().norm(), 1.f, 1e-5f);
  }
}

TEST(NormalAveragingFilter, NaNNormalStaysNaNAndCloudIsNotDense) {
  const TriangleMesh grid = test::makeGridMesh(6, 6, 1.f);
  auto cloud = noisyCloud<pcl::PointXYZINormal>(grid, 0.1f);
  (*cloud)[7].normal_x = std::numeric_limits<float>::quiet_NaN();
  NormalAveraging<pcl::PointXYZINormal> filter;
  filter.setInputCloud(cloud);
  filter.setRadiusSearch(1.5);
  pcl::PointCloud<pcl::PointXYZINormal> out;
  filter.filter(out);
  ASSERT_EQ(out.size(), cloud->size());
  EXPECT_TRUE(std::isnan(out[7].normal_x));
  EXPECT_TRUE(std::isfinite(out[8].normal_x));
  EXPECT_FALSE(out.is_dense);
}

TEST(NormalAveragingFilter, BadConfigurationGivesEmptyOutput) {
  const TriangleMesh grid = test::makeGridMesh(4, 4, 1.f);
  const auto cloud = noisyCloud<pcl::PointNormal>(grid, 0.1f);
  pcl::PointCloud<pcl::PointNormal> out;

  NormalAveraging<pcl::PointNormal> neither;
  neither.setInputCloud(cloud);
  neither.filter(out);
  EXPECT_TRUE(out.empty());

  NormalAveraging<pcl::PointNormal> both;
  both.setInputCloud(cloud);
  both.setRadiusSearch(1.0);
  both.setKSearch(4);
  both.filter(out);
  EXPECT_TRUE(out.empty());

  NormalAveraging<pcl::PointNormal> wrong_mesh;
  wrong_mesh.setInputCloud(cloud);
  wrong_mesh.setInputMesh(std::make_shared<TriangleMesh>(test::makeGridMesh(3, 3, 1.f)));
  wrong_mesh.filter(out);
  EXPECT_TRUE(out.empty());

  NormalAveraging<pcl::PointNormal> negative;
  negative.setInputCloud(cloud);
  negative.setRadiusSearch(1.0);
  negative.setIterations(-2);
  negative.filter(out);
  EXPECT_TRUE(out.empty());
}

}  // namespace
}  // namespace pcl_spinrec
