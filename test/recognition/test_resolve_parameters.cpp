// resolveParameters(): the default sampling interval d follows the scene's point spacing, for a
// scan mesh as for the same points as a cloud, not the mesh's median edge.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "pcl_spinrec/core/stages.h"

namespace pcl_spinrec {
namespace {

/// A grid of nx x ny vertices, dx apart along x and dy along y (z = 0), two triangles a cell:
/// a floor seen by a scanner whose beam grazes it along y.
TriangleMesh stretchedGrid(int nx, int ny, float dx, float dy) {
  std::vector<Eigen::Vector3f> v;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) v.emplace_back(dx * i, dy * j, 0.f);
  std::vector<Eigen::Vector3i> t;
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const int a = j * nx + i, b = a + 1, c = a + nx, d = c + 1;
      t.emplace_back(a, b, d);
      t.emplace_back(a, d, c);
    }
  return TriangleMesh(std::move(v), std::move(t));
}

/// resolveParameters() of two meshes with `params` (default context).
ResolvedParameters resolveMeshes(const TriangleMesh& model, const TriangleMesh& scene,
                                 const PipelineParams& params) {
  return resolveParameters(SurfaceRef{&model}, SurfaceRef{&scene}, model.vertices(),
                           scene.vertices(), params, ExecutionContext());
}

/// A tetrahedron `size` across: a model whose diagonal / 60 is far below the scene spacing.
TriangleMesh smallModel(float size) {
  return TriangleMesh({{0.f, 0.f, 0.f}, {size, 0.f, 0.f}, {0.f, size, 0.f}, {0.f, 0.f, size}},
                      {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}});
}

TEST(ResolveParameters, DefaultIntervalIsThePointSpacingNotTheStretchedMedianEdge) {
  // 5 mm across the beam, 20 mm along it: two of the three edge directions are the long ones,
  // so the median edge is 20 mm while every vertex has a neighbour 5 mm away.
  const TriangleMesh scene = stretchedGrid(120, 40, 0.005f, 0.02f);
  ASSERT_NEAR(scene.resolution(), 0.02f, 1e-6f);
  const TriangleMesh model = smallModel(0.05f);
  const PipelineParams params;
  const ExecutionContext ctx;
  const ResolvedParameters r = resolveMeshes(model, scene, params);
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_NEAR(r.scene_spacing, 0.005f, 1e-6f);
  EXPECT_NEAR(r.d, 0.005f, 1e-6f);

  // The same points as a cloud give the same d.
  const std::vector<Eigen::Vector3f> normals(scene.numVertices(), Eigen::Vector3f::UnitZ());
  const SurfaceRef cloud{nullptr, &scene.vertices(), &normals};
  const ResolvedParameters rc =
      resolveParameters(SurfaceRef{&model}, cloud, model.vertices(), scene.vertices(), params, ctx);
  ASSERT_TRUE(rc.ok) << rc.reason;
  EXPECT_EQ(rc.d, r.d);
}

TEST(ResolveParameters, ModelSizeBoundsTheIntervalAndAGivenIntervalIsKept) {
  const TriangleMesh scene = stretchedGrid(60, 60, 0.005f, 0.005f);
  // 1.2 m across: diagonal / 60 = 0.0346 m, above the 5 mm spacing.
  const TriangleMesh model = smallModel(1.2f);
  PipelineParams params;
  const ResolvedParameters r = resolveMeshes(model, scene, params);
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_NEAR(r.d, 1.2f * std::sqrt(3.f) / 60.f, 1e-5f);

  params.sampling_interval = 0.007f;
  const ResolvedParameters g = resolveMeshes(model, scene, params);
  ASSERT_TRUE(g.ok) << g.reason;
  EXPECT_EQ(g.d, 0.007f);
  EXPECT_EQ(g.scene_spacing, 0.f);  // not measured when d is given
}

TEST(ResolveParameters, DefaultIntervalOfAVeryLargeSceneMeshIsRaisedWithAWarning) {
  // A dense patch (5 mm spacing) and one triangle of 20000 m^2: at 5 mm the scene would have
  // 8e8 samples; the default d gives kMaxDefaultSceneSamples of them instead.
  TriangleMesh patch = stretchedGrid(40, 40, 0.005f, 0.005f);
  std::vector<Eigen::Vector3f> v = patch.vertices();
  std::vector<Eigen::Vector3i> t = patch.triangles();
  const int base = static_cast<int>(v.size());
  v.emplace_back(0.f, 0.f, -1.f);
  v.emplace_back(200.f, 0.f, -1.f);
  v.emplace_back(0.f, 200.f, -1.f);
  t.emplace_back(base, base + 1, base + 2);
  const TriangleMesh scene(std::move(v), std::move(t));
  const TriangleMesh model = smallModel(0.05f);
  const PipelineParams params;
  const ResolvedParameters r = resolveMeshes(model, scene, params);
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_NEAR(r.scene_spacing, 0.005f, 1e-6f);
  EXPECT_NEAR(r.d, std::sqrt(scene.totalArea() / kMaxDefaultSceneSamples), 1e-6);
  bool warned = false;
  for (const auto& w : r.warnings) warned = warned || w.find("sampling_interval") != w.npos;
  EXPECT_TRUE(warned);

  // A d the caller sets is kept (and then refused by the memory budget, as before).
  PipelineParams fine;
  fine.sampling_interval = 0.005f;
  const ResolvedParameters g = resolveMeshes(model, scene, fine);
  EXPECT_EQ(g.d, 0.005f);
  EXPECT_FALSE(g.ok);
}

}  // namespace
}  // namespace pcl_spinrec
