// PartsList (recognition/parts_list.h): several models against one scan. Models of one d share
// one scene preparation and then find what they find alone; instances of all models compete for
// the scan's surface; bad input is refused with a reason.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "pcl_spinrec/recognition/parts_list.h"
#include "pcl_spinrec/simulation/procedural_models.h"
#include "pcl_spinrec/simulation/simulated_scene.h"

namespace pcl_spinrec {
namespace {

SurfaceInput meshSurface(const TriangleMesh& mesh,
                         const std::optional<Eigen::Vector3f>& eye = std::nullopt) {
  SurfaceInput s;
  s.mesh = mesh;
  s.viewpoint = eye;
  return s;
}

/// Samples at x = 0, step, 2 step, ... (n of them) on the x axis, offset by (x, y).
SurfaceSamples line(int n, float step, float y = 0.f, float x = 0.f) {
  SurfaceSamples s;
  for (int k = 0; k < n; ++k) {
    s.points.emplace_back(x + static_cast<float>(k) * step, y, 0.f);
    s.normals.emplace_back(0.f, 0.f, 1.f);
  }
  return s;
}

RefinedInstance instance(float score, int first, int last) {
  RefinedInstance i;
  i.score = score;
  for (int s = first; s <= last; ++s) i.scene_inliers.push_back(s);
  return i;
}

PartsListModelResult model(const std::string& name, int scene,
                           std::vector<RefinedInstance> instances) {
  PartsListModelResult m;
  m.name = name;
  m.scene = scene;
  m.result.ok = true;
  m.result.instances = std::move(instances);
  return m;
}

TEST(CompeteForScanPoints, ASampleOfOnePreparationSupportsOneInstance) {
  const std::vector<SurfaceSamples> scenes = {line(100, 0.001f)};
  const std::vector<float> d = {0.001f};
  // Best first: a1 (0.5) holds 0-9. b lies on 8 of a1's 10 samples: re-scored 0.3 x 2/10 =
  // 0.06 < 0.1, dropped. c on free samples is kept and holds 40-49. a's second instance, a2, on
  // 6 of c's: 0.2 x 4/10 = 0.08, dropped although its own model's better instance is elsewhere.
  std::vector<PartsListModelResult> models = {
      model("a", 0, {instance(0.5f, 0, 9), instance(0.2f, 44, 53)}),
      model("b", 0, {instance(0.3f, 2, 11)}), model("c", 0, {instance(0.25f, 40, 49)})};
  competeForScanPoints(models, scenes, d, 0.1f);
  ASSERT_EQ(models[0].result.instances.size(), 1u);
  EXPECT_EQ(models[0].dropped_by_competition, 1);
  EXPECT_TRUE(models[1].result.instances.empty());
  EXPECT_EQ(models[1].dropped_by_competition, 1);
  EXPECT_FALSE(models[1].result.reason.empty());
  ASSERT_EQ(models[2].result.instances.size(), 1u);
  ASSERT_EQ(models[2].shared_fraction.size(), 1u);
  EXPECT_EQ(models[2].shared_fraction[0], 0.f);
  EXPECT_EQ(models[0].shared_fraction[0], 0.f);
}

TEST(CompeteForScanPoints, KeepsAnInstanceWhoseFreeShareStillPasses) {
  const std::vector<SurfaceSamples> scenes = {line(100, 0.001f)};
  const std::vector<float> d = {0.001f};
  // b shares 3 of its 10 samples with a: 0.4 x 0.7 = 0.28 >= 0.1, kept with fraction 0.3.
  std::vector<PartsListModelResult> models = {model("a", 0, {instance(0.5f, 0, 9)}),
                                              model("b", 0, {instance(0.4f, 7, 16)})};
  competeForScanPoints(models, scenes, d, 0.1f);
  ASSERT_EQ(models[1].result.instances.size(), 1u);
  EXPECT_FLOAT_EQ(models[1].shared_fraction[0], 0.3f);
  ASSERT_EQ(models[1].claimed_samples[0].size(), 7u);  // 10-16: a holds 0-9
  EXPECT_EQ(models[1].claimed_samples[0].front(), 10);
  EXPECT_EQ(models[1].dropped_by_competition, 0);
  // With a higher acceptance it goes: 0.28 < 0.3.
  models = {model("a", 0, {instance(0.5f, 0, 9)}), model("b", 0, {instance(0.4f, 7, 16)})};
  competeForScanPoints(models, scenes, d, 0.3f);
  EXPECT_TRUE(models[1].result.instances.empty());
}

TEST(CompeteForScanPoints, ClaimsOfTwoPreparationsAreCountedOnTheFinerSamples) {
  // Preparation 0 samples the line every 1 mm, preparation 1 every 2 mm from x = 0.3 mm, 0.3 mm
  // beside it: its sample j is the nearest one of the 1 mm samples 2j and 2j + 1.
  const std::vector<SurfaceSamples> scenes = {line(100, 0.001f),
                                              line(50, 0.002f, 0.0003f, 0.0003f)};
  const std::vector<float> d = {0.001f, 0.002f};
  // a (preparation 0) claims x = 0-19 mm; b (preparation 1, samples 0-19) x = 0-39 mm, half of
  // it a's: 0.5 x 0.5 = 0.25 >= 0.1, kept with the free 20-39 mm.
  std::vector<PartsListModelResult> models = {model("a", 0, {instance(0.6f, 0, 19)}),
                                              model("b", 1, {instance(0.5f, 0, 19)})};
  EXPECT_EQ(competeForScanPoints(models, scenes, d, 0.1f), 0);
  ASSERT_EQ(models[1].result.instances.size(), 1u);
  EXPECT_FLOAT_EQ(models[1].shared_fraction[0], 0.5f);
  ASSERT_EQ(models[1].claimed_samples.size(), 1u);
  ASSERT_EQ(models[1].claimed_samples[0].size(), 20u);
  EXPECT_EQ(models[1].claimed_samples[0].front(), 20);
  EXPECT_EQ(models[1].claimed_samples[0].back(), 39);
  ASSERT_EQ(models[0].claimed_samples[0].size(), 20u);
  // A b wholly on a's samples goes.
  models = {model("a", 0, {instance(0.6f, 0, 19)}), model("b", 1, {instance(0.5f, 0, 9)})};
  competeForScanPoints(models, scenes, d, 0.1f);
  EXPECT_TRUE(models[1].result.instances.empty());
  // The finer preparation is the reference wherever it comes in the list.
  const std::vector<SurfaceSamples> swapped = {scenes[1], scenes[0]};
  models = {model("a", 1, {instance(0.6f, 0, 19)}), model("b", 0, {instance(0.5f, 0, 19)})};
  EXPECT_EQ(competeForScanPoints(models, swapped, {0.002f, 0.001f}, 0.1f), 1);
  ASSERT_EQ(models[1].result.instances.size(), 1u);
  EXPECT_FLOAT_EQ(models[1].shared_fraction[0], 0.5f);
}

TEST(CompeteForScanPoints, WithoutTheCompetitionClaimsMayOverlap) {
  const std::vector<SurfaceSamples> scenes = {line(100, 0.001f)};
  std::vector<PartsListModelResult> models = {model("a", 0, {instance(0.5f, 0, 9)}),
                                              model("b", 0, {instance(0.3f, 2, 11)})};
  EXPECT_EQ(claimSceneSamples(models, scenes, {0.001f}), 0);
  ASSERT_EQ(models[0].claimed_samples[0].size(), 10u);
  ASSERT_EQ(models[1].claimed_samples[0].size(), 10u);
  EXPECT_EQ(models[1].claimed_samples[0].front(), 2);
  EXPECT_EQ(claimSceneSamples(models, {}, {}), -1);
  EXPECT_TRUE(models[0].claimed_samples[0].empty());
}

TEST(PartsList, RefusesWhatItCannotRun) {
  PartsList empty;
  empty.setScene(meshSurface(makeCarton()));
  PartsListResult r = empty.recognize();
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("no model"), std::string::npos) << r.reason;

