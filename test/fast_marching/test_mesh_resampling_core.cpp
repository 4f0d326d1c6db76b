// Uniform resampling on equidistant geodesic lines (paper §4.3): uniformity, placement,
// normals, bad input and awkward topology.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numeric>

#include "fm_test_meshes.h"
#include "pcl_spinrec/core/mesh_resampling.h"

namespace pcl_spinrec {
namespace {

// Brute-force nearest-neighbour spacing: mean and coefficient of variation.
struct Spacing {
  double mean = 0.0, cv = 0.0;
};
Spacing nearestNeighbourSpacing(const std::vector<Eigen::Vector3f>& pts) {
  std::vector<double> nn(pts.size(), std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < pts.size(); ++i)
    for (std::size_t j = 0; j < pts.size(); ++j)
      if (i != j) nn[i] = std::min(nn[i], static_cast<double>((pts[i] - pts[j]).norm()));
  Spacing s;
  s.mean = std::accumulate(nn.begin(), nn.end(), 0.0) / static_cast<double>(nn.size());
  double var = 0.0;
  for (double x : nn) var += (x - s.mean) * (x - s.mean);
  s.cv = std::sqrt(var / static_cast<double>(nn.size())) / s.mean;
  return s;
}

ResampleParams withInterval(float d) {
  ResampleParams p;
  p.sampling_interval = d;
  return p;
}

// Distance from p to triangle t's plane and whether its barycentric coordinates are inside.
double offSurface(const TriangleMesh& mesh, int t, const Eigen::Vector3f& p, bool& inside) {
  const Eigen::Vector3i& f = mesh.triangles()[t];
  const Eigen::Vector3d a = mesh.vertices()[f[0]].cast<double>();
  const Eigen::Vector3d b = mesh.vertices()[f[1]].cast<double>();
  const Eigen::Vector3d c = mesh.vertices()[f[2]].cast<double>();
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const Eigen::Vector3d q = p.cast<double>();
  const double area2 = n.squaredNorm();
  const double wa = (c - b).cross(q - b).dot(n) / area2;
  const double wb = (a - c).cross(q - c).dot(n) / area2;
  inside = wa > -1e-5 && wb > -1e-5 && 1.0 - wa - wb > -1e-5;
  return std::abs((q - a).dot(n.normalized()));
}

TEST(ResampleMesh, BadIntervalIsRejected) {
  const TriangleMesh mesh = test::jitteredGrid(4, 4, 1.f, 0.f, 1);
  for (float d : {0.f, -1.f, std::numeric_limits<float>::quiet_NaN(),
                  std::numeric_limits<float>::infinity()}) {
    const ResampleResult r = resampleMesh(mesh, withInterval(d));
    EXPECT_FALSE(r.ok);
    EXPECT_FALSE(r.error.empty());
    EXPECT_TRUE(r.points.empty());
  }
  ResampleParams p = withInterval(1.f);
  p.min_samples_per_component = -1;
  EXPECT_FALSE(p.validate());
}

TEST(ResampleMesh, EmptyMeshAndIsolatedVerticesAreCountedNotSampled) {
  const ResampleResult empty = resampleMesh(TriangleMesh(), withInterval(1.f));
  EXPECT_TRUE(empty.ok);
  EXPECT_TRUE(empty.points.empty());
  EXPECT_FALSE(empty.warnings.empty());
  std::vector<Eigen::Vector3f> v{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 5, 5}, {6, 6, 6}};
  const TriangleMesh mesh(v, {{0, 1, 2}});
  const ResampleResult r = resampleMesh(mesh, withInterval(0.1f));
  EXPECT_EQ(r.isolated_vertices, 2u);
  EXPECT_EQ(r.components_processed, 1u);
}

TEST(ResampleMesh, UniformOnAPlaneWhoseVertexDensityVaries12Times) {
  // A wall seen from 2 m to 7 m: vertex spacing 1.5 cm near, 5.25 cm far (density ∝ 1/r²).
  const TriangleMesh mesh = test::scanDensityPlane(2.f, 7.f, 1.f, 0.015f);
  const float d = 0.1f;
  const ResampleResult r = resampleMesh(mesh, withInterval(d));
  ASSERT_TRUE(r.ok);
  const Spacing s = nearestNeighbourSpacing(r.points);
  // Density of the near (r < 4.5) and far halves of the sector; area of a ring = (r1² − r0²)/2.
  std::size_t near = 0, far = 0;
  for (const auto& p : r.points) (p.head<2>().norm() < 4.5f ? near : far)++;
  const double near_density = near / (0.5 * (4.5 * 4.5 - 2.0 * 2.0));
  const double far_density = far / (0.5 * (7.0 * 7.0 - 4.5 * 4.5));
  const double area = mesh.totalArea();
  const double c = area / (d * d * static_cast<double>(r.points.size()));
  std::cout << r.points.size() << " samples on " << mesh.numVertices()
            << " vertices: NN spacing mean " << s.mean / d << " d, CV " << s.cv
            << "; density near/far " << near_density / far_density << "; packing c = " << c << "\n";
  EXPECT_NEAR(s.mean, d, 0.15 * d);
  EXPECT_LE(s.cv, 0.25);
  EXPECT_LE(std::max(near_density / far_density, far_density / near_density), 1.2);
  // One sample per d × d cell of the iso-line grid (c = 1; see mesh_resampling.h).
  EXPECT_NEAR(c, 1.0, 0.1);
}

TEST(ResampleMesh, SamplesLieOnTheSurfaceWithUnitInterpolatedNormals) {
  TriangleMesh sphere = test::icoSphere(3, 1.f);
  sphere.computeVertexNormals();
  const ResampleResult r = resampleMesh(sphere, withInterval(0.05f));
  ASSERT_EQ(r.points.size(), r.normals.size());
  ASSERT_EQ(r.points.size(), r.triangles.size());
  double worst_off = 0.0, worst_normal = 0.0;
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    ASSERT_GE(r.triangles[i], 0);
    bool inside = false;
    worst_off = std::max(worst_off, offSurface(sphere, r.triangles[i], r.points[i], inside));
    EXPECT_TRUE(inside) << i;
    EXPECT_NEAR(r.normals[i].norm(), 1.f, 1e-5f);
    // Radial vertex normals interpolate to nearly the radial direction.
    worst_normal = std::max(
        worst_normal,
        std::acos(std::min(1.0, static_cast<double>(r.normals[i].dot(r.points[i].normalized())))));
  }
  EXPECT_LE(worst_off, 1e-6 * 2.0);  // 1e-6 of the mesh size (diameter 2)
  EXPECT_LT(worst_normal, 0.05);
  // Flat mesh: the normal is the face normal.
  TriangleMesh plane = test::jitteredGrid(20, 20, 1.f, 0.3f, 5);
  plane.computeVertexNormals();
  const ResampleResult flat = resampleMesh(plane, withInterval(1.5f));
  for (const auto& n : flat.normals) EXPECT_NEAR(n.z(), 1.f, 1e-6f);
  // Without vertex normals the resampler computes them on the side: same answer.
  const ResampleResult bare =
      resampleMesh(test::jitteredGrid(20, 20, 1.f, 0.3f, 5), withInterval(1.5f));
  ASSERT_EQ(bare.normals.size(), flat.normals.size());
  for (std::size_t i = 0; i < bare.normals.size(); ++i)
    EXPECT_NEAR((bare.normals[i] - flat.normals[i]).norm(), 0.f, 1e-6f);
}

