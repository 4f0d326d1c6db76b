// The chef in the UWA laser scan rs1 (issue 6 quality target): no ground truth, so the pose is
// compared with the one PCL's alignment_prerejective tutorial pipeline (FPFH +
// SampleConsensusPrerejective, its parameters) finds in the same run.
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/kdtree/kdtree_flann.h>

#include <cmath>

#include "pcl_spinrec/core/recognition.h"
#include "pcl_spinrec/recognition/recognizer.h"
#include "peers/pcl_peers.h"
#include "support/test_data.h"

namespace pcl_spinrec {
namespace {

using Cloud = pcl::PointCloud<pcl::PointNormal>;

// alignment_prerejective.rst with its own parameters (chef.pcd is its data): the shared peer
// of the benchmarks (bench/peers/pcl_peers.h).
Eigen::Matrix4f pclPrerejectivePose(const Cloud::Ptr& object, const Cloud::Ptr& scene) {
  const peers::PeerResult r =
      peers::prerejective(object, scene, Eigen::Vector3f::Zero(), 0, peers::PrerejectiveParams{});
  EXPECT_EQ(r.instances.size(), 1u);  // converged
  return r.instances.empty() ? Eigen::Matrix4f::Identity() : r.instances.front().T_scene_model;
}

// Fraction of the model's points within `radius` of the scene under pose T.
double fractionWithin(const Cloud& model, const Cloud::Ptr& scene, const Eigen::Matrix4f& T,
                      float radius) {
  pcl::KdTreeFLANN<pcl::PointNormal> tree;
  tree.setInputCloud(scene);
  std::vector<int> k(1);
  std::vector<float> d2(1);
  int near = 0;
  for (const auto& p : model) {
    pcl::PointNormal q;
    q.getVector3fMap() = T.topLeftCorner<3, 3>() * p.getVector3fMap() + T.topRightCorner<3, 1>();
    near += tree.nearestKSearch(q, 1, k, d2) == 1 && d2[0] <= radius * radius;
  }
  return static_cast<double>(near) / static_cast<double>(model.size());
}

// RMS displacement of the model's points between two poses (input units).
double rmsDisplacement(const Cloud& model, const Eigen::Matrix4f& a, const Eigen::Matrix4f& b) {
  double sum = 0.0;
  for (const auto& p : model) {
    const Eigen::Vector4f h(p.x, p.y, p.z, 1.f);
    sum += ((a * h) - (b * h)).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(model.size()));
}

TEST(RecognizerChef, AgreesWithPclsPrerejectivePoseInRs1) {
  PCL_SPINREC_REQUIRE_DATA("pcl/chef.pcd");
  PCL_SPINREC_REQUIRE_DATA("pcl/rs1.pcd");
  Cloud::Ptr chef(new Cloud), rs1(new Cloud);
  ASSERT_EQ(pcl::io::loadPCDFile(test::dataPath("pcl/chef.pcd"), *chef), 0);
  ASSERT_EQ(pcl::io::loadPCDFile(test::dataPath("pcl/rs1.pcd"), *rs1), 0);
  const Eigen::Matrix4f reference = pclPrerejectivePose(chef, rs1);

  SurfaceInput model, scene;
  std::string error;
  ASSERT_TRUE(loadSurface(test::dataPath("pcl/chef.pcd"), model, &error)) << error;
  ASSERT_TRUE(loadSurface(test::dataPath("pcl/rs1.pcd"), scene, &error)) << error;
  Recognizer recognizer;
  recognizer.setModel(model);
  recognizer.setScene(scene);
  const RecognizerResult r = recognizer.recognize();
  ASSERT_TRUE(r.ok) << r.reason;
  ASSERT_FALSE(r.instances.empty()) << r.reason;
  const Eigen::Matrix4f ours = r.instances.front().T_scene_model;
  const double dt = rmsDisplacement(*chef, ours, reference);
  const double dr = rotationDifferenceDeg(ours, reference);
  const double f_ours = fractionWithin(*chef, rs1, ours, 0.003f);
  const double f_pcl = fractionWithin(*chef, rs1, reference, 0.003f);
  std::printf(
      "chef in rs1: %zu instance(s); best vs PCL prerejective: model points %.2f mm apart (RMS), "
      "%.2f deg; "
      "model within 3 mm: ours %.1f%%, PCL %.1f%%\n",
      r.instances.size(), 1000.0 * dt, dr, 100.0 * f_ours, 100.0 * f_pcl);
  EXPECT_LE(dt, 0.005);  // the agreement bound (RMS over the model's points)
  EXPECT_GE(f_ours, f_pcl - 0.01);
}

}  // namespace
}  // namespace pcl_spinrec
