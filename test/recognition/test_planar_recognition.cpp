// The §4.5 planar filter inside the Recognizer (issues 6 and 7): on a scene of an object on a
// large floor, the filter removes the floor from the spin-image comparison and the recognition
// result is the same as without it.
#include <gtest/gtest.h>

#include <cmath>

#include "pcl_spinrec/core/recognition.h"
#include "pcl_spinrec/recognition/recognizer.h"
#include "support/meshes.h"

namespace pcl_spinrec {
namespace {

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

TEST(PlanarFilterInRecognizer, SameInstanceWithAndWithoutTheFilter) {
  const TriangleMesh object = bumpyObject();
  Eigen::Matrix4f truth = Eigen::Matrix4f::Identity();
  truth.topLeftCorner<3, 3>() =
      Eigen::AngleAxisf(0.9f, Eigen::Vector3f(0.3f, -1.f, 0.5f).normalized()).toRotationMatrix();
  truth.topRightCorner<3, 1>() = Eigen::Vector3f(0.4f, -0.25f, 0.2f);
  // Scene: the object at `truth` standing on a 1.2 m x 1.2 m floor (one mesh).
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;
  float zmin = 1e9f;
  for (const auto& p : object.vertices()) {
    vertices.push_back(truth.topLeftCorner<3, 3>() * p + truth.topRightCorner<3, 1>());
    zmin = std::min(zmin, vertices.back().z());
  }
  triangles = object.triangles();
  const TriangleMesh floor = test::makeGridMesh(121, 121, 0.01f);
  const int offset = static_cast<int>(vertices.size());
  for (const auto& p : floor.vertices())
    vertices.push_back(p + Eigen::Vector3f(-0.2f, -0.85f, zmin - 0.005f));
  for (const auto& t : floor.triangles())
    triangles.push_back(t + Eigen::Vector3i::Constant(offset));
  SurfaceInput model, scene;
  model.mesh = object;
  scene.mesh = TriangleMesh(vertices, triangles);
  scene.mesh.computeVertexNormals();
  scene.mesh.orientNormalsToward(Eigen::Vector3f(0.4f, -0.25f, 3.f));

  RecognizerParams params;
  params.pipeline.sampling_interval = 0.008f;
  Recognizer without(params);
  without.setModel(model);
  without.setScene(scene);
  const RecognizerResult a = without.recognize();
  params.pipeline.planar_filter = true;
  Recognizer with(params);
  with.setModel(model);
  with.setScene(scene);
  const RecognizerResult b = with.recognize();

  ASSERT_EQ(a.instances.size(), 1u) << a.reason;
  ASSERT_EQ(b.instances.size(), 1u) << b.reason;
  EXPECT_DOUBLE_EQ(a.pipeline.planar_removed_fraction, 0.0);
  // The floor is most of the scene; the filter takes it out of the comparison.
  EXPECT_GT(b.pipeline.planar_removed_fraction, 0.5) << b.pipeline.planar_filter_note;
  EXPECT_LT(b.pipeline.scene_images, a.pipeline.scene_images);
  for (const auto* r : {&a, &b}) {
    EXPECT_LT(translationDifference(r->instances.front().T_scene_model, truth), 0.002);
    EXPECT_LT(rotationDifferenceDeg(r->instances.front().T_scene_model, truth), 1.0);
  }
  EXPECT_LT(
      translationDifference(a.instances.front().T_scene_model, b.instances.front().T_scene_model),
      0.001);
  std::printf("planar filter removed %.1f%% of the scene samples; spin images %zu -> %zu\n",
              100.0 * b.pipeline.planar_removed_fraction, a.pipeline.scene_images,
              b.pipeline.scene_images);
}

}  // namespace
}  // namespace pcl_spinrec
