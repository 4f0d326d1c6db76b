// TriangleMesh core (no PCL): topology, components, resolution, normals, cleaning, merging.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <random>
#include <tuple>

#include "pcl_spinrec/core/triangle_mesh.h"

namespace pcl_spinrec {
namespace {

// Unit cube [0,1]^3 with outward counter-clockwise triangles.
TriangleMesh makeCube(const Eigen::Vector3f& offset = Eigen::Vector3f::Zero()) {
  std::vector<Eigen::Vector3f> v;
  for (int i = 0; i < 8; ++i)
    v.emplace_back(Eigen::Vector3f(i & 1, (i >> 1) & 1, (i >> 2) & 1) + offset);
  const std::vector<Eigen::Vector3i> t = {
      {0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6},   // z = 0, z = 1
      {0, 1, 4}, {1, 5, 4}, {2, 6, 3}, {3, 6, 7},   // y = 0, y = 1
      {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};  // x = 0, x = 1
  return TriangleMesh(v, t);
}

// n x n vertex grid in the z = 0 plane with spacing h.
TriangleMesh makeGrid(int n, float h) {
  std::vector<Eigen::Vector3f> v;
  std::vector<Eigen::Vector3i> t;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) v.emplace_back(i * h, j * h, 0.f);
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i;
      t.emplace_back(a, a + 1, a + n + 1);
      t.emplace_back(a, a + n + 1, a + n);
    }
  return TriangleMesh(v, t);
}

TEST(TriangleMeshCore, CubeTopologyIsClosedAndManifold) {
  const TriangleMesh cube = makeCube();
  EXPECT_EQ(cube.numVertices(), 8u);
  EXPECT_EQ(cube.numTriangles(), 12u);
  EXPECT_EQ(cube.numEdges(), 18u);  // Euler: V - E + F = 2
  EXPECT_EQ(cube.numBoundaryEdges(), 0u);
  EXPECT_EQ(cube.numNonManifoldEdges(), 0u);
  EXPECT_EQ(cube.numComponents(), 1);
  EXPECT_TRUE(cube.isComponentClosed(0));
  for (int t = 0; t < 12; ++t)
    for (int k = 0; k < 3; ++k) EXPECT_GE(cube.triangleNeighbors(t)[k], 0);
  EXPECT_NEAR(cube.totalArea(), 6.0, 1e-6);
  // Edges are 12 of length 1 and 6 diagonals of sqrt(2): the median is 1.
  EXPECT_FLOAT_EQ(cube.resolution(), 1.f);
}

TEST(TriangleMeshCore, OneRingsAreSortedAndSymmetric) {
  const TriangleMesh grid = makeGrid(5, 0.5f);
  for (int v = 0; v < static_cast<int>(grid.numVertices()); ++v) {
    const IndexRange ring = grid.vertexNeighbors(v);
    EXPECT_TRUE(std::is_sorted(ring.begin(), ring.end()));
    for (int u : ring) {
      const IndexRange back = grid.vertexNeighbors(u);
      EXPECT_TRUE(std::binary_search(back.begin(), back.end(), v));
    }
  }
  // Interior vertex of this triangulation has 6 neighbours and 6 triangles.
  EXPECT_EQ(grid.vertexNeighbors(12).size(), 6u);
  EXPECT_EQ(grid.vertexTriangles(12).size(), 6u);
  EXPECT_EQ(grid.numBoundaryEdges(), 16u);
  EXPECT_FALSE(grid.isComponentClosed(0));
  EXPECT_FLOAT_EQ(grid.resolution(), 0.5f);
}

TEST(TriangleMeshCore, ComponentsAreCounted) {
  const TriangleMesh a = makeCube();
  const TriangleMesh b = makeCube(Eigen::Vector3f(5, 0, 0));
  std::vector<Eigen::Vector3f> v = a.vertices();
  v.insert(v.end(), b.vertices().begin(), b.vertices().end());
  v.emplace_back(9.f, 9.f, 9.f);  // isolated vertex
  std::vector<Eigen::Vector3i> t = a.triangles();
  for (auto tri : b.triangles()) t.push_back(tri + Eigen::Vector3i::Constant(8));
  const TriangleMesh two(v, t);
  EXPECT_EQ(two.numComponents(), 3);
  EXPECT_EQ(two.vertexComponents()[0], 0);
  EXPECT_EQ(two.vertexComponents()[8], 1);
  EXPECT_EQ(two.vertexComponents()[16], 2);
  EXPECT_EQ(two.triangleComponents()[12], 1);
}

TEST(TriangleMeshCore, NormalsPointOutwardAfterOrientation) {
  // Cube with every triangle reversed: orientOutward() must flip it back.
  TriangleMesh cube = makeCube();
  std::vector<Eigen::Vector3i> reversed = cube.triangles();
  for (auto& tri : reversed) std::swap(tri[1], tri[2]);
  TriangleMesh inside_out(cube.vertices(), reversed);
  EXPECT_EQ(inside_out.orientOutward(), 1u);
  const Eigen::Vector3f center(0.5f, 0.5f, 0.5f);
  for (std::size_t v = 0; v < 8; ++v) {
    const Eigen::Vector3f radial = (inside_out.vertices()[v] - center).normalized();
    // Area weighting tilts corner normals (a corner touches 1 or 2 triangles per face), but
    // each must point outward, near the corner's diagonal.
    EXPECT_GT(inside_out.normals()[v].dot(radial), 0.9f);
  }
  // Already outward: nothing flips.
  EXPECT_EQ(cube.orientOutward(), 0u);
  // Flipped triangle neighbours stay consistent: neighbour across edge k shares that edge.
  for (int t = 0; t < 12; ++t) {
    const auto& tri = inside_out.triangles()[t];
    for (int k = 0; k < 3; ++k) {
      const auto& other = inside_out.triangles()[inside_out.triangleNeighbors(t)[k]];
      int shared = 0;
      for (int c = 0; c < 3; ++c) shared += (other[c] == tri[k]) + (other[c] == tri[(k + 1) % 3]);
      EXPECT_EQ(shared, 2);
    }
  }
}

TEST(TriangleMeshCore, NormalsTowardViewpoint) {
  TriangleMesh grid = makeGrid(4, 1.f);
  grid.orientNormalsToward(Eigen::Vector3f(1, 1, -10));
  for (const auto& n : grid.normals()) EXPECT_NEAR(n.z(), -1.f, 1e-6f);
  grid.orientNormalsToward(Eigen::Vector3f(1, 1, 10));
  for (const auto& n : grid.normals()) EXPECT_NEAR(n.z(), 1.f, 1e-6f);
}

TEST(TriangleMeshCore, IsolatedVertexNormalIsNaN) {
  std::vector<Eigen::Vector3f> v = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 5, 5}};
  TriangleMesh mesh(v, {{0, 1, 2}});
  mesh.computeVertexNormals();
  EXPECT_TRUE(mesh.normals()[0].allFinite());
  EXPECT_TRUE(std::isnan(mesh.normals()[3].x()));
}

