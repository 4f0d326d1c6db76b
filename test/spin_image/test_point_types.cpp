// Registered descriptor types: PCD round trip, and KdTrees that search every dimension.
// PCL precompiles its search templates only for its own types: PCL_NO_PRECOMPILE pulls in the
// implementations (KdTreeFLANN, search::Search, search::KdTree) for ours.
#define PCL_NO_PRECOMPILE
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/search/kdtree.h>

#include <cstdio>
#include <limits>
#include <random>
#include <string>

#include "pcl_spinrec/point_types.h"
#include "support/typed_test_names.h"

namespace pcl_spinrec {
namespace {

template <typename T>
class DescriptorType : public ::testing::Test {};
using Types = ::testing::Types<SpinImageMRR256, SpinImageMRR64, SpinImage153>;
TYPED_TEST_SUITE(DescriptorType, Types, pcl_spinrec::test::TypeIndexNames);

template <typename T>
pcl::PointCloud<T> randomDescriptors(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  pcl::PointCloud<T> cloud;
  for (std::size_t i = 0; i < n; ++i) {
    T d;
    for (float& v : d.histogram) v = u(rng);
    cloud.push_back(d);
  }
  return cloud;
}

TYPED_TEST(DescriptorType, PcdRoundTrip) {
  pcl::PointCloud<TypeParam> cloud = randomDescriptors<TypeParam>(20, 1);
  cloud[3].histogram[TypeParam::descriptorSize() - 1] = std::numeric_limits<float>::quiet_NaN();
  cloud.is_dense = false;
  const std::string path = ::testing::TempDir() + "spinrec_descriptors_" +
                           std::to_string(TypeParam::descriptorSize()) + ".pcd";
  for (bool binary : {true, false}) {
    ASSERT_EQ(pcl::io::savePCDFile(path, cloud, binary), 0);
    pcl::PointCloud<TypeParam> back;
    ASSERT_EQ(pcl::io::loadPCDFile(path, back), 0);
    ASSERT_EQ(back.size(), cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      for (int k = 0; k < TypeParam::descriptorSize(); ++k) {
        if (std::isnan(cloud[i].histogram[k])) {
          EXPECT_TRUE(std::isnan(back[i].histogram[k]));
        } else if (binary) {
          EXPECT_EQ(back[i].histogram[k], cloud[i].histogram[k]);
        } else {
          EXPECT_NEAR(back[i].histogram[k], cloud[i].histogram[k], 1e-6f);
        }
      }
    }
  }
  std::remove(path.c_str());
}

TYPED_TEST(DescriptorType, KdTreeSearchesAllDimensions) {
  const int dims = TypeParam::descriptorSize();
  typename pcl::PointCloud<TypeParam>::Ptr cloud(
      new pcl::PointCloud<TypeParam>(randomDescriptors<TypeParam>(300, 2)));
  // Points identical in the first 3 values: a 3-D tree could not tell them apart.
  for (auto& d : *cloud) d.histogram[0] = d.histogram[1] = d.histogram[2] = 0.f;
  pcl::KdTreeFLANN<TypeParam> flann;
  flann.setInputCloud(cloud);
  pcl::search::KdTree<TypeParam> search;
  search.setInputCloud(cloud);
  EXPECT_EQ(flann.getPointRepresentation()->getNumberOfDimensions(), dims);
  EXPECT_EQ(search.getPointRepresentation()->getNumberOfDimensions(), dims);
  const pcl::PointCloud<TypeParam> queries = randomDescriptors<TypeParam>(25, 3);
  for (const TypeParam& q : queries) {
    int best = -1;
    double best_d = std::numeric_limits<double>::max();
    for (std::size_t i = 0; i < cloud->size(); ++i) {
      double d = 0;
      for (int k = 0; k < dims; ++k) {
        const double diff = double(q.histogram[k]) - (*cloud)[i].histogram[k];
        d += diff * diff;
      }
      if (d < best_d) {
        best_d = d;
        best = static_cast<int>(i);
      }
    }
    pcl::Indices idx;
    std::vector<float> dist;
    ASSERT_EQ(flann.nearestKSearch(q, 1, idx, dist), 1);
    EXPECT_EQ(idx[0], best);
    EXPECT_NEAR(dist[0], best_d, 1e-3 * best_d);
    ASSERT_EQ(search.nearestKSearch(q, 1, idx, dist), 1);
    EXPECT_EQ(idx[0], best);
  }
}

}  // namespace
}  // namespace pcl_spinrec
