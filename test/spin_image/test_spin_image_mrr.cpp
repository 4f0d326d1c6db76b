// SpinImageMRR through PCL calls: every instantiated combination, bad configuration, NaN
// descriptors, organized clouds, search surface != input, MRR vs plain output.
#include <gtest/gtest.h>
#include <pcl/search/kdtree.h>

#include <cmath>
#include <limits>

#include "pcl_spinrec/core/haar.h"
#include "pcl_spinrec/features/spin_image_mrr.h"
#include "support/typed_test_names.h"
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

template <typename In, typename N, typename Out>
struct Combo {
  using PointIn = In;
  using PointN = N;
  using PointOut = Out;
};

template <typename C>
class EveryInstantiation : public ::testing::Test {};

using Combos = ::testing::Types<Combo<pcl::PointXYZ, pcl::Normal, SpinImageMRR256>,
                                Combo<pcl::PointXYZ, pcl::Normal, SpinImageMRR64>,
                                Combo<pcl::PointXYZ, pcl::Normal, SpinImage153>,
                                Combo<pcl::PointXYZ, pcl::PointNormal, SpinImageMRR256>,
                                Combo<pcl::PointXYZ, pcl::PointNormal, SpinImageMRR64>,
                                Combo<pcl::PointXYZ, pcl::PointNormal, SpinImage153>,
                                Combo<pcl::PointNormal, pcl::Normal, SpinImageMRR256>,
                                Combo<pcl::PointNormal, pcl::Normal, SpinImageMRR64>,
                                Combo<pcl::PointNormal, pcl::Normal, SpinImage153>,
                                Combo<pcl::PointNormal, pcl::PointNormal, SpinImageMRR256>,
                                Combo<pcl::PointNormal, pcl::PointNormal, SpinImageMRR64>,
                                Combo<pcl::PointNormal, pcl::PointNormal, SpinImage153>,
                                Combo<pcl::PointXYZRGBNormal, pcl::Normal, SpinImageMRR256>,
                                Combo<pcl::PointXYZRGBNormal, pcl::Normal, SpinImageMRR64>,
                                Combo<pcl::PointXYZRGBNormal, pcl::Normal, SpinImage153>,
                                Combo<pcl::PointXYZRGBNormal, pcl::PointNormal, SpinImageMRR256>,
                                Combo<pcl::PointXYZRGBNormal, pcl::PointNormal, SpinImageMRR64>,
                                Combo<pcl::PointXYZRGBNormal, pcl::PointNormal, SpinImage153>>;
TYPED_TEST_SUITE(EveryInstantiation, Combos, pcl_spinrec::test::TypeIndexNames);

TYPED_TEST(EveryInstantiation, ComputesFiniteDescriptorsAndMatchesTheCore) {
  using In = typename TypeParam::PointIn;
  using N = typename TypeParam::PointN;
  using Out = typename TypeParam::PointOut;
  const test::OrientedPoints s = test::bumpySurface(24, 0.02f, 0.05f);
  SpinImageMRR<In, N, Out> est;
  est.setInputCloud(makeCloud<In>(s));
  est.setInputNormals(makeCloud<N>(s));
  est.setBinSize(0.02f);
  est.setNumberOfThreads(2);
  pcl::IndicesPtr keypoints(new pcl::Indices{100, 300, 290});
  est.setIndices(keypoints);
  pcl::PointCloud<Out> out;
  est.compute(out);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_TRUE(out.is_dense);
  const SpinImageParams params = est.getResolvedParams();
  EXPECT_EQ(params.descriptorSize(), Out::descriptorSize());
  std::vector<Eigen::Vector3f> keys, key_normals;
  for (int i : *keypoints) {
    keys.push_back(s.points[i]);
    key_normals.push_back(s.normals[i]);
  }
  const SpinImageBatchResult core =
      computeSpinImages(s.points, s.normals, keys, key_normals, params);
  ASSERT_TRUE(core.ok);
  for (std::size_t i = 0; i < 3; ++i)
    for (int k = 0; k < Out::descriptorSize(); ++k)
      EXPECT_EQ(out[i].histogram[k], core.descriptors[i * Out::descriptorSize() + k]);
}

using Johnson256 = SpinImageMRR<pcl::PointXYZ, pcl::Normal, SpinImageMRR256>;

struct Fixture {
  test::OrientedPoints s = test::bumpySurface(30, 0.02f, 0.05f);
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud = makeCloud<pcl::PointXYZ>(s);
  pcl::PointCloud<pcl::Normal>::Ptr normals = makeCloud<pcl::Normal>(s);
};

TEST(SpinImageMRRAdapter, DefaultsFollowTheOutputType) {
  Johnson256 johnson;
  EXPECT_EQ(johnson.getLayout(), SpinImageLayout::kJohnson);
  EXPECT_EQ(johnson.getImageWidth(), 16);
  EXPECT_TRUE(johnson.getStoreMrr());
  SpinImageMRR<pcl::PointXYZ, pcl::Normal, SpinImage153> pcl_like;
  EXPECT_EQ(pcl_like.getLayout(), SpinImageLayout::kPcl);
  EXPECT_EQ(pcl_like.getImageWidth(), 8);
  EXPECT_EQ(pcl_like.getClassName(), "SpinImageMRR");
}