TEST(TriangleMeshCore, CleanDropsAndCountsBadInput) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<Eigen::Vector3f> v = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {nan, 0, 0},
                                    {2, 0, 0}, {1, 1, 0}, {7, 7, 7}};
  std::vector<Eigen::Vector3i> t = {
      {0, 1, 2},   // good
      {1, 4, 5},   // good
      {2, 1, 0},   // duplicate of the first (other order)
      {0, 3, 1},   // uses the non-finite vertex
      {0, 1, 9},   // out of range
      {-1, 0, 1},  // out of range
      {0, 0, 1},   // repeated index
      {0, 1, 4},   // collinear: zero area
  };
  const MeshCleanReport r = cleanTriangleSoup(v, t);
  EXPECT_EQ(r.nonfinite_vertices, 1u);
  EXPECT_EQ(r.nonfinite_triangles, 1u);
  EXPECT_EQ(r.out_of_range_triangles, 2u);
  EXPECT_EQ(r.degenerate_triangles, 2u);
  EXPECT_EQ(r.duplicate_triangles, 1u);
  EXPECT_EQ(r.isolated_vertices, 1u);  // (7,7,7)
  ASSERT_EQ(t.size(), 2u);
  ASSERT_EQ(v.size(), 6u);
  // Indices were remapped past the dropped vertex: (1,4,5) -> (1,3,4).
  EXPECT_EQ(t[1], Eigen::Vector3i(1, 3, 4));
  EXPECT_NE(r.summary().find("non-finite"), std::string::npos);
}