  PartsList no_scene;
  no_scene.addModel("carton", meshSurface(makeCarton()));
  r = no_scene.recognize();
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("no scene"), std::string::npos) << r.reason;

  for (float factor : {0.5f, std::numeric_limits<float>::quiet_NaN()}) {
    PartsListParams p;
    p.share_d_factor = factor;
    PartsList bad(p);
    bad.addModel("carton", meshSurface(makeCarton()));
    bad.setScene(meshSurface(makeCarton()));
    r = bad.recognize();
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.reason.find("share_d_factor"), std::string::npos) << r.reason;
  }

  // A model's own interval is not clamped: a bad one is that model's refusal, with the reason.
  for (float d : {-1.f, std::numeric_limits<float>::quiet_NaN()}) {
    PartsList bad;
    bad.addModel("carton", meshSurface(makeCarton()), d);
    bad.setScene(meshSurface(makeCarton()));
    r = bad.recognize();
    ASSERT_EQ(r.models.size(), 1u);
    EXPECT_FALSE(r.models[0].result.ok);
    EXPECT_NE(r.models[0].result.reason.find(
                  "model 'carton': invalid parameters: sampling_interval must be finite"),
              std::string::npos)
        << r.models[0].result.reason;
  }
}

// Case 1 (a quarter of the angular resolution) with the carton and the jig at one d: one scene
// preparation, and each model's instances are those it finds alone (no instance of the absent
// jig is left on a carton's surface).
TEST(PartsList, ModelsOfOneDShareTheSceneAndFindWhatTheyFindAlone) {
  SimulationOptions options;
  options.seed = 3;
  options.resolution_factor = 0.25;
  SimulatedScene sim;
  std::string why;
  ASSERT_TRUE(simulatePreset("case1", options, sim, &why)) << why;
  PartsListParams p;
  p.recognizer.execution.num_threads = 2;
  p.recognizer.pipeline.sampling_interval = 0.015f;
  const SurfaceInput scene = meshSurface(sim.scan_mesh, sim.sensor_origin);
  const TriangleMesh jig = makeJig();
  PartsList parts(p);
  parts.addModel("carton", meshSurface(sim.models.at("carton")));
  parts.addModel("jig", meshSurface(jig));
  parts.setScene(scene);
  const PartsListResult r = parts.recognize();
  ASSERT_TRUE(r.ok) << r.reason;
  ASSERT_EQ(r.scene_d.size(), 1u);
  EXPECT_FLOAT_EQ(r.scene_d[0], 0.015f);
  ASSERT_EQ(r.scene_samples.size(), 1u);
  ASSERT_EQ(r.models.size(), 2u);
  EXPECT_EQ(r.models[0].name, "carton");
  EXPECT_EQ(r.models[0].scene, 0);
  EXPECT_EQ(r.models[1].scene, 0);
  EXPECT_EQ(r.models[0].result.pipeline.scene_samples.size(), 0u);

  Recognizer alone(p.recognizer);
  alone.setModel(meshSurface(sim.models.at("carton")));
  alone.setScene(scene);
  const RecognizerResult a = alone.recognize();
  ASSERT_TRUE(a.ok) << a.reason;
  // (Of the 4 cartons at this resolution GCC's Release build finds more than clang's ASan build.)
  ASSERT_GE(a.instances.size(), 1u);
  EXPECT_EQ(a.pipeline.scene_samples.size(), r.scene_samples[0].size());
  const RecognizerResult& c = r.models[0].result;
  ASSERT_EQ(c.instances.size(), a.instances.size());
  for (std::size_t k = 0; k < a.instances.size(); ++k) {
    EXPECT_TRUE(c.instances[k].T_scene_model == a.instances[k].T_scene_model) << k;
    EXPECT_EQ(c.instances[k].inliers, a.instances[k].inliers) << k;
  }
  EXPECT_EQ(c.pipeline.scene_images, a.pipeline.scene_images);
  EXPECT_TRUE(r.models[1].result.instances.empty())
      << r.models[1].result.instances.size() << " jig instance(s) in a scan of cartons";
  // The two models' images were compared with the scene's in one stacked pass, and one
  // comparison per model gives the same.
  ASSERT_EQ(r.stacked_models.size(), 1u);
  EXPECT_EQ(r.stacked_models[0], 2);
  EXPECT_GT(r.stacked_seconds[0], 0.0);
  PartsListParams separate = p;
  separate.stack_comparisons = false;
  parts.setParams(separate);
  const PartsListResult u = parts.recognize();
  ASSERT_TRUE(u.ok) << u.reason;
  ASSERT_EQ(u.stacked_models.size(), 1u);
  EXPECT_EQ(u.stacked_models[0], 0);
  for (std::size_t m = 0; m < 2; ++m) {
    const RecognizerResult &x = r.models[m].result, &y = u.models[m].result;
    EXPECT_EQ(x.pipeline.recognition.correspondences, y.pipeline.recognition.correspondences);
    EXPECT_EQ(x.pipeline.recognition.fine_pairs, y.pipeline.recognition.fine_pairs);
    ASSERT_EQ(x.instances.size(), y.instances.size()) << m;
    for (std::size_t k = 0; k < x.instances.size(); ++k)
      EXPECT_TRUE(x.instances[k].T_scene_model == y.instances[k].T_scene_model) << m << " " << k;
  }
}

}  // namespace
}  // namespace pcl_spinrec
