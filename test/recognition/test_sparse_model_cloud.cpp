// A model given as a cloud sparser than the sampling interval d (RecognizerParams::
// sparse_model_min_neighbors): its surface is reconstructed before sampling, and the object is
// found; a cloud that covers its surface at d is sampled as it is.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "pcl_spinrec/core/pipeline.h"
#include "pcl_spinrec/core/recognition.h"
#include "pcl_spinrec/core/resource_guard.h"
#include "pcl_spinrec/recognition/recognizer.h"
#include "pcl_spinrec/simulation/procedural_models.h"

namespace pcl_spinrec {
namespace {

// The jig's surface as a cloud of uniform samples at `spacing`, outward normals.
SurfaceInput jigCloud(const TriangleMesh& jig, float spacing) {
  std::string why;
  const SurfaceSamples s = sampleMesh(jig, spacing, 0, 1, &why);
  EXPECT_FALSE(s.points.empty()) << why;
  SurfaceInput out;
  out.cloud.reset(new pcl::PointCloud<pcl::PointNormal>);
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    pcl::PointNormal p;
    p.getVector3fMap() = s.points[i];
    p.getNormalVector3fMap() = s.normals[i];
    out.cloud->push_back(p);
  }
  return out;
}

Eigen::Matrix4f somePose() {
  Eigen::Matrix4f T = Eigen::Matrix4f::Identity();
  T.topLeftCorner<3, 3>() =
      (Eigen::AngleAxisf(0.7f, Eigen::Vector3f(0.2f, 1.f, 0.4f).normalized())).toRotationMatrix();
  T.topRightCorner<3, 1>() = Eigen::Vector3f(0.3f, -0.1f, 1.2f);
  return T;
}

RecognizerParams jigParams(float d, int min_neighbors) {
  RecognizerParams params;
  params.pipeline.sampling_interval = d;
  params.execution.num_threads = 2;
  params.sparse_model_min_neighbors = min_neighbors;
  return params;
}

// The jig posed by T as the scene, its vertices moved by up to `noise` along each axis (seeded).
// `preparation_only`: cancelled at the first progress report after resampling, i.e. once the
// model preparation (reconstruction, roughness, extra averaging) is done and recorded.
RecognizerResult recognizeJig(const SurfaceInput& model, RecognizerParams params,
                              const Eigen::Matrix4f& T, const TriangleMesh& jig, float noise = 0.f,
                              bool preparation_only = false) {
  TriangleMesh scene_mesh = jig;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> jitter(-noise, noise);
  for (auto& v : scene_mesh.mutableVertices()) {
    v = T.topLeftCorner<3, 3>() * v + T.topRightCorner<3, 1>();
    if (noise > 0.f) v += Eigen::Vector3f(jitter(rng), jitter(rng), jitter(rng));
  }
  SurfaceInput scene;
  scene.mesh = TriangleMesh(scene_mesh.vertices(), scene_mesh.triangles());
  CancelFlag stop{false};
  if (preparation_only) params.execution.cancel = &stop;
  Recognizer recognizer(params);
  recognizer.setModel(model);
  recognizer.setScene(scene);
  if (preparation_only)
    recognizer.setProgressCallback([&](const std::string& stage, double) {
      if (stage != "resampling") stop = true;
    });
  return recognizer.recognize();
}

TEST(SparseModelCloud, IsReconstructedAndFound) {
  const TriangleMesh jig = makeJig();
  const float d = boundingExtent(jig.vertices()).norm() / 40.f;
  const Eigen::Matrix4f T = somePose();
  // Samples 2.2 d apart: no sample has another within 2 d.
  const RecognizerResult r = recognizeJig(jigCloud(jig, 2.2f * d), jigParams(d, 4), T, jig);
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_TRUE(r.model_reconstructed) << r.model_note;
  EXPECT_NE(r.model_note.find("pcl::Poisson"), std::string::npos) << r.model_note;
  // The reconstructed surface is sampled at d: about as many samples as the mesh gives.
  const std::size_t from_mesh = sampleMesh(jig, d, 0, 1).points.size();
  EXPECT_GT(r.pipeline.model_samples.size(), from_mesh / 2);
  ASSERT_FALSE(r.instances.empty()) << r.reason;
  const auto& inst = r.instances.front();
  std::printf("sparse jig cloud: %s; %zu model samples (mesh at d: %zu); %.2f mm, %.2f deg\n",
              r.model_note.c_str(), r.pipeline.model_samples.size(), from_mesh,
              1000.0 * translationDifference(inst.T_scene_model, T),
              rotationDifferenceDeg(inst.T_scene_model, T));
  EXPECT_LE(translationDifference(inst.T_scene_model, T), d);
  EXPECT_LE(rotationDifferenceDeg(inst.T_scene_model, T), 2.0);

  // 0 turns the reconstruction off: the cloud's own points are sampled.
  const RecognizerResult off = recognizeJig(jigCloud(jig, 2.2f * d), jigParams(d, 0), T, jig);
  ASSERT_TRUE(off.ok) << off.reason;
  EXPECT_FALSE(off.model_reconstructed);
  EXPECT_EQ(off.model_note.find("pcl::Poisson"), std::string::npos) << off.model_note;
}

TEST(SparseModelCloud, DenseCloudIsSampledAsGiven) {
  const TriangleMesh jig = makeJig();
  const float d = boundingExtent(jig.vertices()).norm() / 40.f;
  const Eigen::Matrix4f T = somePose();
  const SurfaceInput model = jigCloud(jig, 0.5f * d);
  const RecognizerParams params = jigParams(d, 4);
  const RecognizerResult r = recognizeJig(model, params, T, jig);
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_FALSE(r.model_reconstructed) << r.model_note;
  // The samples of the sparseness test are the model samples: the cloud's own Poisson-disk
  // samples at d with the run's seed.
  std::vector<Eigen::Vector3f> points, normals;
  for (const auto& q : *model.cloud) {
    points.push_back(q.getVector3fMap());
    normals.push_back(q.getNormalVector3fMap());
  }
  const SurfaceSamples expected = sampleCloud(points, normals, d, params.execution.seed);
  ASSERT_EQ(r.pipeline.model_samples.size(), expected.size());
  EXPECT_EQ(r.pipeline.model_samples.points.front(), expected.points.front());
  EXPECT_EQ(r.pipeline.model_samples.points.back(), expected.points.back());
  ASSERT_FALSE(r.instances.empty()) << r.reason;
  EXPECT_LE(translationDifference(r.instances.front().T_scene_model, T), d);
}

// RecognizerParams::max_extra_model_averaging: passes are added exactly while the model is
// smoother than model_roughness_ratio x the scan, and a noisy scan is the rougher.
TEST(ModelNormalAveraging, ExtraPassesFollowTheRoughnessRatio) {
  const TriangleMesh jig = makeJig();
  const float d = boundingExtent(jig.vertices()).norm() / 40.f;
  const Eigen::Matrix4f T = somePose();
  SurfaceInput model;
  model.mesh = jig;
  // Two runs stopped after the model preparation (the passes are what they test), one whole.
  const RecognizerResult clean = recognizeJig(model, jigParams(d, 4), T, jig, 0.f, true);
  ASSERT_TRUE(clean.cancelled) << clean.reason;
  const RecognizerResult noisy = recognizeJig(model, jigParams(d, 4), T, jig, 0.5f * d, true);
  ASSERT_TRUE(noisy.cancelled) << noisy.reason;
  std::printf("roughness: model %.2f deg, clean scan %.2f deg, noisy scan %.2f deg; %s\n",
              clean.model_roughness_deg, clean.scene_roughness_deg, noisy.scene_roughness_deg,
              noisy.model_note.c_str());
  EXPECT_GT(noisy.scene_roughness_deg, 1.2 * clean.scene_roughness_deg);
  const float ratio = RecognizerParams().model_roughness_ratio;
  for (const RecognizerResult* r : {&clean, &noisy}) {
    ASSERT_GE(r->model_roughness_deg, 0.0);
    EXPECT_EQ(r->extra_model_averaging > 0,
              r->model_roughness_deg < ratio * r->scene_roughness_deg);
  }
  // With the ratio at 1 the noisy scan (rougher than the model) triggers passes.
  ASSERT_LT(noisy.model_roughness_deg, noisy.scene_roughness_deg);
  RecognizerParams params = jigParams(d, 4);
  params.model_roughness_ratio = 1.f;
  const RecognizerResult r = recognizeJig(model, params, T, jig, 0.5f * d);
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_GT(r.extra_model_averaging, 0);
  EXPECT_LE(r.extra_model_averaging, params.max_extra_model_averaging);
  EXPECT_NE(r.model_note.find("more time"), std::string::npos) << r.model_note;
  ASSERT_FALSE(r.instances.empty()) << r.reason;
  EXPECT_LE(translationDifference(r.instances.front().T_scene_model, T), d);
}

TEST(SparseModelCloud, ThresholdOutOfRangeIsRefused) {
  RecognizerParams params;
  params.sparse_model_min_neighbors = -1;
  std::string why;
  EXPECT_FALSE(params.validate(&why));
  EXPECT_NE(why.find("sparse_model_min_neighbors"), std::string::npos) << why;
  params = RecognizerParams();
  params.max_extra_model_averaging = -1;
  EXPECT_FALSE(params.validate(&why));
  EXPECT_NE(why.find("max_extra_model_averaging"), std::string::npos) << why;
  params = RecognizerParams();
  params.model_roughness_ratio = 2.f;
  EXPECT_FALSE(params.validate(&why));
  EXPECT_NE(why.find("model_roughness_ratio"), std::string::npos) << why;
}

}  // namespace
}  // namespace pcl_spinrec