TEST(ResampleMesh, ComponentsBelowTheIntervalGetTheirMinimumAndAWarning) {
  const TriangleMesh big = test::jitteredGrid(20, 20, 0.1f, 0.2f, 2);  // 2 × 2
  const TriangleMesh tiny = test::jitteredGrid(1, 1, 0.01f, 0.f, 2);   // 1 cm square
  const TriangleMesh mesh =
      test::concatenate(test::concatenate(big, big, {5, 0, 0}), tiny, {-3, 0, 0});
  ASSERT_EQ(mesh.numComponents(), 3);
  const float d = 0.1f;
  const ResampleResult r = resampleMesh(mesh, withInterval(d));
  EXPECT_EQ(r.components_processed, 3u);
  EXPECT_EQ(r.components_below_interval, 1u);
  EXPECT_EQ(r.warnings.size(), 1u);
  std::size_t in_tiny = 0;
  for (const auto& p : r.points) in_tiny += p.x() < -2.f;
  EXPECT_EQ(in_tiny, 1u);
  const double per_big = (r.points.size() - 1) / 2.0;
  EXPECT_NEAR(per_big, 4.0 / (d * d), 0.1 * 4.0 / (d * d));
  ResampleParams drop = withInterval(d);
  drop.min_samples_per_component = 0;
  EXPECT_EQ(resampleMesh(mesh, drop).points.size(), r.points.size() - 1);
  ResampleParams three = withInterval(d);
  three.min_samples_per_component = 3;
  const ResampleResult r3 = resampleMesh(mesh, three);
  in_tiny = 0;
  for (const auto& p : r3.points) in_tiny += p.x() < -2.f;
  EXPECT_EQ(in_tiny, 3u);
  // d larger than the whole mesh: one sample per component.
  const ResampleResult huge = resampleMesh(mesh, withInterval(100.f));
  EXPECT_EQ(huge.points.size(), 3u);
  EXPECT_EQ(huge.components_below_interval, 3u);
}

TEST(ResampleMesh, DeterministicAcrossThreadCounts) {
  const TriangleMesh a = test::jitteredGrid(20, 20, 0.1f, 0.3f, 3);
  const TriangleMesh mesh = test::concatenate(test::concatenate(a, a, {3, 0, 0}), a, {0, 3, 0});
  const ResampleParams params = withInterval(0.07f);
  ExecutionContext one, two;
  one.num_threads = 1;
  two.num_threads = 2;
  const ResampleResult r1 = resampleMesh(mesh, params, one), r2 = resampleMesh(mesh, params, two);
  ASSERT_EQ(r1.points.size(), r2.points.size());
  for (std::size_t i = 0; i < r1.points.size(); ++i) {
    EXPECT_EQ(r1.points[i], r2.points[i]);
    EXPECT_EQ(r1.triangles[i], r2.triangles[i]);
  }
}

