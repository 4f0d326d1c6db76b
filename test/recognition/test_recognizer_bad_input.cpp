// Recognizer on inputs it cannot recognize anything in (issue 6, "Bad input"): a result with
// zero instances and a reason, never a crash; a model much larger than the scene is warned of.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "pcl_spinrec/recognition/recognizer.h"
#include "support/meshes.h"

namespace pcl_spinrec {
namespace {

/// A gently curved n x n grid of spacing h (not flat, so its spin images are not all flat).
SurfaceInput wavyGrid(int n, float h) {
  const TriangleMesh grid = test::makeGridMesh(n, n, h);
  std::vector<Eigen::Vector3f> v = grid.vertices();
  for (auto& p : v)
    p.z() = 0.2f * h * n * std::sin(6.f * p.x() / (h * n)) * std::cos(4.f * p.y() / (h * n));
  SurfaceInput s;
  s.mesh = TriangleMesh(v, grid.triangles());
  s.mesh.computeVertexNormals();
  return s;
}

RecognizerResult recognize(const SurfaceInput& model, const SurfaceInput& scene,
                           float sampling_interval = 0.f) {
  RecognizerParams params;
  params.pipeline.sampling_interval = sampling_interval;  // 0: from the scene's resolution
  Recognizer r(params);
  r.setModel(model);
  r.setScene(scene);
  return r.recognize();
}

bool mentions(const std::vector<std::string>& lines, const std::string& what) {
  for (const auto& l : lines)
    if (l.find(what) != std::string::npos) return true;
  return false;
}

TEST(RecognizerBadInput, ModelOfTwoTrianglesGivesAReason) {
  const RecognizerResult r = recognize(wavyGrid(2, 0.01f), wavyGrid(61, 0.01f));
  EXPECT_TRUE(r.instances.empty());
  EXPECT_FALSE(r.reason.empty());
}

TEST(RecognizerBadInput, SceneOfTwoTrianglesGivesAReason) {
  const RecognizerResult r = recognize(wavyGrid(31, 0.01f), wavyGrid(2, 0.01f));
  EXPECT_TRUE(r.instances.empty());
  EXPECT_FALSE(r.reason.empty());
  // At d = 5 cm the 1 cm square holds fewer samples than a pose needs.
  const RecognizerResult coarse = recognize(wavyGrid(31, 0.01f), wavyGrid(2, 0.01f), 0.05f);
  EXPECT_TRUE(coarse.instances.empty());
  EXPECT_EQ(coarse.reason, "resampling the scene gave fewer than 3 samples");
}

TEST(RecognizerBadInput, ModelLargerThanTheSceneIsWarnedOf) {
  // A 0.6 m model in a 3 cm scene: as if the model were in mm and the scene in m, or the scene
  // a fragment.
  const RecognizerResult r = recognize(wavyGrid(61, 0.01f), wavyGrid(4, 0.01f));
  EXPECT_TRUE(r.instances.empty());
  EXPECT_FALSE(r.reason.empty());
  EXPECT_TRUE(mentions(r.warnings, "same units")) << (r.warnings.empty() ? "" : r.warnings[0]);
}

TEST(RecognizerBadInput, EmptyModelIsRefused) {
  const RecognizerResult r = recognize(SurfaceInput{}, wavyGrid(31, 0.01f));
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.instances.empty());
  EXPECT_NE(r.reason.find("no model surface"), std::string::npos) << r.reason;
}

}  // namespace
}  // namespace pcl_spinrec