TEST(SpinImageMRRAdapter, MrrIsTheHaarTransformOfThePlainImage) {
  Fixture f;
  Johnson256 est;
  est.setInputCloud(f.cloud);
  est.setInputNormals(f.normals);
  est.setBinSize(0.02f);
  pcl::PointCloud<SpinImageMRR256> mrr, plain;
  est.compute(mrr);
  est.setStoreMrr(false);
  est.compute(plain);
  ASSERT_EQ(mrr.size(), plain.size());
  for (std::size_t i = 0; i < mrr.size(); i += 37) {
    std::vector<float> expected(plain[i].histogram, plain[i].histogram + 256);
    ASSERT_TRUE(haarForward2D(expected.data(), 16));
    for (int k = 0; k < 256; ++k) EXPECT_FLOAT_EQ(mrr[i].histogram[k], expected[k]);
  }
}

TEST(SpinImageMRRAdapter, DerivesTheBinSize) {
  Fixture f;
  Johnson256 est;
  est.setInputCloud(f.cloud);
  est.setInputNormals(f.normals);
  pcl::PointCloud<SpinImageMRR256> out;
  est.compute(out);  // no bin size, no radius: the sampling interval (0.02 in x/y)
  ASSERT_EQ(out.size(), f.cloud->size());
  EXPECT_NEAR(est.getResolvedParams().bin_size, 0.02, 2e-3);
  est.setRadiusSearch(0.5);  // PCL semantics: b from r
  est.compute(out);
  EXPECT_NEAR(est.getResolvedParams().bin_size, 0.5 / (16 * std::sqrt(1.25)), 1e-6);
  EXPECT_DOUBLE_EQ(est.getResolvedRadius(), 0.5);
}

TEST(SpinImageMRRAdapter, BadConfigurationGivesEmptyOutput) {
  Fixture f;
  auto expectEmpty = [&](Johnson256& est) {
    pcl::PointCloud<SpinImageMRR256> out;
    out.resize(5);
    est.compute(out);
    EXPECT_TRUE(out.empty());
    EXPECT_EQ(out.width, 0u);
  };
  {
    Johnson256 est;  // no normals
    est.setInputCloud(f.cloud);
    est.setBinSize(0.02f);
    expectEmpty(est);
  }
  {
    Johnson256 est;
    est.setInputCloud(f.cloud);
    est.setInputNormals(f.normals);
    est.setBinSize(-1.f);
    expectEmpty(est);
    est.setBinSize(0.02f);
    est.setImageWidth(8);  // 64 values into a 256-value type
    expectEmpty(est);
    est.setImageWidth(16);
    est.setKSearch(10);
    expectEmpty(est);
    est.setKSearch(0);
    est.setRadiusSearch(0.1);  // lattice needs 16 * 0.02 * sqrt(1.25) = 0.358
    expectEmpty(est);
    est.setRadiusSearch(0);
    pcl::PointCloud<pcl::Normal>::Ptr fewer(new pcl::PointCloud<pcl::Normal>(*f.normals));
    fewer->resize(10);
    est.setInputNormals(fewer);
    expectEmpty(est);
    est.setInputNormals(f.normals);
    pcl::PointCloud<SpinImageMRR256> out;
    est.compute(out);  // and it recovers
    EXPECT_EQ(out.size(), f.cloud->size());
  }
  {
    Johnson256 est;  // surface != input and no way to get origin normals
    est.setInputCloud(f.cloud);
    pcl::PointCloud<pcl::PointXYZ>::Ptr surface(new pcl::PointCloud<pcl::PointXYZ>(*f.cloud));
    est.setSearchSurface(surface);
    est.setInputNormals(f.normals);
    est.setBinSize(0.02f);
    expectEmpty(est);
  }
}

// Fuzz regression (test/fuzz/regressions/fuzz_spin_image/out_of_range_index): setIndices with
// an index outside the input cloud was used as is (a read past the end of the cloud). Refused
// like every bad configuration: PCL_ERROR and an empty output.
TEST(SpinImageMRRAdapter, OutOfRangeIndicesGiveEmptyOutput) {
  const Fixture f;
  for (int bad : {-1, static_cast<int>(f.cloud->size()), static_cast<int>(f.cloud->size()) + 5}) {
    Johnson256 est;
    est.setInputCloud(f.cloud);
    est.setInputNormals(f.normals);
    est.setBinSize(0.02f);
    est.setIndices(pcl::IndicesPtr(new pcl::Indices{0, bad}));
    pcl::PointCloud<SpinImageMRR256> out;
    est.compute(out);
    EXPECT_TRUE(out.empty()) << "index " << bad;
  }
}

