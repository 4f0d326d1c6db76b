// Issue 7 on simulated case 3 (reduced resolution): the fraction of scene samples the planar
// filter removes from the spin-image comparison is reported, and the Recognizer's result with
// the filter equals the result without it.
#include <gtest/gtest.h>

#include <cstdio>

#include "pcl_spinrec/core/recognition.h"
#include "pcl_spinrec/recognition/recognizer.h"
#include "pcl_spinrec/simulation/simulated_scene.h"

namespace pcl_spinrec {
namespace {

TEST(PlanarFilterCase3, SameRecognitionResultWithAndWithoutTheFilter) {
  SimulationOptions options;
  options.resolution_factor = 0.25;
  SimulatedScene sim;
  std::string why;
  ASSERT_TRUE(simulatePreset("case3", options, sim, &why)) << why;
  SurfaceInput model, scene;
  model.mesh = sim.models.at("force_feedback_device");
  scene.mesh = sim.scan_mesh;
  scene.viewpoint = sim.sensor_origin;
  RecognizerParams params;
  Recognizer without(params);
  without.setModel(model);
  without.setScene(scene);
  const RecognizerResult a = without.recognize();
  params.pipeline.planar_filter = true;
  Recognizer with(params);
  with.setModel(model);
  with.setScene(scene);
  const RecognizerResult b = with.recognize();
  ASSERT_TRUE(a.ok && b.ok) << a.reason << " / " << b.reason;
  std::printf(
      "case3 at 0.25: planar filter removed %.1f%% of %zu scene samples; spin images "
      "%zu -> %zu; instances %zu / %zu\n",
      100.0 * b.pipeline.planar_removed_fraction, b.pipeline.scene_samples.size(),
      a.pipeline.scene_images, b.pipeline.scene_images, a.instances.size(), b.instances.size());
  for (const auto& t : a.timings) std::printf("  without: %s %.2f s\n", t.stage.c_str(), t.seconds);
  for (const auto& t : b.timings) std::printf("  with:    %s %.2f s\n", t.stage.c_str(), t.seconds);
  EXPECT_GT(b.pipeline.planar_removed_fraction, 0.5);
  ASSERT_EQ(a.instances.size(), b.instances.size());
  for (std::size_t k = 0; k < a.instances.size(); ++k) {
    EXPECT_LT(translationDifference(a.instances[k].T_scene_model, b.instances[k].T_scene_model),
              2.0 * a.pipeline.sampling_interval);
    EXPECT_LT(rotationDifferenceDeg(a.instances[k].T_scene_model, b.instances[k].T_scene_model),
              2.0);
  }
}

}  // namespace
}  // namespace pcl_spinrec