TEST(ResampleMesh, HolesStayEmptyAndCountFollowsTheArea) {
  const TriangleMesh mesh = test::jitteredGrid(
      40, 40, 0.05f, 0.3f, 4, [](int i, int j) { return i >= 10 && i < 30 && j >= 10 && j < 30; });
  const float d = 0.06f;
  const ResampleResult r = resampleMesh(mesh, withInterval(d));
  for (const auto& p : r.points) {
    const bool in_hole = p.x() > 0.5f + 1e-4f && p.x() < 1.5f - 1e-4f && p.y() > 0.5f + 1e-4f &&
                         p.y() < 1.5f - 1e-4f;
    EXPECT_FALSE(in_hole) << p.transpose();
  }
  const double c = mesh.totalArea() / (d * d * r.points.size());
  std::cout << "grid with a hole: " << r.points.size() << " samples, c = " << c << "\n";
  EXPECT_NEAR(c, 1.0, 0.15);
}

TEST(ResampleMesh, NonManifoldEdgeAndDegenerateTrianglesAreHandled) {
  // Two squares sharing the edge x = 0 plus a third flap on it, and a zero-area sliver.
  std::vector<Eigen::Vector3f> v{{0, 0, 0},  {0, 1, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0},
                                 {-1, 1, 0}, {0, 0, 1}, {0, 1, 1}, {0, 2, 0}};
  std::vector<Eigen::Vector3i> t{{0, 2, 3}, {0, 3, 1}, {0, 1, 5}, {0, 5, 4},
                                 {0, 1, 7}, {0, 7, 6}, {0, 1, 8}};  // last: collinear sliver
  const TriangleMesh mesh(v, t);
  ASSERT_GT(mesh.numNonManifoldEdges(), 0u);
  const float d = 0.05f;
  const ResampleResult r = resampleMesh(mesh, withInterval(d));
  EXPECT_EQ(r.skipped_degenerate, 1u);
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    EXPECT_TRUE(r.points[i].allFinite());
    EXPECT_TRUE(r.normals[i].allFinite());
    EXPECT_NE(r.triangles[i], 6);
  }
  const double c = 3.0 / (d * d * r.points.size());
  std::cout << "non-manifold fan: " << r.points.size() << " samples, c = " << c << "\n";
  EXPECT_NEAR(c, 1.0, 0.15);
}

TEST(ResampleMesh, DuplicatedVerticesAreWelded) {
  // STL style: every triangle has its own three corners.
  const TriangleMesh indexed = test::jitteredGrid(20, 20, 0.1f, 0.2f, 6);
  std::vector<Eigen::Vector3f> v;
  std::vector<Eigen::Vector3i> t;
  for (const auto& f : indexed.triangles()) {
    const int base = static_cast<int>(v.size());
    for (int k = 0; k < 3; ++k) v.push_back(indexed.vertices()[f[k]]);
    t.emplace_back(base, base + 1, base + 2);
  }
  const TriangleMesh soup(v, t);
  ASSERT_EQ(soup.numComponents(), static_cast<int>(t.size()));
  const float d = 0.08f;
  const ResampleResult welded = resampleMesh(soup, withInterval(d));
  const ResampleResult reference = resampleMesh(indexed, withInterval(d));
  EXPECT_EQ(welded.components_processed, 1u);
  EXPECT_EQ(welded.welded_vertices, v.size() - indexed.numVertices());
  EXPECT_NEAR(static_cast<double>(welded.points.size()), reference.points.size(),
              0.05 * reference.points.size());
  for (int tri : welded.triangles) EXPECT_LT(tri, static_cast<int>(t.size()));
  ResampleParams raw = withInterval(d);
  raw.weld_coincident_vertices = false;
  EXPECT_EQ(resampleMesh(soup, raw).components_processed, t.size());
}

// Fuzz regression (test/fuzz/regressions/fuzz_resample/iso_level_overflow): a mesh 1e37 units
// across at d = 1 made the iso-line level index overflow its integer conversion (undefined
// behaviour) and the level bookkeeping ask for ~1e37 entries. Refused with a message instead.
TEST(ResampleMesh, GeodesicExtentOfTooManyIntervalsIsRefused) {
  const TriangleMesh mesh({{0.f, 0.f, 0.f}, {1e37f, 0.f, 0.f}, {0.f, 1e37f, 0.f}}, {{0, 1, 2}});
  ResampleParams params;
  params.sampling_interval = 1.f;
  const ResampleResult r = resampleMesh(mesh, params);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.points.empty());
  EXPECT_NE(r.error.find("sampling_interval"), std::string::npos) << r.error;
}

}  // namespace
}  // namespace pcl_spinrec