TEST(TriangleMeshCore, NonManifoldEdgeIsKeptAndReported) {
  // Three triangles on the edge (0,1).
  std::vector<Eigen::Vector3f> v = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
  std::vector<Eigen::Vector3i> t = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  const MeshCleanReport r = cleanTriangleSoup(v, t);
  EXPECT_EQ(r.non_manifold_edges, 1u);
  EXPECT_EQ(t.size(), 3u);
  const TriangleMesh mesh(v, t);
  EXPECT_EQ(mesh.numNonManifoldEdges(), 1u);
  EXPECT_EQ(mesh.numComponents(), 1);
  for (int tri = 0; tri < 3; ++tri) EXPECT_GE(mesh.triangleNeighbors(tri)[0], 0);
}

TEST(TriangleMeshCore, MergeCoincidentVerticesConnectsASoup) {
  // A cube as an STL-like soup: 36 corners, 12 triangles, no sharing.
  const TriangleMesh cube = makeCube();
  std::vector<Eigen::Vector3f> v;
  std::vector<Eigen::Vector3i> t;
  for (const auto& tri : cube.triangles()) {
    const int base = static_cast<int>(v.size());
    for (int k = 0; k < 3; ++k) v.push_back(cube.vertices()[tri[k]]);
    t.emplace_back(base, base + 1, base + 2);
  }
  std::vector<Eigen::Vector3f> v_exact = v;
  std::vector<Eigen::Vector3i> t_exact = t;
  EXPECT_EQ(mergeCoincidentVertices(v_exact, t_exact, 0.f), 28u);
  EXPECT_EQ(TriangleMesh(v_exact, t_exact).numComponents(), 1);

  // With a tolerance, slightly perturbed copies merge too.
  for (std::size_t i = 0; i < v.size(); ++i) v[i] += Eigen::Vector3f::Constant(1e-5f * (i % 3));
  EXPECT_EQ(mergeCoincidentVertices(v, t, 1e-4f), 28u);
  const TriangleMesh merged(v, t);
  EXPECT_EQ(merged.numVertices(), 8u);
  EXPECT_EQ(merged.numBoundaryEdges(), 0u);
}

// Exact merging against a plain reference (a std::map on the coordinates, first appearance
// kept): repeated vertices, +0 and -0, infinities and NaNs (equal to nothing) in random order.
TEST(TriangleMeshCore, ExactMergeMatchesAReferenceOnDuplicatesZerosAndNaNs) {
  std::mt19937 rng(7);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const std::vector<float> values = {0.f, -0.f, 1.f, 2.5f, -3.f, inf, nan};
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Eigen::Vector3f> v;
    for (int i = 0; i < 300; ++i)
      v.emplace_back(values[rng() % values.size()], values[rng() % values.size()],
                     values[rng() % 3]);
    std::vector<Eigen::Vector3i> t;
    for (int i = 0; i + 2 < 300; i += 3) t.emplace_back(i, i + 1, i + 2);
    // Reference: a key of the folded coordinates; NaN vertices get a key of their own.
    std::map<std::tuple<float, float, float, int>, int> first;
    std::vector<int> remap(v.size());
    std::vector<Eigen::Vector3f> expected;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const bool has_nan = v[i].hasNaN();  // (NaN itself would break the map's ordering)
      const Eigen::Vector3f folded = has_nan ? Eigen::Vector3f::Zero() : v[i];
      const auto key = std::make_tuple(folded.x() + 0.f, folded.y() + 0.f, folded.z() + 0.f,
                                       has_nan ? static_cast<int>(i) : -1);
      const auto [it, inserted] = first.emplace(key, static_cast<int>(expected.size()));
      if (inserted) expected.push_back(v[i]);
      remap[i] = it->second;
    }
    std::vector<Eigen::Vector3i> expected_t;
    for (const auto& tri : t) {
      const Eigen::Vector3i m(remap[tri[0]], remap[tri[1]], remap[tri[2]]);
      if (m[0] != m[1] && m[1] != m[2] && m[0] != m[2]) expected_t.push_back(m);
    }
    std::vector<Eigen::Vector3f> got = v;
    std::vector<Eigen::Vector3i> got_t = t;
    EXPECT_EQ(mergeCoincidentVertices(got, got_t, 0.f), v.size() - expected.size());
    ASSERT_EQ(got.size(), expected.size());
    for (std::size_t i = 0; i < got.size(); ++i)
      EXPECT_TRUE(std::memcmp(got[i].data(), expected[i].data(), sizeof(float) * 3) == 0) << i;
    EXPECT_EQ(got_t, expected_t);
  }
}

