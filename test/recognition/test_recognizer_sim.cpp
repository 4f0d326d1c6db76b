// Recognition on simulated TLS scans with ground truth (issue 6): paper cases 1 and 2, and a scene
// without the object.
#include <gtest/gtest.h>

#include <cstdio>

#include "evaluation/ground_truth.h"
#include "evaluation/pose_distance.h"
#include "pcl_spinrec/core/pipeline.h"
#include "pcl_spinrec/core/recognition.h"
#include "pcl_spinrec/core/symmetry.h"
#include "pcl_spinrec/recognition/recognizer.h"
#include "pcl_spinrec/simulation/simulated_scene.h"

namespace pcl_spinrec {
namespace {

struct Matched {
  int found = 0;            ///< targets with an instance within tolerance
  int false_positives = 0;  ///< instances matching no target
};

/// Matches instances to the targets of the scene by pose (evaluation::matchInstances(): each
/// target at most once, the closest within tolerance). Errors are symmetry-aware: the smallest
/// over the model's self-symmetries (a carton turned 180 degrees about one of its axes is the
/// same surface).
Matched matchTargets(const RecognizerResult& r, const SimulatedScene& scene,
                     const std::string& model, double max_translation, double max_rotation_deg) {
  const Poses symmetries = evaluation::modelSymmetries(scene.models.at(model));
  std::printf("  %s: %zu self-symmetries (identity included)\n", model.c_str(), symmetries.size());
  std::vector<const InstanceTruth*> targets;
  for (const InstanceTruth& t : scene.truth)
    if (t.role == "target" && t.model == model) targets.push_back(&t);
  const std::vector<int> truth_of = evaluation::matchInstances(
      r.instances.size(), targets.size(), [&](std::size_t k, std::size_t g, double* dt) {
        double dr = 0.0;
        symmetricPoseError(r.instances[k].T_scene_model, targets[g]->T_scene_model, symmetries, &dr,
                           dt);
        std::printf("  instance score %.3f vs %s: %.2f mm, %.2f deg\n", r.instances[k].score,
                    targets[g]->name.c_str(), 1000 * *dt, dr);
        return *dt <= max_translation && dr <= max_rotation_deg;
      });
  const evaluation::MatchCounts counts = evaluation::countMatches(truth_of, targets.size());
  return {counts.found, counts.false_instances};
}

RecognizerResult recognizeIn(const SimulatedScene& scene, const TriangleMesh& model,
                             bool planar_filter = false) {
  SurfaceInput model_surface, scene_surface;
  model_surface.mesh = model;
  scene_surface.mesh = scene.scan_mesh;
  scene_surface.viewpoint = scene.sensor_origin;
  RecognizerParams params;
  params.pipeline.planar_filter = planar_filter;
  Recognizer recognizer(params);
  recognizer.setModel(model_surface);
  recognizer.setScene(scene_surface);
  RecognizerResult r = recognizer.recognize();
  for (const auto& t : r.timings) std::printf("  %s: %.3f s\n", t.stage.c_str(), t.seconds);
  std::printf("  planar filter removed %.1f%% of the scene samples %s\n",
              100.0 * r.pipeline.planar_removed_fraction, r.pipeline.planar_filter_note.c_str());
  std::printf("  d=%g model samples %zu scene samples %zu corr %zu groups %zu instances %zu %s\n",
              r.pipeline.sampling_interval, r.pipeline.model_samples.size(),
              r.pipeline.scene_samples.size(), r.pipeline.recognition.correspondences,
              r.pipeline.recognition.groups, r.instances.size(), r.reason.c_str());
  return r;
}

// Issue 6: the jig within 2 mm and 1 degree. Three defaults made it: model samples inside
// another part of the five-part jig are dropped (1422 of 4868; they spoiled the normals and
// images around them), the correspondence cap goes by rank within each model image (the
// strongest matches are the jig's flat bottom on the table), and the near-symmetric half turn
// is compared with the pose refined the same way. At this resolution one false pose verifies
// as well (195 mm off, score 0.16 against the jig's 0.35) since the cap goes by rank alone
// (rank_balanced_share 1; with a quarter by rank there was none); at full resolution none
// (bench suite paper_table1).
TEST(RecognizerSim, FindsTheJigInCase2) {
  SimulationOptions options;
  options.resolution_factor = 0.7;
  SimulatedScene scene;
  std::string why;
  ASSERT_TRUE(simulatePreset("case2", options, scene, &why)) << why;
  const RecognizerResult r = recognizeIn(scene, scene.models.at("jig"));
  ASSERT_TRUE(r.ok) << r.reason;
  const Matched m = matchTargets(r, scene, "jig", 0.002, 1.0);
  EXPECT_EQ(m.found, 1);
  EXPECT_LE(m.false_positives, 1);  // reached: 1 (see above)
}

TEST(RecognizerSim, NoInstanceWhereTheObjectIsNot) {
  // The jig scene searched for the carton of case 1: nothing may be found.
  SimulationOptions options;
  options.resolution_factor = 0.7;
  SimulatedScene jig_scene, carton_scene;
  std::string why;
  ASSERT_TRUE(simulatePreset("case2", options, jig_scene, &why)) << why;
  options.resolution_factor = 0.25;
  ASSERT_TRUE(simulatePreset("case1", options, carton_scene, &why)) << why;
  const RecognizerResult r = recognizeIn(jig_scene, carton_scene.models.at("carton"));
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_TRUE(r.instances.empty());
  EXPECT_FALSE(r.reason.empty());
}

// Issue 6: at least 3 of the 4 cartons within 5 mm and 2 degrees (symmetry-aware), none falsely
// (paper: 2 of 4). At this resolution the fourth, carton_1, gets no correct correspondence
// group: its spin images are matched to the other cartons' faces. At full resolution all four
// are found (the demo, test_recognize_hardening.cpp).
TEST(RecognizerSim, FindsThreeOfTheFourCartonsInCase1WithoutFalsePoses) {
  SimulationOptions options;
  options.resolution_factor = 0.7;
  SimulatedScene scene;
  std::string why;
  ASSERT_TRUE(simulatePreset("case1", options, scene, &why)) << why;
  const RecognizerResult r = recognizeIn(scene, scene.models.at("carton"));
  ASSERT_TRUE(r.ok) << r.reason;
  const Matched m = matchTargets(r, scene, "carton", 0.005, 2.0);
  std::printf("case1: %d of 4 cartons, %d false\n", m.found, m.false_positives);
  EXPECT_EQ(m.found, 3);  // reached: 3 (carton_1 missed, see above)
  EXPECT_EQ(m.false_positives, 0);
}

}  // namespace
}  // namespace pcl_spinrec
