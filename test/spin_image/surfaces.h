#pragma once
// Small synthetic surfaces with exact normals for the spin-image tests.

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

namespace pcl_spinrec::test {

struct OrientedPoints {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;
};

/// Height field z = a sin(3x) cos(2y) on an n x n grid of spacing h centred at the origin, with
/// its analytic unit normals.
inline OrientedPoints bumpySurface(int n = 40, float h = 0.02f, float a = 0.05f) {
  OrientedPoints s;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const float x = (i - n / 2) * h;
      const float y = (j - n / 2) * h;
      const float z = a * std::sin(3 * x) * std::cos(2 * y);
      const float fx = 3 * a * std::cos(3 * x) * std::cos(2 * y);
      const float fy = -2 * a * std::sin(3 * x) * std::sin(2 * y);
      s.points.emplace_back(x, y, z);
      s.normals.push_back(Eigen::Vector3f(-fx, -fy, 1).normalized());
    }
  }
  return s;
}

/// Random rigid motion (seeded).
inline Eigen::Isometry3f randomMotion(std::mt19937& rng) {
  std::normal_distribution<float> g(0.f, 1.f);
  const Eigen::Quaternionf q(g(rng), g(rng), g(rng), g(rng));
  Eigen::Isometry3f T = Eigen::Isometry3f::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3f(g(rng), g(rng), g(rng)) * 2.f;
  return T;
}

inline OrientedPoints transformed(const OrientedPoints& s, const Eigen::Isometry3f& T) {
  OrientedPoints out;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    out.points.push_back(T * s.points[i]);
    out.normals.push_back(T.linear() * s.normals[i]);
  }
  return out;
}

}  // namespace pcl_spinrec::test