// Fuzz regression (test/fuzz/regressions/fuzz_resample/): with a tolerance, a NaN vertex or
// one far beyond tolerance * 2^63 made the cell index conversion overflow (undefined
// behaviour; the sanitizer build stops on the int64 overflow of the neighbouring-cell index).
// Such vertices are now never merged (non-finite) or clamp to a shared far cell (huge), and
// the distance test still decides.
TEST(TriangleMeshCore, MergeWithToleranceSurvivesNonFiniteAndFarVertices) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<Eigen::Vector3f> v = {{0, 0, 0},   {1, 0, 0},         {0, 1, 0},
                                    {nan, 0, 0}, {1e30f, 0, 0},     {-1e30f, 2e30f, 0},
                                    {inf, 0, 0}, {1e30f, 0, 1e-4f}, {0, 0, 1e-4f}};
  std::vector<Eigen::Vector3i> t = {{0, 1, 2}, {3, 1, 2}, {4, 5, 6}, {7, 8, 1}};
  // Merged: 7 into 4 (1e-4 apart, tolerance 1e-3) and 8 into 0; nothing else.
  EXPECT_EQ(mergeCoincidentVertices(v, t, 1e-3f), 2u);
  ASSERT_EQ(v.size(), 7u);
  EXPECT_TRUE(std::isnan(v[3].x()));
  EXPECT_EQ(v[4], Eigen::Vector3f(1e30f, 0, 0));
  EXPECT_EQ(v[5], Eigen::Vector3f(-1e30f, 2e30f, 0));
  EXPECT_EQ(v[6].x(), inf);
  // The last triangle became (4, 0, 1); the others keep their indices.
  ASSERT_EQ(t.size(), 4u);
  EXPECT_EQ(t[3], Eigen::Vector3i(4, 0, 1));
  // A tiny tolerance on ordinary coordinates overflows the same way without the clamp.
  std::vector<Eigen::Vector3f> w = {{1.f, 2.f, 3.f}, {1.f, 2.f, 3.f}, {3.f, 2.f, 1.f}};
  std::vector<Eigen::Vector3i> u = {{0, 1, 2}};
  EXPECT_EQ(mergeCoincidentVertices(w, u, 1e-30f), 1u);
  EXPECT_TRUE(u.empty());  // the triangle became degenerate
}

TEST(TriangleMeshCore, EmptyMesh) {
  const TriangleMesh empty;
  EXPECT_TRUE(empty.empty());
  EXPECT_EQ(empty.numComponents(), 0);
  EXPECT_EQ(empty.resolution(), 0.f);
  const TriangleMesh points_only({{0, 0, 0}, {1, 0, 0}}, {});
  EXPECT_EQ(points_only.numComponents(), 2);
  EXPECT_EQ(points_only.resolution(), 0.f);
}

}  // namespace
}  // namespace pcl_spinrec
