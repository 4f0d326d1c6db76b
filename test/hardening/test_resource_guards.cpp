// Resource guards of issue 10: the memory budget refuses a run before its buffers are allocated
// (with a reason naming the parameter, the estimate and the budget), and the cancel flag stops
// the chain from a progress callback.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <string>

#include "pcl_spinrec/core/pipeline.h"
#include "pcl_spinrec/core/resource_guard.h"
#include "pcl_spinrec/core/stages.h"
#include "pcl_spinrec/recognition/recognizer.h"
#include "support/meshes.h"

namespace pcl_spinrec {
namespace {

constexpr float kD = 0.06f;  // sampling interval of the runs that are not refused (m)

/// Peak resident set of this process (bytes).
double peakRss() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return 1024.0 * static_cast<double>(u.ru_maxrss);
}

/// A sphere (the model) and the same sphere on a 10 m x 10 m floor (the scene).
struct Inputs {
  TriangleMesh model, scene;
};

Inputs makeInputs() {
  Inputs in;
  in.model = test::makeIcosphere(0.3f, 3);
  TriangleMesh floor = test::makeGridMesh(41, 41, 0.25f);  // 10 m x 10 m
  std::vector<Eigen::Vector3f> vertices = floor.vertices();
  std::vector<Eigen::Vector3i> triangles = floor.triangles();
  const int offset = static_cast<int>(vertices.size());
  for (const auto& v : in.model.vertices()) vertices.push_back(v + Eigen::Vector3f(5.f, 5.f, 0.3f));
  for (const auto& t : in.model.triangles())
    triangles.push_back(t + Eigen::Vector3i::Constant(offset));
  in.scene = TriangleMesh(vertices, triangles);
  return in;
}

RecognizerResult recognizeWith(const Inputs& in, const RecognizerParams& params,
                               ProgressCallback progress = {}) {
  Recognizer r(params);
  SurfaceInput model, scene;
  model.mesh = in.model;
  scene.mesh = in.scene;
  r.setModel(model);
  r.setScene(scene);
  r.setProgressCallback(std::move(progress));
  return r.recognize();
}

TEST(ResourceGuards, TinyIntervalOnTenMetreSceneIsRefusedBeforeAllocating) {
  const Inputs in = makeInputs();
  RecognizerParams params;
  params.pipeline.sampling_interval = 1e-9f;
  const double rss_before = peakRss();
  const auto t0 = std::chrono::steady_clock::now();
  const RecognizerResult r = recognizeWith(in, params);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double grown = peakRss() - rss_before;
  std::printf("  refused in %.3f s, peak RSS grew by %.1f MiB: %s\n", seconds, grown / 1048576.0,
              r.reason.c_str());
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.instances.empty());
  EXPECT_NE(r.reason.find("max_memory_bytes"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("sampling_interval"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("EiB"), std::string::npos) << r.reason;  // the estimate, in units
  EXPECT_LT(seconds, 1.0);
  EXPECT_LT(grown, 64.0 * 1048576.0);
  EXPECT_TRUE(r.pipeline.scene_samples.size() == 0u);

  // The refusal comes from the core's one guard, resolveParameters().
  PipelineParams pp;
  pp.sampling_interval = 1e-9f;
  const SurfaceRef model_ref{&in.model};
  const SurfaceRef scene_ref{&in.scene};
  const ResolvedParameters p = resolveParameters(model_ref, scene_ref, in.model.vertices(),
                                                 in.scene.vertices(), pp, ExecutionContext());
  EXPECT_FALSE(p.ok);
  EXPECT_NE(p.reason.find("max_memory_bytes"), std::string::npos) << p.reason;
}

TEST(ResourceGuards, SmallBudgetRefusesWhatTheDefaultBudgetRuns) {
  const Inputs in = makeInputs();
  RecognizerParams params;
  params.pipeline.sampling_interval = kD;
  params.icp = false;
  const RecognizerResult runs = recognizeWith(in, params);
  ASSERT_TRUE(runs.ok) << runs.reason;
  const double samples =
      static_cast<double>(runs.pipeline.model_samples.size() + runs.pipeline.scene_samples.size());
  // The estimate of the samples from the areas is the right order of magnitude.
  const double expected =
      estimateMeshSamples(in.model.totalArea(), kD) + estimateMeshSamples(in.scene.totalArea(), kD);
  std::printf("  %.0f samples, %.0f estimated from area / d^2\n", samples, expected);
  EXPECT_GT(expected, 0.7 * samples);
  EXPECT_LT(expected, 2.0 * samples);

  params.execution.max_memory_bytes = 1 << 20;  // 1 MiB
  const RecognizerResult refused = recognizeWith(in, params);
  EXPECT_FALSE(refused.ok);
  EXPECT_FALSE(refused.cancelled);
  EXPECT_NE(refused.reason.find("max_memory_bytes = 1.0 MiB"), std::string::npos) << refused.reason;
  EXPECT_TRUE(refused.pipeline.scene_samples.size() == 0u);  // before resampling

  // recognizeSamples() checks again with the real sample counts.
  const double needed = estimatePipelineBytes(
      static_cast<double>(runs.pipeline.model_samples.size()),
      static_cast<double>(runs.pipeline.scene_samples.size()), params.pipeline);
  const PipelineParams& pp = params.pipeline;
  ExecutionContext ctx = params.execution;
  ctx.max_memory_bytes = static_cast<std::uint64_t>(needed / 2);
  const PipelineResult p =
      recognizeSamples(runs.pipeline.model_samples, runs.pipeline.scene_samples, kD, pp, ctx);
  EXPECT_FALSE(p.ok);
  EXPECT_NE(p.reason.find("memory budget"), std::string::npos) << p.reason;
  ctx.max_memory_bytes = static_cast<std::uint64_t>(needed * 2);
  EXPECT_TRUE(
      recognizeSamples(runs.pipeline.model_samples, runs.pipeline.scene_samples, kD, pp, ctx).ok);
}

TEST(ResourceGuards, GroupingPairMatricesAreBudgeted) {
  // 8 n^2 bytes for n correspondences: with n unlimited and a 1 KiB budget the grouping of even
  // a few dozen correspondences is refused, by name.
  std::string why;
  EXPECT_FALSE(checkMemoryBudget("the geometric-consistency grouping", 8.0 * 100 * 100,
                                 "100 correspondences", 1024, &why));
  EXPECT_NE(why.find("78.1 KiB"), std::string::npos) << why;
  EXPECT_NE(why.find("max_memory_bytes = 1.0 KiB"), std::string::npos) << why;
  EXPECT_TRUE(checkMemoryBudget("x", 1000.0, "", 1024, &why));
  // NaN estimates (NaN inputs) are refused, not waved through.
  EXPECT_FALSE(checkMemoryBudget("x", std::nan(""), "", 1024, &why));
  // 0 = half of the physical memory.
  EXPECT_EQ(memoryBudgetBytes(0), physicalMemoryBytes() / 2);
  EXPECT_GT(physicalMemoryBytes(), 0u);
}

TEST(ResourceGuards, CancelFromProgressCallbackStopsTheChain) {
  const Inputs in = makeInputs();
  RecognizerParams params;
  params.pipeline.sampling_interval = kD;
  for (const std::string stage : {"resampling", "spin images", "matching", "icp"}) {
    std::atomic<bool> cancel{false};
    params.execution.cancel = &cancel;
    std::vector<std::string> seen;
    const RecognizerResult r = recognizeWith(in, params, [&](const std::string& s, double) {
      seen.push_back(s);
      if (s == stage) cancel = true;
    });
    if (stage == "icp" && r.pipeline.recognition.instances.empty()) {
      // ICP is reported only with instances; without one the chain ends normally.
      EXPECT_TRUE(r.ok);
      continue;
    }
    EXPECT_FALSE(r.ok) << stage;
    EXPECT_TRUE(r.cancelled) << stage;
    EXPECT_TRUE(r.instances.empty()) << stage;
    EXPECT_NE(r.reason.find("cancelled"), std::string::npos) << r.reason;
    // No stage after the cancelled one was reported.
    const std::vector<std::string> order{"resampling", "spin images", "matching", "icp"};
    auto rank = [&](const std::string& s) {
      return std::find(order.begin(), order.end(), s) - order.begin();
    };
    for (const auto& s : seen) EXPECT_LE(rank(s), rank(stage)) << stage << " then " << s;
  }
  // Control: the same run without the flag set finishes.
  std::atomic<bool> never{false};
  params.execution.cancel = &never;
  const RecognizerResult r = recognizeWith(in, params);
  EXPECT_TRUE(r.ok) << r.reason;
  EXPECT_FALSE(r.cancelled);
}

TEST(ResourceGuards, CancelFlagStopsSpinImagesAndComparisonMidway) {
  const Inputs in = makeInputs();
  const SurfaceSamples model = sampleMesh(in.model, kD, 1, 0);
  const SurfaceSamples scene = sampleMesh(in.scene, kD, 1, 0);
  ASSERT_GT(scene.size(), 1000u);
  std::atomic<bool> cancel{true};
  const PipelineParams pp;
  ExecutionContext ctx;
  ctx.cancel = &cancel;
  const PipelineResult p = recognizeSamples(model, scene, kD, pp, ctx);
  EXPECT_FALSE(p.ok);
  EXPECT_TRUE(p.cancelled);
  // The batch itself: a set flag leaves it !ok with the cancelled reason.
  std::vector<int> all(scene.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  ImageMatrix fine, coarse;
  std::vector<int> kept;
  std::string why;
  EXPECT_FALSE(computeSampleImages(scene, all, pp, kD, fine, coarse, kept, &why, ctx));
  EXPECT_NE(why.find("cancelled"), std::string::npos) << why;
  ctx.cancel = nullptr;
  EXPECT_TRUE(computeSampleImages(scene, all, pp, kD, fine, coarse, kept, &why, ctx)) << why;
  // Similarity tiles are skipped once the flag is set.
  const SimilarityParams sp;
  ctx.cancel = &cancel;
  int tiles = 0;
  forEachSimilarityTile(
      fine, fine, sp, [&](int, int, const ImageMatrix&) { ++tiles; }, ctx);
  EXPECT_EQ(tiles, 0);
  ctx.cancel = nullptr;
  forEachSimilarityTile(
      fine, fine, sp, [&](int, int, const ImageMatrix&) { ++tiles; }, ctx);
  EXPECT_GT(tiles, 0);
}

}  // namespace
}  // namespace pcl_spinrec
