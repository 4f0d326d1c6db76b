// SpinImageMRR in the PCL layout against pcl::SpinImageEstimation on PCL's own test cloud
// (bun0, pcl_notes §3.1): all 153 bins of all 397 points.
#include <gtest/gtest.h>
#include <pcl/exceptions.h>
#include <pcl/features/normal_3d.h>
#include <pcl/features/spin_image.h>
#include <pcl/io/pcd_io.h>
#include <pcl/search/kdtree.h>

#include <cmath>

#include "pcl_spinrec/features/spin_image_mrr.h"
#include "support/test_data.h"

namespace pcl_spinrec {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Normals = pcl::PointCloud<pcl::Normal>;

class PclReference : public ::testing::Test {
 protected:
  void SetUp() override {
    PCL_SPINREC_REQUIRE_DATA("pcl/bun0.pcd");
    cloud_.reset(new Cloud);
    ASSERT_EQ(pcl::io::loadPCDFile(test::dataPath("pcl/bun0.pcd"), *cloud_), 0);
    ASSERT_EQ(cloud_->size(), 397u);
    // As PCL's test_spin_estimation.cpp: NormalEstimation r = 20 * 0.002, viewpoint 0.
    normals_.reset(new Normals);
    pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setInputCloud(cloud_);
    ne.setSearchMethod(
        pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>(false)));
    ne.setRadiusSearch(0.04);
    ne.compute(*normals_);
    ASSERT_NEAR((*normals_)[103].normal_x, 0.36683175, 1e-4);
  }

  pcl::PointCloud<pcl::Histogram<153>> pclImages(double support_cos, unsigned min_pts) const {
    pcl::SpinImageEstimation<pcl::PointXYZ, pcl::Normal, pcl::Histogram<153>> est(8, support_cos,
                                                                                  min_pts);
    est.setInputCloud(cloud_);
    est.setInputNormals(normals_);
    est.setSearchMethod(
        pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>(false)));
    est.setRadiusSearch(0.08);
    pcl::PointCloud<pcl::Histogram<153>> out;
    est.compute(out);
    return out;
  }

  Cloud::Ptr cloud_;
  Normals::Ptr normals_;
};

TEST_F(PclReference, AllBinsOfAllPointsMatchPcl) {
  for (double support_cos : {0.0, 0.5}) {
    const auto reference = pclImages(support_cos, 16);
    ASSERT_EQ(reference.size(), 397u);
    for (bool explicit_tree : {false, true}) {
      SpinImageMRR<pcl::PointXYZ, pcl::Normal, SpinImage153> ours;
      ours.setInputCloud(cloud_);
      ours.setInputNormals(normals_);
      ours.setRadiusSearch(0.08);
      ours.setSupportAngleCos(support_cos);
      ours.setMinPointCountInNeighbourhood(16);
      if (explicit_tree)
        ours.setSearchMethod(
            pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>(false)));
      pcl::PointCloud<SpinImage153> out;
      ours.compute(out);
      ASSERT_EQ(out.size(), 397u);
      EXPECT_TRUE(out.is_dense);
      double max_diff = 0;
      for (std::size_t i = 0; i < out.size(); ++i)
        for (int k = 0; k < 153; ++k)
          max_diff =
              std::max(max_diff, double(std::abs(out[i].histogram[k] - reference[i].histogram[k])));
      EXPECT_LE(max_diff, 1e-5) << "support cos " << support_cos << " tree " << explicit_tree;
      std::cout << "support cos " << support_cos << (explicit_tree ? " (KdTree)" : " (grid)")
                << ": max |ours - PCL| over 397 x 153 bins = " << max_diff << "\n";
    }
  }
}

TEST_F(PclReference, ReproducesPclsOwnTestValues) {
  // test_spin_estimation.cpp, rectangular mode, support cos 0.5 (values from pcl_notes §3.1).
  SpinImageMRR<pcl::PointXYZ, pcl::Normal, SpinImage153> ours;
  ours.setInputCloud(cloud_);
  ours.setInputNormals(normals_);
  ours.setRadiusSearch(0.08);
  ours.setSupportAngle(0.5);  // PCL's call, PCL's meaning: the cosine
  EXPECT_NEAR(ours.getSupportAngleDegrees(), 60.f, 1e-4f);
  ours.setMinPointCountInNeighbourhood(16);
  pcl::PointCloud<SpinImage153> out;
  ours.compute(out);
  ASSERT_EQ(out.size(), 397u);
  EXPECT_NEAR(out[100].histogram[24], 0.000889345, 1e-4);
  EXPECT_NEAR(out[100].histogram[60], 0.0489534, 1e-4);
  EXPECT_NEAR(out[100].histogram[96], 0.0747141, 1e-4);
  EXPECT_NEAR(out[100].histogram[132], 0.0173423, 1e-4);
  EXPECT_NEAR(out[300].histogram[24], 0.0267132, 1e-4);
  EXPECT_NEAR(out[300].histogram[108], 0.0209709, 1e-4);
  EXPECT_NEAR(out[300].histogram[144], 0.029372, 1e-4);
}

