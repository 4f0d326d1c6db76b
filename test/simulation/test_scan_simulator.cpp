// ScanSimulator geometry, noise, density and grid meshing against analytic oracles.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "pcl_spinrec/simulation/counter_rng.h"
#include "pcl_spinrec/simulation/mesh_builder.h"
#include "pcl_spinrec/simulation/scan_simulator.h"
#include "sim_test_helpers.h"

namespace pcl_spinrec {
namespace {

constexpr float kPi = 3.14159265358979323846f;

// A wall whose face toward the origin is the plane x = distance, centred on the x axis.
Eigen::Matrix4f wallPose(float distance, float height) {
  return poseFromXyzRpy({distance + 0.05f, 0.f, -height / 2.f}, Eigen::Vector3f::Zero());
}

ScannerParams narrowScanner(double half_fov_deg, double step_deg) {
  ScannerParams p;
  p.azimuth_min_deg = p.elevation_min_deg = -half_fov_deg;
  p.azimuth_max_deg = p.elevation_max_deg = half_fov_deg;
  p.azimuth_step_deg = p.elevation_step_deg = step_deg;
  p.seed = 7;
  return p;
}

TEST(CounterRng, NormalDrawsHaveUnitMoments) {
  double sum = 0, sum2 = 0;
  const int n = 200000;
  for (int k = 0; k < n; ++k) {
    const double x = counterNormal(3, k, 4);
    sum += x;
    sum2 += x * x;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0, 0.015);
  EXPECT_NE(counterBits(3, 0, 0), counterBits(4, 0, 0));
  EXPECT_NE(counterBits(3, 0, 0), counterBits(3, 1, 0));
}

TEST(ScannerParams, ValidateNamesTheProblem) {
  ScannerParams p;
  EXPECT_TRUE(p.validate());
  p.azimuth_step_deg = 0.0;
  std::string why;
  EXPECT_FALSE(p.validate(&why));
  EXPECT_NE(why.find("step"), std::string::npos);
  p = ScannerParams{};
  p.max_range = 0.05;
  EXPECT_FALSE(p.validate(&why));
  EXPECT_NE(why.find("range"), std::string::npos);
  p = ScannerParams{}.scaledResolution(100.0);  // 1e6 x 3.3e5 cells: refused, not allocated
  EXPECT_FALSE(p.validate(&why));
  EXPECT_NE(why.find("cells"), std::string::npos);
}

TEST(ScanSimulator, PlaneRangeNoiseHasTheModelledMeanAndSigma) {
  const float d = 3.f;
  ScanSimulator sim;
  sim.addInstance(makeBox({0.1f, 2.f, 2.f}, 0.5f), wallPose(d, 2.f));
  ScannerParams p = narrowScanner(5.0, 0.05);
  ScanGrid grid;
  ASSERT_TRUE(sim.scan(p, grid));
  double sum = 0, sum2 = 0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < grid.points.size(); ++k) {
    if (!grid.valid(static_cast<int>(k))) continue;
    const Eigen::Vector3d ray = grid.points[k].cast<double>();  // origin is 0
    const double r_true = d / (ray.x() / ray.norm());           // plane x = d along the fired ray
    const double e = ray.norm() - r_true;
    sum += e;
    sum2 += e * e;
    ++n;
  }
  ASSERT_EQ(n, grid.rays);
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_LT(std::abs(mean), 0.2 * p.range_noise_sigma) << "mean " << mean;
  EXPECT_NEAR(sd, p.range_noise_sigma, 0.1 * p.range_noise_sigma) << "sd " << sd;
}

TEST(ScanSimulator, NoiseGrowsWithRangeWhenAsked) {
  ScannerParams p;
  p.range_noise_per_metre = 0.001;
  p.incidence_noise_gain = 1.0;
  EXPECT_DOUBLE_EQ(p.noiseSigma(0.0, 0.0), p.range_noise_sigma);
  EXPECT_NEAR(p.noiseSigma(10.0, 0.0), p.range_noise_sigma + 0.01, 1e-12);
  EXPECT_NEAR(p.noiseSigma(0.0, kPi / 3), 2.0 * p.range_noise_sigma, 1e-9);  // 1/cos 60° = 2
}

TEST(ScanSimulator, NoiseFreeHitsLieOnASphere) {
  const float radius = 0.5f;
  const Eigen::Vector3f center(3.f, 0.2f, -0.1f);
  ScanSimulator sim;
  const TriangleMesh sphere = test::makeSphere(radius, 5);
  sim.addInstance(sphere, poseFromXyzRpy(center, Eigen::Vector3f::Zero()));
  // The tessellation lies inside the sphere, at least as deep as its deepest face plane.
  float deepest = 0.f;
  for (std::size_t t = 0; t < sphere.numTriangles(); ++t) {
    const Eigen::Vector3f& a = sphere.vertices()[sphere.triangles()[t][0]];
    deepest = std::max(deepest, radius - std::abs(sphere.faceNormal(static_cast<int>(t)).dot(a)));
  }
  ASSERT_LT(deepest, 1e-3f);
  ScannerParams p = narrowScanner(12.0, 0.1);
  p.range_noise_sigma = 0.0;
  p.angular_jitter = 0.0;
  ScanGrid grid;
  ASSERT_TRUE(sim.scan(p, grid));
  ASSERT_GT(grid.returns, 1000u);
  for (std::size_t k = 0; k < grid.points.size(); ++k) {
    if (!grid.valid(static_cast<int>(k))) continue;
    const float e = (grid.points[k] - center).norm() - radius;
    ASSERT_LE(e, 5e-5f);  // float round-off of the hit at 3 m
    ASSERT_GE(e, -deepest - 5e-5f);
  }
  EXPECT_EQ(grid.backface_hits, 0u);
}

TEST(ScanSimulator, BoxBehindABoxIsOccluded) {
  ScanSimulator sim;
  const int front = sim.addInstance(makeBox({0.1f, 0.4f, 0.4f}, 0.1f),
                                    poseFromXyzRpy({2.f, 0.f, -0.2f}, Eigen::Vector3f::Zero()));
  const int back = sim.addInstance(makeBox({0.1f, 0.4f, 0.4f}, 0.1f),
                                   poseFromXyzRpy({4.f, 0.f, -0.2f}, Eigen::Vector3f::Zero()));
  ScanGrid grid;
  std::vector<InstanceScanStats> stats;
  ASSERT_TRUE(sim.scan(narrowScanner(8.0, 0.1), grid, &stats));
  EXPECT_GT(stats[front].points, 0u);
  EXPECT_EQ(stats[back].points, 0u);
  EXPECT_GT(stats[back].unoccluded_points, 0u);
  EXPECT_DOUBLE_EQ(stats[back].visibleFraction(), 0.0);
  EXPECT_DOUBLE_EQ(stats[front].visibleFraction(), 1.0);
}

// §4.1: vertex density falls with the squared distance from the scanner.
TEST(ScanSimulator, DensityFollowsInverseSquareOfRange) {
  ScanSimulator sim;
  const float side = 0.5f;
  std::vector<int> labels;
  for (const auto& [dist, az] : {std::pair<float, float>{2.f, -20.f}, {7.f, 20.f}}) {
    const float a = az * kPi / 180.f;
    // Plate facing the origin: its thin axis x turned toward the scanner.
    Eigen::Matrix4f T = poseFromXyzRpy(
        {(dist + 0.01f) * std::cos(a), (dist + 0.01f) * std::sin(a), -side / 2.f}, {0.f, 0.f, a});
    labels.push_back(sim.addInstance(makeBox({0.02f, side, side}, 0.1f), T));
  }
  ScannerParams p;
  p.azimuth_step_deg = p.elevation_step_deg = 0.05;
  p.elevation_min_deg = -8.0;
  p.elevation_max_deg = 8.0;
  double density[2];
  for (int i = 0; i < 2; ++i) {
    p.azimuth_min_deg = i == 0 ? -28.0 : 16.0;
    p.azimuth_max_deg = i == 0 ? -12.0 : 24.0;
    ScanGrid grid;
    std::vector<InstanceScanStats> stats;
    ASSERT_TRUE(sim.scan(p, grid, &stats));
    density[i] = stats[labels[i]].points / (side * side);
  }
  const double ratio = density[0] / density[1];
  EXPECT_NEAR(ratio, 12.25, 0.15 * 12.25)
      << "points/m^2 at 2 m: " << density[0] << ", at 7 m: " << density[1];
}

TEST(ScanSimulator, SameSeedSameBytesAcrossThreadCountsOtherSeedOtherNoise) {
  ScanSimulator sim;
  sim.addInstance(test::makeSphere(0.4f, 3),
                  poseFromXyzRpy({2.f, 0.f, 0.f}, Eigen::Vector3f::Zero()));
  sim.addInstance(makeBox({0.1f, 3.f, 3.f}, 0.5f), wallPose(3.f, 3.f));
  ScannerParams p = narrowScanner(10.0, 0.1);
  ScanGrid a, b, c;
  p.num_threads = 1;
  ASSERT_TRUE(sim.scan(p, a));
  p.num_threads = 2;
  ASSERT_TRUE(sim.scan(p, b));
  ASSERT_EQ(a.points.size(), b.points.size());
  EXPECT_EQ(std::memcmp(a.points.data(), b.points.data(), a.points.size() * sizeof(a.points[0])),
            0);
  EXPECT_EQ(a.labels, b.labels);
  p.seed = 8;
  ASSERT_TRUE(sim.scan(p, c));
  std::size_t differ = 0, both = 0;
  for (std::size_t k = 0; k < a.points.size(); ++k) {
    if (!a.valid(static_cast<int>(k)) || !c.valid(static_cast<int>(k))) continue;
    ++both;
    differ += a.points[k] != c.points[k];
  }
  ASSERT_GT(both, 1000u);
  EXPECT_GT(differ, both * 99 / 100);
}

TEST(ScanMesh, PlaneFillingTheViewIsOneManifoldSheet) {
  ScanSimulator sim;
  sim.addInstance(makeBox({0.1f, 4.f, 4.f}, 0.5f), wallPose(3.f, 4.f));
  ScannerParams p = narrowScanner(6.0, 0.1);
  ScanGrid grid;
  ASSERT_TRUE(sim.scan(p, grid));
  const ScanMesh m = meshScanGrid(grid, ScanMeshParams{});
  const std::size_t w = grid.width, h = grid.height;
  EXPECT_EQ(m.mesh.numTriangles(), 2 * (w - 1) * (h - 1));
  EXPECT_EQ(m.mesh.numVertices(), w * h);
  EXPECT_EQ(m.mesh.numNonManifoldEdges(), 0u);
  EXPECT_EQ(m.mesh.numBoundaryEdges(), 2 * (w - 1) + 2 * (h - 1));
  EXPECT_EQ(m.mesh.numComponents(), 1);
  // Triangles face the scanner.
  for (std::size_t t = 0; t < m.mesh.numTriangles(); ++t)
    ASSERT_LT(m.mesh.faceNormal(static_cast<int>(t)).x(), 0.f);
}

TEST(ScanMesh, NoTriangleSpansADepthJump) {
  ScanSimulator sim;
  const int box = sim.addInstance(makeBox({0.3f, 0.5f, 0.5f}, 0.05f),
                                  poseFromXyzRpy({2.f, 0.f, -0.25f}, Eigen::Vector3f::Zero()));
  sim.addInstance(makeBox({0.1f, 4.f, 4.f}, 0.5f), wallPose(3.f, 4.f));
  ScanGrid grid;
  ASSERT_TRUE(sim.scan(narrowScanner(12.0, 0.1), grid));
  const ScanMesh m = meshScanGrid(grid, ScanMeshParams{});
  ASSERT_GT(m.mesh.numTriangles(), 1000u);
  std::size_t mixed = 0, on_box = 0;
  for (const auto& t : m.mesh.triangles()) {
    const int l0 = m.vertex_label[t[0]], l1 = m.vertex_label[t[1]], l2 = m.vertex_label[t[2]];
    mixed += !(l0 == l1 && l1 == l2);
    on_box += l0 == box;
  }
  EXPECT_EQ(mixed, 0u);
  EXPECT_GT(on_box, 100u);
  EXPECT_EQ(m.mesh.numNonManifoldEdges(), 0u);
  EXPECT_EQ(m.mesh.numComponents(), 2);  // the box front and the wall with a box-shaped hole
}

}  // namespace
}  // namespace pcl_spinrec
