// The line-of-sight test in selectInstances() on a scene of the generalization benchmark's tuning
// split (scene 3): RecognitionParams::line_of_sight_refine keeps the bunny, whose hypotheses near
// the true pose fail the test as they come from their groups and pass it once refined; and the
// spool, whose near-symmetric turn fails the test, is kept at the pose that passed it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "evaluation/pose_distance.h"
#include "pcl_spinrec/recognition/recognizer.h"
#include "pcl_spinrec/simulation/benchmark_scenes.h"
#include "pcl_spinrec/simulation/simulated_scene.h"
#include "support/test_data.h"

namespace pcl_spinrec {
namespace {

struct Outcome {
  int found = 0;   ///< target instances with an instance within ADD-S 10% of the diameter
  int others = 0;  ///< instances near no target
  std::size_t rejected_line_of_sight = 0;
};

/// Recognizes the pool object of SimulatedScene::models key `key` in `sim` and matches its
/// instances to the object's targets.
/// `see_through` is RecognitionParams::line_of_sight_max_see_through (< 0: the default).
Outcome recognizeTarget(const SimulatedScene& sim, const std::string& key, bool refine,
                        float see_through = -1.f) {
  const TriangleMesh& model = sim.models.at(key);
  SurfaceInput model_surface, scene_surface;
  model_surface.mesh = model;
  scene_surface.mesh = sim.scan_mesh;
  scene_surface.viewpoint = sim.sensor_origin;
  RecognizerParams params;
  params.execution.num_threads = 2;
  params.pipeline.recognition.line_of_sight_refine = refine;
  if (see_through >= 0.f) params.pipeline.recognition.line_of_sight_max_see_through = see_through;
  Recognizer recognizer(params);
  recognizer.setModel(model_surface);
  recognizer.setScene(scene_surface);
  const RecognizerResult r = recognizer.recognize();
  EXPECT_TRUE(r.ok) << r.reason;
  const std::vector<Eigen::Vector3f> points = evaluation::addsSurfacePoints(model, 2);
  const double tolerance = 0.1 * evaluation::diameterOf(points);
  Outcome out;
  out.rejected_line_of_sight = r.pipeline.recognition.rejected_line_of_sight;
  std::vector<bool> used(r.instances.size(), false);
  for (const auto& t : sim.truth) {
    if (t.role != "target" || t.model != key) continue;
    const evaluation::PoseDistance distance(points, t.T_scene_model);
    for (std::size_t k = 0; k < r.instances.size(); ++k) {
      const double adds = distance.adds(r.instances[k].T_scene_model);
      std::printf(
          "  %s, refine %d: instance %zu score %.3f, ADD-S %.1f mm to %s (tolerance %.1f)\n",
          key.c_str(), refine, k, r.instances[k].score, 1000.0 * adds, t.name.c_str(),
          1000.0 * tolerance);
      if (!used[k] && adds <= tolerance) {
        used[k] = true;
        ++out.found;
        break;
      }
    }
  }
  out.others = static_cast<int>(std::count(used.begin(), used.end(), false));
  return out;
}

/// Benchmark scene 3 (tuning split), simulated once for both tests.
class LineOfSightRefine : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    BenchmarkScene bs;
    if (!makeBenchmarkScene(3, test::dataPath(""), bs, &why_) || bs.split != "tuning") return;
    SimulationOptions options;
    options.seed = 3;
    options.num_threads = 2;
    sim_ = new SimulatedScene;
    if (!simulateScene(bs.description, options, *sim_, &why_)) {
      delete sim_;
      sim_ = nullptr;
    }
  }
  static void TearDownTestSuite() {
    delete sim_;
    sim_ = nullptr;
  }
  /// The scene, with `key` among its models; nullptr (and a failure) otherwise.
  static const SimulatedScene* scene(const std::string& key) {
    EXPECT_NE(sim_, nullptr) << "benchmark scene 3: " << why_;
    if (sim_ == nullptr) return nullptr;
    EXPECT_EQ(sim_->models.count(key), 1u) << key;
    return sim_->models.count(key) == 1 ? sim_ : nullptr;
  }
  static SimulatedScene* sim_;
  static std::string why_;
};
SimulatedScene* LineOfSightRefine::sim_ = nullptr;
std::string LineOfSightRefine::why_;

// The see-through bound is set to 0.015 here: at the default 0.03 this bunny's group pose
// passes already. (On the tuning split at the default bound the refinement keeps scene 1's
// gearwheel: 94.5% with it, 93.2% without; docs/results.md.)
TEST_F(LineOfSightRefine, KeepsATruePoseThatOnlyItsGroupsPoseFails) {
  PCL_SPINREC_REQUIRE_DATA("stanford_bunny_scans/reconstruction/bun_zipper.ply");
  const SimulatedScene* sim = scene("bun_zipper");
  ASSERT_NE(sim, nullptr);
  const float see_through = 0.015f;
  const Outcome unrefined = recognizeTarget(*sim, "bun_zipper", false, see_through);
  const Outcome refined = recognizeTarget(*sim, "bun_zipper", true, see_through);
  std::printf(
      "scene 3, bunny: found %d unrefined (%zu rejected by line of sight), %d refined "
      "(%zu rejected); other instances %d and %d\n",
      unrefined.found, unrefined.rejected_line_of_sight, refined.found,
      refined.rejected_line_of_sight, unrefined.others, refined.others);
  EXPECT_EQ(unrefined.found, 0);
  EXPECT_EQ(refined.found, 1);
  EXPECT_LT(refined.rejected_line_of_sight, unrefined.rejected_line_of_sight);
  EXPECT_EQ(refined.others, unrefined.others);
}

// The spool of scene 3, a near-symmetric model (its bounding box maps onto itself under some of
// the axis-aligned turns). With the turns off (symmetry_extent_tolerance 0) it is found, and so
// it is now that a turn failing the line-of-sight test leaves the pose that passed it; before,
// the turn's failure dropped both and the spool was missed (pcl_spinrec_bench --task on scene 3).
TEST_F(LineOfSightRefine, ATurnThatFailsTheTestLeavesThePoseThatPassed) {
  PCL_SPINREC_REQUIRE_DATA("cgal_meshes/meshes/spool.off");
  const SimulatedScene* sim = scene("spool");
  ASSERT_NE(sim, nullptr);
  const Outcome o = recognizeTarget(*sim, "spool", true);
  std::printf("scene 3, spool: found %d, other instances %d\n", o.found, o.others);
  EXPECT_EQ(o.found, 1);
  EXPECT_EQ(o.others, 0);
}

}  // namespace
}  // namespace pcl_spinrec