TEST(SpinImageMRRAdapter, NonFiniteKeypointsAndSparseSupportGiveNaN) {
  Fixture f;
  (*f.normals)[5].normal_x = std::numeric_limits<float>::quiet_NaN();
  (*f.cloud)[9].x = std::numeric_limits<float>::quiet_NaN();
  (*f.cloud)[9].y = std::numeric_limits<float>::quiet_NaN();
  (*f.cloud)[9].z = std::numeric_limits<float>::quiet_NaN();
  f.cloud->is_dense = false;
  f.cloud->push_back(pcl::PointXYZ(10.f, 10.f, 10.f));  // isolated
  f.normals->push_back(pcl::Normal(0.f, 0.f, 1.f));
  Johnson256 est;
  est.setInputCloud(f.cloud);
  est.setInputNormals(f.normals);
  est.setBinSize(0.02f);
  est.setMinPointCountInNeighbourhood(10);
  pcl::PointCloud<SpinImageMRR256> out;
  est.compute(out);
  ASSERT_EQ(out.size(), f.cloud->size());
  EXPECT_FALSE(out.is_dense);
  for (std::size_t i : {std::size_t{5}, std::size_t{9}, f.cloud->size() - 1})
    for (float v : out[i].histogram) EXPECT_TRUE(std::isnan(v)) << i;
  for (float v : out[100].histogram) EXPECT_TRUE(std::isfinite(v));
}

TEST(SpinImageMRRAdapter, OrganizedCloudAndThreadCountDoNotChangeResults) {
  Fixture f;
  pcl::PointCloud<pcl::PointXYZ>::Ptr organized(new pcl::PointCloud<pcl::PointXYZ>(*f.cloud));
  organized->width = 30;
  organized->height = 30;
  Johnson256 est;
  est.setInputCloud(organized);
  est.setInputNormals(f.normals);
  est.setBinSize(0.02f);
  est.setNumberOfThreads(1);
  pcl::PointCloud<SpinImageMRR256> a, b, c;
  est.compute(a);
  EXPECT_EQ(a.width, 30u);
  EXPECT_EQ(a.height, 30u);
  est.setNumberOfThreads(2);
  est.compute(b);
  est.setSearchMethod(
      pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
  est.compute(c);
  ASSERT_EQ(a.size(), 900u);
  ASSERT_EQ(c.size(), 900u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (int k = 0; k < 256; ++k) {
      EXPECT_EQ(a[i].histogram[k], b[i].histogram[k]);
      // KdTree neighbours come in another order: sums agree to rounding.
      EXPECT_NEAR(a[i].histogram[k], c[i].histogram[k], 1e-4f);
    }
  }
}

TEST(SpinImageMRRAdapter, SearchSurfaceDifferentFromInput) {
  Fixture f;
  pcl::IndicesPtr keypoints(new pcl::Indices{10, 400, 777});
  Johnson256 full;
  full.setInputCloud(f.cloud);
  full.setIndices(keypoints);
  full.setInputNormals(f.normals);
  full.setBinSize(0.02f);
  pcl::PointCloud<SpinImageMRR256> expected;
  full.compute(expected);

  pcl::PointCloud<pcl::PointXYZ>::Ptr keys(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::PointCloud<pcl::Normal>::Ptr key_normals(new pcl::PointCloud<pcl::Normal>);
  pcl::PointCloud<pcl::PointNormal>::Ptr keys_with_normals(new pcl::PointCloud<pcl::PointNormal>);
  for (int i : *keypoints) {
    keys->push_back((*f.cloud)[i]);
    key_normals->push_back((*f.normals)[i]);
    pcl::PointNormal pn;
    pn.getVector3fMap() = f.s.points[i];
    pn.getNormalVector3fMap() = f.s.normals[i];
    keys_with_normals->push_back(pn);
  }
  Johnson256 est;  // origin normals given explicitly
  est.setInputCloud(keys);
  est.setInputOriginNormals(key_normals);
  est.setSearchSurface(f.cloud);
  est.setInputNormals(f.normals);
  est.setBinSize(0.02f);
  pcl::PointCloud<SpinImageMRR256> out;
  est.compute(out);
  SpinImageMRR<pcl::PointNormal, pcl::Normal, SpinImageMRR256> own;  // normals in the points
  own.setInputCloud(keys_with_normals);
  own.setSearchSurface(makeCloud<pcl::PointNormal>(f.s));
  own.setInputNormals(f.normals);
  own.setBinSize(0.02f);
  pcl::PointCloud<SpinImageMRR256> out_own;
  own.compute(out_own);
  ASSERT_EQ(out.size(), 3u);
  ASSERT_EQ(out_own.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    for (int k = 0; k < 256; ++k) {
      EXPECT_EQ(out[i].histogram[k], expected[i].histogram[k]);
      EXPECT_EQ(out_own[i].histogram[k], expected[i].histogram[k]);
    }
  }
}

}  // namespace
}  // namespace pcl_spinrec
