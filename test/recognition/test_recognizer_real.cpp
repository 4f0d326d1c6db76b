// Recognition on real data with ground truth (issue 6): the PCL milk carton scene.
#include <gtest/gtest.h>

#include <cmath>

#include "pcl_spinrec/core/recognition.h"
#include "pcl_spinrec/recognition/recognizer.h"
#include "support/test_data.h"

namespace pcl_spinrec {
namespace {

TEST(RecognizerReal, FindsTheMilkCartonOnceAtIdentity) {
  PCL_SPINREC_REQUIRE_DATA("pcl/milk.pcd");
  PCL_SPINREC_REQUIRE_DATA("pcl/milk_cartoon_all_small_clorox.pcd");
  SurfaceInput model, scene;
  std::string error;
  ASSERT_TRUE(loadSurface(test::dataPath("pcl/milk.pcd"), model, &error)) << error;
  ASSERT_TRUE(loadSurface(test::dataPath("pcl/milk_cartoon_all_small_clorox.pcd"), scene, &error))
      << error;
  EXPECT_FALSE(model.isMesh());  // unorganized cloud: normals by PCA, Poisson-disk samples
  EXPECT_TRUE(scene.isMesh());   // organized 640x480 grid: triangulated, fast marching
  Recognizer recognizer;
  recognizer.setModel(model);
  recognizer.setScene(scene);
  const RecognizerResult r = recognizer.recognize();
  ASSERT_TRUE(r.ok) << r.reason;
  ASSERT_EQ(r.instances.size(), 1u) << r.reason;
  const Eigen::Matrix4f truth = Eigen::Matrix4f::Identity();
  const auto& inst = r.instances.front();
  EXPECT_LE(translationDifference(inst.T_scene_model, truth), 0.002);
  EXPECT_LE(rotationDifferenceDeg(inst.T_scene_model, truth), 1.0);
  std::printf("milk: %.2f mm, %.3f deg; score %.3f, inliers %d, rms %.2f mm\n",
              1000.0 * translationDifference(inst.T_scene_model, truth),
              rotationDifferenceDeg(inst.T_scene_model, truth), inst.score, inst.inliers,
              1000.0 * inst.rms);
  for (const auto& t : r.timings) std::printf("%s: %.3f s\n", t.stage.c_str(), t.seconds);
  std::printf("d=%g model samples %zu scene samples %zu images %zu/%zu corr %zu groups %zu\n",
              r.pipeline.sampling_interval, r.pipeline.model_samples.size(),
              r.pipeline.scene_samples.size(), r.pipeline.model_images, r.pipeline.scene_images,
              r.pipeline.recognition.correspondences, r.pipeline.recognition.groups);
}

// Fuzz regression (test/fuzz/regressions/fuzz_recognizer/normal_k_negative): a cloud without
// normals and normal_k <= 0 reached PCL's k-search as a huge count, and std::length_error
// escaped from surfaceFromCloud(). Refused by name; k = 3 still works.
TEST(RecognizerReal, SurfaceFromCloudRefusesNormalKBelowThree) {
  pcl::PointCloud<pcl::PointNormal> cloud;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      pcl::PointNormal p;
      p.x = 0.01f * i;
      p.y = 0.01f * j;
      p.z = 0.001f * i * j;
      cloud.push_back(p);
    }
  for (int k : {-1, 0, 2}) {
    SurfaceInput surface;
    std::string error;
    EXPECT_FALSE(surfaceFromCloud(cloud, false, surface, &error, k)) << k;
    EXPECT_NE(error.find("normal_k"), std::string::npos) << error;
  }
  SurfaceInput surface;
  std::string error;
  EXPECT_TRUE(surfaceFromCloud(cloud, false, surface, &error, 3)) << error;
}

}  // namespace
}  // namespace pcl_spinrec
