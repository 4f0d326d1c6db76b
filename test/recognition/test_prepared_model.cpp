// The staged pipeline's prepared model (pcl_spinrec/core/stages.h): kept across scenes and
// saved to a file, it gives the same instances as a model prepared for every scene; a file that
// does not fit (truncated, damaged, other format version, model or parameters) is refused.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "pcl_spinrec/core/stages.h"
#include "pcl_spinrec/recognition/recognizer.h"
#include "pcl_spinrec/simulation/simulated_scene.h"

namespace pcl_spinrec {
namespace {

namespace fs = std::filesystem;

/// Simulated case 1 at a quarter of the angular resolution, scanned with `seed` and range noise
/// `noise` (metres; < 0: the preset's).
SimulatedScene caseOne(std::uint64_t seed, double noise = -1.0) {
  SimulationOptions options;
  options.seed = seed;
  options.resolution_factor = 0.25;
  options.noise_sigma = noise;
  SimulatedScene scene;
  std::string why;
  EXPECT_TRUE(simulatePreset("case1", options, scene, &why)) << why;
  return scene;
}

SurfaceInput meshSurface(const TriangleMesh& mesh, const std::optional<Eigen::Vector3f>& eye) {
  SurfaceInput s;
  s.mesh = mesh;
  s.viewpoint = eye;
  return s;
}

RecognizerParams testParams() {
  RecognizerParams p;
  p.execution.num_threads = 2;
  // One d for both scans (derived, it follows each scan's resolution, and a model prepared at
  // another d is prepared anew).
  p.pipeline.sampling_interval = 0.015f;
  // Extra model averaging whenever the model is smoother than the scan: the levels above 0 are
  // built for one scene and kept for the next.
  p.model_roughness_ratio = 1.f;
  return p;
}

void expectSame(const RecognizerResult& a, const RecognizerResult& b) {
  ASSERT_TRUE(a.ok) << a.reason;
  ASSERT_TRUE(b.ok) << b.reason;
  ASSERT_EQ(a.instances.size(), b.instances.size());
  for (std::size_t k = 0; k < a.instances.size(); ++k) {
    EXPECT_TRUE(a.instances[k].T_scene_model == b.instances[k].T_scene_model) << "instance " << k;
    EXPECT_EQ(a.instances[k].inliers, b.instances[k].inliers);
  }
  EXPECT_EQ(a.pipeline.model_images, b.pipeline.model_images);
  EXPECT_EQ(a.extra_model_averaging, b.extra_model_averaging);
}

class PreparedModelTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    first_ = new SimulatedScene(caseOne(1));
    second_ = new SimulatedScene(caseOne(2, 0.015));  // rougher: extra model averaging
  }
  static void TearDownTestSuite() {
    delete first_;
    delete second_;
  }
  static SurfaceInput model() { return meshSurface(first_->models.at("carton"), std::nullopt); }
  static SurfaceInput scene(const SimulatedScene& s) {
    return meshSurface(s.scan_mesh, s.sensor_origin);
  }
  /// A fresh Recognizer (the model prepared for this scene only).
  static RecognizerResult fresh(const SimulatedScene& s) {
    Recognizer r(testParams());
    r.setModel(model());
    r.setScene(scene(s));
    return r.recognize();
  }
  static SimulatedScene* first_;
  static SimulatedScene* second_;
};
SimulatedScene* PreparedModelTest::first_ = nullptr;
SimulatedScene* PreparedModelTest::second_ = nullptr;

TEST_F(PreparedModelTest, KeptAcrossScenesGivesTheSameInstances) {
  Recognizer kept(testParams());
  kept.setModel(model());
  kept.setScene(scene(*first_));
  const RecognizerResult a = kept.recognize();
  ASSERT_TRUE(a.ok) << a.reason;
  EXPECT_FALSE(a.model_reused);
  kept.setScene(scene(*second_));
  const RecognizerResult b = kept.recognize();
  EXPECT_TRUE(b.model_reused);
  expectSame(b, fresh(*second_));
  // (The test covers the levels of extra averaging only when a scene asked for one.)
  EXPECT_GT(a.extra_model_averaging + b.extra_model_averaging, 0)
      << "roughness model " << b.model_roughness_deg << " scene " << a.scene_roughness_deg << " / "
      << b.scene_roughness_deg;
  // Other parameters of the model: prepared anew.
  RecognizerParams other = testParams();
  other.pipeline.support_angle_deg = 80.f;
  kept.setParams(other);
  const RecognizerResult c = kept.recognize();
  ASSERT_TRUE(c.ok) << c.reason;
  EXPECT_FALSE(c.model_reused);
}

TEST_F(PreparedModelTest, SavedAndLoadedGivesTheSameInstances) {
  const fs::path file = fs::temp_directory_path() / "pcl_spinrec_test_prepared.spinrec-model";
  Recognizer first(testParams());
  first.setModel(model());
  first.setScene(scene(*first_));
  ASSERT_TRUE(first.recognize().ok);
  const std::shared_ptr<PreparedModel> prepared = first.preparedModel();
  ASSERT_TRUE(prepared);
  const auto record = first.modelRecord(prepared->d);
  std::string why;
  ASSERT_TRUE(savePreparedModel(file.string(), *prepared, record, "carton", &why)) << why;

  auto loaded = std::make_shared<PreparedModel>();
  ASSERT_TRUE(loadPreparedModel(file.string(), record, "carton", *loaded, &why)) << why;
  Recognizer second(testParams());
  second.setModel(model());
  second.setScene(scene(*second_));
  second.setPreparedModel(loaded, record);
  const RecognizerResult b = second.recognize();
  EXPECT_TRUE(b.model_reused);
  expectSame(b, fresh(*second_));
  fs::remove(file);
}

}  // namespace
}  // namespace pcl_spinrec