TEST_F(PclReference, PointXYZIScansGiveThePointXYZImages) {
  // pcl::PointXYZI, the usual TLS point type, is instantiated like pcl::PointXYZ: the intensity
  // does not change the images.
  pcl::PointCloud<pcl::PointXYZI>::Ptr with_intensity(new pcl::PointCloud<pcl::PointXYZI>);
  for (std::size_t i = 0; i < cloud_->size(); ++i) {
    pcl::PointXYZI q;
    q.getVector3fMap() = (*cloud_)[i].getVector3fMap();
    q.intensity = static_cast<float>(i % 7);
    with_intensity->push_back(q);
  }
  SpinImageMRR<pcl::PointXYZ, pcl::Normal, SpinImage153> xyz;
  SpinImageMRR<pcl::PointXYZI, pcl::Normal, SpinImage153> xyzi;
  xyz.setInputCloud(cloud_);
  xyzi.setInputCloud(with_intensity);
  xyz.setInputNormals(normals_);
  xyzi.setInputNormals(normals_);
  xyz.setRadiusSearch(0.08);
  xyzi.setRadiusSearch(0.08);
  xyz.setSupportAngle(0.5);
  xyzi.setSupportAngle(0.5);
  pcl::PointCloud<SpinImage153> a, b;
  xyz.compute(a);
  xyzi.compute(b);
  ASSERT_EQ(a.size(), 397u);
  ASSERT_EQ(b.size(), a.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    for (int k = 0; k < 153; ++k)
      ASSERT_EQ(std::isnan(a[i].histogram[k]) ? 0.f : a[i].histogram[k],
                std::isnan(b[i].histogram[k]) ? 0.f : b[i].histogram[k]);
}

TEST_F(PclReference, KeypointSubsetEqualsFullComputation) {
  SpinImageMRR<pcl::PointXYZ, pcl::Normal, SpinImage153> ours;
  ours.setInputCloud(cloud_);
  ours.setInputNormals(normals_);
  ours.setRadiusSearch(0.08);
  ours.setSupportAngleCos(0.5);
  pcl::PointCloud<SpinImage153> full, subset;
  ours.compute(full);
  pcl::IndicesPtr keypoints(new pcl::Indices{3, 100, 250, 396});
  ours.setIndices(keypoints);
  ours.compute(subset);
  ASSERT_EQ(subset.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i)
    for (int k = 0; k < 153; ++k)
      EXPECT_EQ(subset[i].histogram[k], full[(*keypoints)[i]].histogram[k]);
}

TEST_F(PclReference, TooFewPointsIsNaNWherePclThrows) {
  // Deliberate difference: PCL 1.13.0 aborts the whole compute() with PCLException when one
  // point has fewer than min_pts neighbours; we write NaN for that point and carry on.
  EXPECT_THROW(pclImages(0.5, 100), pcl::PCLException);
  SpinImageMRR<pcl::PointXYZ, pcl::Normal, SpinImage153> ours;
  ours.setInputCloud(cloud_);
  ours.setInputNormals(normals_);
  ours.setRadiusSearch(0.08);
  ours.setMinPointCountInNeighbourhood(100);
  pcl::PointCloud<SpinImage153> out;
  ours.compute(out);
  ASSERT_EQ(out.size(), 397u);
  EXPECT_FALSE(out.is_dense);
  std::size_t nan_points = 0, finite_points = 0;
  for (const auto& d : out) {
    if (std::isnan(d.histogram[0])) {
      ++nan_points;
      for (float v : d.histogram) EXPECT_TRUE(std::isnan(v));
    } else {
      ++finite_points;
    }
  }
  EXPECT_GT(nan_points, 0u);
  EXPECT_GT(finite_points, 0u);
}

}  // namespace
}  // namespace pcl_spinrec
