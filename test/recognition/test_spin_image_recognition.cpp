// SpinImageCorrespondenceEstimation and SpinImageRecognition (pcl::Registration) on a synthetic
// scene: a bumpy closed surface placed with a known pose on a floor, both resampled with
// FastMarchingResampler (issue 6, items 1 and 5).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

#include "pcl_spinrec/core/recognition.h"
#include "pcl_spinrec/features/spin_image_mrr.h"
#include "pcl_spinrec/filters/fast_marching_resampler.h"
#include "pcl_spinrec/recognition/spin_image_correspondence_estimation.h"
#include "pcl_spinrec/recognition/spin_image_recognition.h"
#include "support/meshes.h"

namespace pcl_spinrec {
namespace {

using Cloud = pcl::PointCloud<pcl::PointNormal>;
using Features = pcl::PointCloud<SpinImageMRR256>;
constexpr float kD = 0.008f;  // sampling interval (m)

TriangleMesh bumpyObject() {
  TriangleMesh mesh = test::makeIcosphere(0.1f, 4);
  for (auto& p : mesh.mutableVertices()) {
    const Eigen::Vector3f u = p.normalized();
    p = u * 0.1f * (1.f + 0.3f * std::sin(3.f * u.x()) * std::cos(2.f * u.y()) + 0.1f * u.z());
  }
  mesh.computeVertexNormals();
  mesh.orientOutward();
  return mesh;
}

Cloud::Ptr resample(const TriangleMesh& mesh) {
  FastMarchingResampler<pcl::PointNormal> resampler;
  resampler.setInputMesh(std::make_shared<const TriangleMesh>(mesh));
  resampler.setSamplingInterval(kD);
  Cloud::Ptr out(new Cloud);
  resampler.filter(*out);
  return out;
}

struct Scene {
  Cloud::Ptr model, scene;
  Eigen::Matrix4f truth = Eigen::Matrix4f::Identity();
};

const Scene& syntheticScene() {
  static const Scene scene = [] {
    Scene s;
    const TriangleMesh object = bumpyObject();
    s.truth.topLeftCorner<3, 3>() =
        Eigen::AngleAxisf(0.9f, Eigen::Vector3f(0.3f, -1.f, 0.5f).normalized()).toRotationMatrix();
    s.truth.topRightCorner<3, 1>() = Eigen::Vector3f(0.4f, -0.25f, 0.2f);
    s.model = resample(object);
    std::vector<Eigen::Vector3f> moved;
    for (const auto& p : object.vertices())
      moved.push_back(s.truth.topLeftCorner<3, 3>() * p + s.truth.topRightCorner<3, 1>());
    TriangleMesh placed(moved, object.triangles());
    placed.computeVertexNormals();
    placed.orientOutward();
    s.scene = resample(placed);
    // A floor under the object: planar clutter the spin images must not match.
    TriangleMesh floor = test::makeGridMesh(61, 61, 0.01f);
    float zmin = std::numeric_limits<float>::max();
    for (const auto& p : moved) zmin = std::min(zmin, p.z());
    for (auto& p : floor.mutableVertices()) p += Eigen::Vector3f(0.1f, -0.55f, zmin - 0.01f);
    floor.computeVertexNormals();
    *s.scene += *resample(floor);
    return s;
  }();
  return scene;
}

Features::Ptr spinImages(const Cloud::Ptr& cloud) {
  SpinImageMRR<pcl::PointNormal, pcl::PointNormal, SpinImageMRR256> est;
  est.setInputCloud(cloud);
  est.setInputNormals(cloud);
  est.setBinSize(kD);
  est.setSupportAngleDegrees(100.f);
  est.setMinPointCountInNeighbourhood(8);
  Features::Ptr out(new Features);
  est.compute(*out);
  return out;
}

// Fraction of correspondences whose scene point lies within 2 d of the true image of the model
// point.
double correctFraction(const pcl::Correspondences& corrs, const Scene& s) {
  if (corrs.empty()) return 0.0;
  int good = 0;
  for (const auto& c : corrs) {
    const Eigen::Vector3f m = (*s.model)[static_cast<std::size_t>(c.index_query)].getVector3fMap();
    const Eigen::Vector3f q = (*s.scene)[static_cast<std::size_t>(c.index_match)].getVector3fMap();
    const Eigen::Vector3f tm = s.truth.topLeftCorner<3, 3>() * m + s.truth.topRightCorner<3, 1>();
    good += (tm - q).norm() < 2.f * kD;
  }
  return static_cast<double>(good) / static_cast<double>(corrs.size());
}

TEST(SpinImageCorrespondenceEstimation, MatchesPointsToTheirTrueImages) {
  const Scene& s = syntheticScene();
  ASSERT_GT(s.model->size(), 500u);
  const Features::Ptr mf = spinImages(s.model), sf = spinImages(s.scene);
  SpinImageCorrespondenceEstimation<SpinImageMRR256> est;
  est.setInputSource(mf);
  est.setInputTarget(sf);
  pcl::Correspondences corrs;
  ASSERT_TRUE(est.determineCorrespondences(corrs)) << est.getReason();
  ASSERT_GE(corrs.size(), 50u) << est.getReason();
  EXPECT_GT(est.getStatistics().lambda, 0.f);
  for (std::size_t k = 1; k < corrs.size(); ++k)
    EXPECT_LE(corrs[k - 1].distance, corrs[k].distance);
  // Most correspondences are right (the floor and the object's look-alike patches are the rest).
  EXPECT_GT(correctFraction(corrs, s), 0.5);
}

TEST(SpinImageCorrespondenceEstimation, ExplainsMissingOrUnusableInput) {
  SpinImageCorrespondenceEstimation<SpinImageMRR256> est;
  pcl::Correspondences corrs;
  EXPECT_FALSE(est.determineCorrespondences(corrs));
  EXPECT_FALSE(est.getReason().empty());
  Features::Ptr nan(new Features);
  nan->resize(20);
  for (auto& f : *nan) std::fill_n(f.histogram, 256, std::numeric_limits<float>::quiet_NaN());
  est.setInputSource(nan);
  est.setInputTarget(nan);
  EXPECT_TRUE(est.determineCorrespondences(corrs));
  EXPECT_TRUE(corrs.empty());
  EXPECT_NE(est.getReason().find("usable"), std::string::npos) << est.getReason();
}

TEST(SpinImageRecognition, AlignsTheModelIntoTheScene) {
  const Scene& s = syntheticScene();
  SpinImageRecognition<pcl::PointNormal, pcl::PointNormal> rec;
  rec.setInputSource(s.model);
  rec.setInputTarget(s.scene);
  rec.setSamplingInterval(kD);
  Cloud aligned;
  rec.align(aligned);
  ASSERT_TRUE(rec.hasConverged()) << rec.getReason();
  const Eigen::Matrix4f T = rec.getFinalTransformation();
  EXPECT_LT(translationDifference(T, s.truth), kD);
  EXPECT_LT(rotationDifferenceDeg(T, s.truth), 2.0);
  ASSERT_EQ(rec.getInstances().size(), 1u);
  EXPECT_GE(rec.getInstances().front().correspondences.size(), 3u);
  EXPECT_GT(rec.getInstances().front().score, 0.3f);
  ASSERT_EQ(aligned.size(), s.model->size());
  // The output is the source moved by the pose: it lies on the scene.
  EXPECT_LT(rec.getFitnessScore(), kD * kD);
}

TEST(SpinImageRecognition, RefinementEndsWithTheRecognizersLastStage) {
  // The same matching with and without refinement: the refined instance starts from the
  // verified pose, ICP converges and keeps it on the truth (the model and the scene are the
  // same surface resampled, so the verified pose is already within 0.01 deg), and the
  // surface-continuation test is measured.
  const Scene& s = syntheticScene();
  SpinImageRecognition<pcl::PointNormal, pcl::PointNormal> plain, refined;
  for (auto* rec : {&plain, &refined}) {
    rec->setInputSource(s.model);
    rec->setInputTarget(s.scene);
    rec->setSamplingInterval(kD);
  }
  refined.setRefinement(true);
  Cloud aligned;
  plain.align(aligned);
  refined.align(aligned);
  ASSERT_TRUE(plain.hasConverged()) << plain.getReason();
  ASSERT_TRUE(refined.hasConverged()) << refined.getReason();
  EXPECT_TRUE(plain.getRefinedInstances().empty());
  ASSERT_EQ(refined.getRefinedInstances().size(), 1u);
  ASSERT_EQ(refined.getInstances().size(), 1u);
  const RefinedInstance& r = refined.getRefinedInstances().front();
  EXPECT_EQ(r.T_before_icp, plain.getFinalTransformation());
  EXPECT_TRUE(r.icp_converged);
  EXPECT_EQ(refined.getFinalTransformation(), r.T_scene_model);
  EXPECT_GE(r.surface_continuation, 0.f);  // measured: the test ran
  const double before = translationDifference(plain.getFinalTransformation(), s.truth);
  const double after = translationDifference(r.T_scene_model, s.truth);
  std::printf("translation error: verified %.3g m, refined %.3g m; rotation %.3g -> %.3g deg\n",
              before, after, rotationDifferenceDeg(plain.getFinalTransformation(), s.truth),
              rotationDifferenceDeg(r.T_scene_model, s.truth));
  EXPECT_LT(after, 0.1 * kD);
  EXPECT_LT(rotationDifferenceDeg(r.T_scene_model, s.truth), 0.5);
  // The instance keeps the correspondences of the verified one it came from.
  EXPECT_EQ(refined.getInstances().front().correspondences.size(),
            plain.getInstances().front().correspondences.size());
  EXPECT_EQ(refined.getInstances().front().inliers, r.inliers);
}

TEST(SpinImageRecognition, UsesPrecomputedSpinImageMRRFeatures) {
  const Scene& s = syntheticScene();
  SpinImageRecognition<pcl::PointNormal, pcl::PointNormal> rec;
  rec.setInputSource(s.model);
  rec.setInputTarget(s.scene);
  rec.setSamplingInterval(kD);
  rec.setSourceFeatures(spinImages(s.model));
  rec.setTargetFeatures(spinImages(s.scene));
  Cloud aligned;
  rec.align(aligned);
  ASSERT_TRUE(rec.hasConverged()) << rec.getReason();
  EXPECT_LT(translationDifference(rec.getFinalTransformation(), s.truth), kD);
  EXPECT_LT(rotationDifferenceDeg(rec.getFinalTransformation(), s.truth), 2.0);
  // Features that do not belong to the clouds are refused.
  Features::Ptr wrong(new Features);
  wrong->resize(3);
  rec.setTargetFeatures(wrong);
  rec.align(aligned);
  EXPECT_FALSE(rec.hasConverged());
  EXPECT_NE(rec.getReason().find("do not match"), std::string::npos) << rec.getReason();
}

TEST(SpinImageRecognition, NoInstanceInASceneWithoutTheObject) {
  const Scene& s = syntheticScene();
  TriangleMesh floor = test::makeGridMesh(41, 41, 0.01f);
  floor.computeVertexNormals();
  SpinImageRecognition<pcl::PointNormal, pcl::PointNormal> rec;
  rec.setInputSource(s.model);
  rec.setInputTarget(resample(floor));
  rec.setSamplingInterval(kD);
  Cloud aligned;
  rec.align(aligned);
  EXPECT_FALSE(rec.hasConverged());
  EXPECT_TRUE(rec.getInstances().empty());
  EXPECT_FALSE(rec.getReason().empty());
  // Too small a target: a reason, no crash.
  Cloud::Ptr tiny(new Cloud);
  tiny->resize(2);
  rec.setInputTarget(tiny);
  rec.align(aligned);
  EXPECT_FALSE(rec.hasConverged());
  EXPECT_NE(rec.getReason().find("fewer than 3"), std::string::npos) << rec.getReason();
}

}  // namespace
}  // namespace pcl_spinrec
