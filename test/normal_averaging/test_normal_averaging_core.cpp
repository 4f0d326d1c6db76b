// Normal averaging core (paper §4.2), no PCL.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "pcl_spinrec/core/normal_averaging.h"
#include "support/meshes.h"

namespace pcl_spinrec {
namespace {

double meanAngleDeg(const std::vector<Eigen::Vector3f>& normals, const Eigen::Vector3f& truth) {
  double sum = 0.0;
  for (const auto& n : normals) sum += std::acos(std::min(1.f, std::abs(n.dot(truth))));
  return sum / normals.size() * 180.0 / M_PI;
}

std::vector<Eigen::Vector3f> noisyUpNormals(std::size_t n, float sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.f, sigma);
  std::vector<Eigen::Vector3f> normals(n);
  for (auto& normal : normals) normal = Eigen::Vector3f(noise(rng), noise(rng), 1.f).normalized();
  return normals;
}

TEST(NormalAveragingCore, SpreadOnNoisyPlaneFallsWithEachIteration) {
  const TriangleMesh grid = test::makeGridMesh(40, 40, 0.01f);
  const auto noisy = noisyUpNormals(grid.numVertices(), 0.3f, 7);
  const NeighborGraph graph = NeighborGraph::fromMesh(grid);
  double previous = meanAngleDeg(noisy, Eigen::Vector3f::UnitZ());
  EXPECT_GT(previous, 10.0);  // the input really is noisy
  for (int k = 1; k <= 6; ++k) {
    NormalAveragingParams params;
    params.iterations = k;
    const auto result = averageNormals(noisy, graph, params);
    const double spread = meanAngleDeg(result.normals, Eigen::Vector3f::UnitZ());
    EXPECT_LT(spread, previous) << "iteration " << k;
    previous = spread;
  }
  EXPECT_LT(previous, 4.0);
}

TEST(NormalAveragingCore, CleanSphereNormalsBarelyMove) {
  TriangleMesh sphere = test::makeIcosphere(1.f, 4);  // ~2.5k vertices, edge ~0.06
  std::vector<Eigen::Vector3f> exact;
  for (const auto& p : sphere.vertices()) exact.push_back(p.normalized());
  NormalAveragingParams params;
  params.iterations = 3;
  const auto result = averageNormals(exact, NeighborGraph::fromMesh(sphere), params);
  double max_deg = 0.0, mean_deg = 0.0;
  for (std::size_t v = 0; v < exact.size(); ++v) {
    const double deg = std::acos(std::min(1.f, result.normals[v].dot(exact[v]))) * 180.0 / M_PI;
    max_deg = std::max(max_deg, deg);
    mean_deg += deg / exact.size();
  }
  // Bounded by the mesh's angular resolution (an edge spans resolution/radius radians): valence-5
  // vertices of the icosphere tilt their neighbours slightly, regular ones do not move at all.
  const double edge_deg = sphere.resolution() * 180.0 / M_PI;
  EXPECT_LT(max_deg, 0.25 * edge_deg);
  EXPECT_LT(mean_deg, 0.05 * edge_deg);
}

TEST(NormalAveragingCore, NaNNormalsStayNaNAndAreSkipped) {
  const TriangleMesh grid = test::makeGridMesh(5, 5, 1.f);
  auto normals = noisyUpNormals(grid.numVertices(), 0.2f, 3);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  normals[12] = Eigen::Vector3f::Constant(nan);
  NormalAveragingParams params;
  const auto result = averageNormals(normals, NeighborGraph::fromMesh(grid), params);
  EXPECT_EQ(result.nan_normals, 1u);
  EXPECT_TRUE(std::isnan(result.normals[12].x()));
  for (std::size_t v = 0; v < normals.size(); ++v) {
    if (v != 12) {
      EXPECT_TRUE(result.normals[v].allFinite()) << v;
    }
  }

  // Skipped as a neighbour: same as removing vertex 12 from the graph.
  NeighborGraph without;
  const NeighborGraph full = NeighborGraph::fromMesh(grid);
  for (std::size_t v = 0; v < full.size(); ++v) {
    std::vector<int> list;
    for (int u : full.neighbors(static_cast<int>(v)))
      if (u != 12) list.push_back(u);
    without.addNode(list);
  }
  const auto reference = averageNormals(normals, without, params);
  for (std::size_t v = 0; v < normals.size(); ++v) {
    if (v != 12) {
      EXPECT_TRUE(result.normals[v].isApprox(reference.normals[v], 1e-6f)) << v;
    }
  }
}

TEST(NormalAveragingCore, OrientationStaysConsistentForUnorientedInput) {
  const TriangleMesh grid = test::makeGridMesh(10, 10, 1.f);
  auto normals = noisyUpNormals(grid.numVertices(), 0.1f, 5);
  for (std::size_t v = 0; v < normals.size(); v += 3) normals[v] = -normals[v];  // flipped
  NormalAveragingParams params;
  params.iterations = 2;
  const auto result = averageNormals(normals, NeighborGraph::fromMesh(grid), params);
  for (std::size_t v = 0; v < normals.size(); ++v) {
    EXPECT_GT(result.normals[v].dot(normals[v]), 0.9f) << v;  // kept its own hemisphere
    EXPECT_NEAR(result.normals[v].norm(), 1.f, 1e-5f);
  }
}

TEST(NormalAveragingCore, ZeroIterationsCopiesAndBadParamsAreRejected) {
  const TriangleMesh grid = test::makeGridMesh(4, 4, 1.f);
  const auto normals = noisyUpNormals(grid.numVertices(), 0.2f, 9);
  NormalAveragingParams params;
  params.iterations = 0;
  EXPECT_EQ(averageNormals(normals, NeighborGraph::fromMesh(grid), params).normals, normals);
  params.iterations = -1;
  std::string why;
  EXPECT_FALSE(params.validate(&why));
  EXPECT_NE(why.find("iterations"), std::string::npos);
  EXPECT_TRUE(averageNormals(normals, NeighborGraph::fromMesh(grid), params).normals.empty());
  // Graph of the wrong size: empty result, no crash.
  params.iterations = 1;
  EXPECT_TRUE(averageNormals(normals, NeighborGraph{}, params).normals.empty());
}

TEST(NormalAveragingCore, SameResultForOneAndTwoThreads) {
  const TriangleMesh grid = test::makeGridMesh(30, 30, 1.f);
  const auto normals = noisyUpNormals(grid.numVertices(), 0.3f, 11);
  NormalAveragingParams params;
  params.iterations = 3;
  const NeighborGraph graph = NeighborGraph::fromMesh(grid);
  EXPECT_EQ(averageNormals(normals, graph, params, 1).normals,
            averageNormals(normals, graph, params, 2).normals);
}

TEST(NormalAveragingCore, MeshOverloadComputesMissingNormals) {
  const TriangleMesh sphere = test::makeIcosphere(2.f, 2);
  ASSERT_FALSE(sphere.hasNormals());
  const auto result = averageNormals(sphere, NormalAveragingParams{});
  ASSERT_EQ(result.normals.size(), sphere.numVertices());
  for (std::size_t v = 0; v < sphere.numVertices(); ++v)
    EXPECT_GT(result.normals[v].dot(sphere.vertices()[v].normalized()), 0.99f);
}

}  // namespace
}  // namespace pcl_spinrec
