// SpinImageConsistencyGrouping: the core grouping behind pcl::CorrespondenceGrouping (issue 6).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pcl_spinrec/core/recognition.h"
#include "pcl_spinrec/recognition/spin_image_consistency_grouping.h"
#include "support/meshes.h"

namespace pcl_spinrec {
namespace {

using Grouping = SpinImageConsistencyGrouping<pcl::PointXYZ, pcl::PointXYZ>;

struct Clouds {
  pcl::PointCloud<pcl::PointXYZ>::Ptr model{new pcl::PointCloud<pcl::PointXYZ>};
  pcl::PointCloud<pcl::PointXYZ>::Ptr scene{new pcl::PointCloud<pcl::PointXYZ>};
  pcl::PointCloud<pcl::Normal>::Ptr model_normals{new pcl::PointCloud<pcl::Normal>};
  pcl::PointCloud<pcl::Normal>::Ptr scene_normals{new pcl::PointCloud<pcl::Normal>};
};

// A bumpy closed surface (icosphere with direction-dependent radius) and its image under T.
Clouds makeClouds(const Eigen::Matrix4f& T) {
  TriangleMesh sphere = test::makeIcosphere(0.1f, 3);
  for (auto& p : sphere.mutableVertices()) {
    const Eigen::Vector3f u = p.normalized();
    p = u * 0.1f * (1.f + 0.25f * std::sin(3.f * u.x()) * std::cos(2.f * u.y()));
  }
  sphere.computeVertexNormals();
  Clouds c;
  const Eigen::Matrix3f R = T.topLeftCorner<3, 3>();
  for (std::size_t i = 0; i < sphere.numVertices(); ++i) {
    const Eigen::Vector3f p = sphere.vertices()[i], n = sphere.normals()[i];
    const Eigen::Vector3f q = R * p + T.topRightCorner<3, 1>(), m = R * n;
    c.model->push_back({p.x(), p.y(), p.z()});
    c.model_normals->push_back({n.x(), n.y(), n.z()});
    c.scene->push_back({q.x(), q.y(), q.z()});
    c.scene_normals->push_back({m.x(), m.y(), m.z()});
  }
  return c;
}

TEST(SpinImageConsistencyGrouping, RecoversThePoseThroughThePclInterface) {
  Eigen::Matrix4f T = Eigen::Matrix4f::Identity();
  T.topLeftCorner<3, 3>() =
      Eigen::AngleAxisf(0.7f, Eigen::Vector3f(1, 2, 3).normalized()).toRotationMatrix();
  T.topRightCorner<3, 1>() = Eigen::Vector3f(0.3f, -0.2f, 0.5f);
  const Clouds c = makeClouds(T);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> pick(0, static_cast<int>(c.model->size()) - 1);
  pcl::CorrespondencesPtr corrs(new pcl::Correspondences);
  for (int k = 0; k < 120; ++k) {
    const int m = pick(rng);
    corrs->emplace_back(m, k % 3 == 0 ? pick(rng) : m, 0.f);  // a third are (mostly) wrong
  }
  Grouping grouping;
  grouping.setInputCloud(c.model);
  grouping.setSceneCloud(c.scene);
  grouping.setModelNormals(c.model_normals);
  grouping.setSceneNormals(c.scene_normals);
  grouping.setModelSceneCorrespondences(corrs);
  grouping.setResolution(0.01f);
  Grouping::Transformations poses;
  std::vector<pcl::Correspondences> clusters;
  ASSERT_TRUE(grouping.recognize(poses, clusters)) << grouping.getReason();
  ASSERT_FALSE(poses.empty()) << grouping.getReason();
  ASSERT_EQ(poses.size(), clusters.size());
  EXPECT_LT(translationDifference(poses.front(), T), 1e-4);
  EXPECT_LT(rotationDifferenceDeg(poses.front(), T), 0.05);
  int wrong = 0;
  for (const auto& corr : clusters.front()) wrong += corr.index_query != corr.index_match;
  EXPECT_EQ(wrong, 0);
  EXPECT_GE(clusters.front().size(), 60u);
  // PCL's meaning of the characteristic scales (model / scene: 1 for a rigid pose); the RMS
  // residual of each cluster apart (exact correspondences: ~0).
  ASSERT_EQ(grouping.getCharacteristicScales().size(), clusters.size());
  for (const double scale : grouping.getCharacteristicScales()) EXPECT_EQ(scale, 1.0);
  ASSERT_EQ(grouping.getRmsErrors().size(), clusters.size());
  EXPECT_LT(grouping.getRmsErrors().front(), 1e-4);
  EXPECT_GE(grouping.getRmsErrors().front(), 0.0);
  // cluster() (the base-class entry point) gives the same groups.
  std::vector<pcl::Correspondences> again;
  grouping.cluster(again);
  ASSERT_EQ(again.size(), clusters.size());
  EXPECT_EQ(again.front().size(), clusters.front().size());
  EXPECT_EQ(grouping.getRmsErrors().size(), again.size());
  // The thread count reaches the grouping: one thread gives the same groups, a negative count
  // is refused with a reason naming it.
  grouping.setNumberOfThreads(1);
  EXPECT_EQ(grouping.getNumberOfThreads(), 1);
  Grouping::Transformations one_thread;
  std::vector<pcl::Correspondences> one_thread_clusters;
  ASSERT_TRUE(grouping.recognize(one_thread, one_thread_clusters)) << grouping.getReason();
  ASSERT_EQ(one_thread.size(), poses.size());
  EXPECT_TRUE(one_thread.front().isApprox(poses.front(), 0.f));
  EXPECT_EQ(one_thread_clusters.front().size(), clusters.front().size());
  grouping.setNumberOfThreads(-1);
  Grouping::Transformations refused;
  grouping.recognize(refused);
  EXPECT_TRUE(refused.empty());
  EXPECT_NE(grouping.getReason().find("num_threads"), std::string::npos) << grouping.getReason();
}

TEST(SpinImageConsistencyGrouping, MissingNormalsAndBadIndicesAreErrors) {
  const Clouds c = makeClouds(Eigen::Matrix4f::Identity());
  pcl::CorrespondencesPtr corrs(new pcl::Correspondences);
  corrs->emplace_back(0, 0, 0.f);
  Grouping grouping;
  grouping.setInputCloud(c.model);
  grouping.setSceneCloud(c.scene);
  grouping.setModelSceneCorrespondences(corrs);
  grouping.setResolution(0.01f);
  Grouping::Transformations poses;
  EXPECT_FALSE(grouping.recognize(poses));  // no normals
  EXPECT_FALSE(grouping.getReason().empty());
  grouping.setModelNormals(c.model_normals);
  grouping.setSceneNormals(c.scene_normals);
  corrs->emplace_back(0, static_cast<int>(c.scene->size()) + 5, 0.f);
  EXPECT_FALSE(grouping.recognize(poses));  // index outside the scene
  EXPECT_TRUE(poses.empty());
}

}  // namespace
}  // namespace pcl_spinrec
