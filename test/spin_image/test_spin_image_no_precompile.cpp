// The PCL_NO_PRECOMPILE path: SpinImageMRR with a type the library does not instantiate.
#define PCL_NO_PRECOMPILE
#include <gtest/gtest.h>
#include <pcl/point_types.h>

#include "pcl_spinrec/features/spin_image_mrr.h"
#include "surfaces.h"

namespace pcl_spinrec {
namespace {

template <typename PointT>
typename pcl::PointCloud<PointT>::Ptr makeCloud(const test::OrientedPoints& s) {
  typename pcl::PointCloud<PointT>::Ptr cloud(new pcl::PointCloud<PointT>);
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    PointT p;
    if constexpr (pcl::traits::has_xyz_v<PointT>) p.getVector3fMap() = s.points[i];
    if constexpr (pcl::traits::has_normal_v<PointT>) p.getNormalVector3fMap() = s.normals[i];
    cloud->push_back(p);
  }
  return cloud;
}

TEST(SpinImageMRRNoPrecompile, HistogramOutputAndPowerOfTwoCheck) {
  const test::OrientedPoints s = test::bumpySurface(20, 0.02f, 0.05f);
  // 12 x 12 = 144 values: a Johnson image whose width is not a power of two.
  SpinImageMRR<pcl::PointXYZI, pcl::Normal, pcl::Histogram<144>> est;
  est.setInputCloud(makeCloud<pcl::PointXYZI>(s));
  est.setInputNormals(makeCloud<pcl::Normal>(s));
  est.setBinSize(0.02f);
  est.setImageWidth(12);
  est.setLayout(SpinImageLayout::kJohnson);
  pcl::PointCloud<pcl::Histogram<144>> out;
  est.compute(out);  // MRR needs 2^k: refused
  EXPECT_TRUE(out.empty());
  est.setStoreMrr(false);  // the plain image is fine
  est.compute(out);
  ASSERT_EQ(out.size(), s.points.size());
  EXPECT_TRUE(out.is_dense);
  // And the PCL layout for the stock pcl::Histogram<153>, as SpinImageEstimation's output.
  SpinImageMRR<pcl::PointXYZI, pcl::Normal, pcl::Histogram<153>> pcl_like;
  pcl_like.setInputCloud(makeCloud<pcl::PointXYZI>(s));
  pcl_like.setInputNormals(makeCloud<pcl::Normal>(s));
  pcl_like.setRadiusSearch(0.1);
  pcl::PointCloud<pcl::Histogram<153>> h;
  pcl_like.compute(h);
  ASSERT_EQ(h.size(), s.points.size());
  float sum = 0;
  for (float v : h[150].histogram) sum += v;
  EXPECT_NEAR(sum, 1.f, 1e-5f);
}

}  // namespace
}  // namespace pcl_spinrec
