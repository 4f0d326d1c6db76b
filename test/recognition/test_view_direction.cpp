// estimateViewDirection(): the sensor side of a single-view scan from unoriented normals.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pcl_spinrec/core/pipeline.h"

namespace pcl_spinrec {
namespace {

// The part of a bumpy sphere a sensor far along `view` sees, normals with random signs.
void visibleCap(const Eigen::Vector3f& view, std::vector<Eigen::Vector3f>& points,
                std::vector<Eigen::Vector3f>& normals) {
  std::mt19937 rng(3);
  std::normal_distribution<float> g;
  std::bernoulli_distribution flip(0.5);
  while (points.size() < 3000) {
    const Eigen::Vector3f u = Eigen::Vector3f(g(rng), g(rng), g(rng)).normalized();
    if (u.dot(view) < 0.1f) continue;
    const float r = 1.f + 0.1f * std::sin(4.f * u.x());
    points.push_back(r * u + Eigen::Vector3f(5.f, -2.f, 1.f));
    normals.push_back(flip(rng) ? Eigen::Vector3f(-u) : u);
  }
}

TEST(ViewDirection, PointsTowardTheSensorWhateverTheNormalSigns) {
  for (const Eigen::Vector3f& view :
       {Eigen::Vector3f(0.f, 0.f, 1.f), Eigen::Vector3f(0.f, 0.f, -1.f),
        Eigen::Vector3f(1.f, -1.f, 0.5f).normalized()}) {
    std::vector<Eigen::Vector3f> points, normals;
    visibleCap(view, points, normals);
    const Eigen::Vector3f v = estimateViewDirection(points, normals);
    EXPECT_GT(v.dot(view), 0.95f) << v.transpose() << " for " << view.transpose();
    EXPECT_NEAR(v.norm(), 1.f, 1e-4f);
  }
}

TEST(ViewDirection, ZeroWithoutEnoughNormals) {
  std::vector<Eigen::Vector3f> points(2, Eigen::Vector3f::Zero()),
      normals(2, Eigen::Vector3f::UnitZ());
  EXPECT_EQ(estimateViewDirection(points, normals), Eigen::Vector3f::Zero());
}

}  // namespace
}  // namespace pcl_spinrec
