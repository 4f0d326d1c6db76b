#pragma once
// Oracles shared by the simulation tests: an icosphere-like sphere mesh and brute-force
// point-to-mesh distance.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <vector>

#include "pcl_spinrec/core/triangle_mesh.h"

namespace pcl_spinrec::test {

/// Octahedron subdivided `levels` times and projected onto the sphere: closed, outward.
inline TriangleMesh makeSphere(float radius, int levels) {
  std::vector<Eigen::Vector3f> v = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                    {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
  std::vector<Eigen::Vector3i> t = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                                    {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      return mid[key] = static_cast<int>(v.size()) - 1;
    };
    std::vector<Eigen::Vector3i> next;
    for (const auto& f : t) {
      const int ab = midpoint(f[0], f[1]), bc = midpoint(f[1], f[2]), ca = midpoint(f[2], f[0]);
      next.emplace_back(f[0], ab, ca);
      next.emplace_back(ab, f[1], bc);
      next.emplace_back(ca, bc, f[2]);
      next.emplace_back(ab, bc, ca);
    }
    t = std::move(next);
  }
  for (auto& p : v) p = p.normalized() * radius;
  return TriangleMesh(std::move(v), std::move(t));
}

/// Distance from p to triangle (a, b, c) (Ericson, Real-Time Collision Detection §5.1.5).
inline float pointTriangleDistance(const Eigen::Vector3f& p, const Eigen::Vector3f& a,
                                   const Eigen::Vector3f& b, const Eigen::Vector3f& c) {
  const Eigen::Vector3f ab = b - a, ac = c - a, ap = p - a;
  const float d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Eigen::Vector3f bp = p - b;
  const float d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + ab * (d1 / (d1 - d3)))).norm();
  const Eigen::Vector3f cp = p - c;
  const float d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + ac * (d2 / (d2 - d6)))).norm();
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).norm();
  const float denom = 1.f / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

/// Brute-force distance from p to the mesh transformed by T.
inline float pointMeshDistance(const Eigen::Vector3f& p, const TriangleMesh& mesh,
                               const Eigen::Matrix4f& T) {
  // Work in the model frame: the transform is rigid.
  const Eigen::Vector3f q = T.topLeftCorner<3, 3>().transpose() * (p - T.topRightCorner<3, 1>());
  float best = std::numeric_limits<float>::infinity();
  for (const auto& t : mesh.triangles()) {
    const Eigen::Vector3f& a = mesh.vertices()[t[0]];
    const Eigen::Vector3f& b = mesh.vertices()[t[1]];
    const Eigen::Vector3f& c = mesh.vertices()[t[2]];
    // Every point of the triangle is within its longest edge from a: a cheap lower bound.
    const float reach = std::sqrt(std::max((b - a).squaredNorm(), (c - a).squaredNorm()));
    if ((q - a).norm() - reach >= best) continue;
    best = std::min(best, pointTriangleDistance(q, a, b, c));
  }
  return best;
}

/// Signed volume of a closed mesh (positive when outward-oriented).
inline double signedVolume(const TriangleMesh& mesh) {
  double vol = 0.0;
  for (const auto& t : mesh.triangles()) {
    const Eigen::Vector3d a = mesh.vertices()[t[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices()[t[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices()[t[2]].cast<double>();
    vol += a.dot(b.cross(c)) / 6.0;
  }
  return vol;
}

}  // namespace pcl_spinrec::test
