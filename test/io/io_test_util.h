#pragma once
// Helpers for the I/O tests: small meshes built in code and files written into the test's temp
// folder.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "pcl_spinrec/core/triangle_mesh.h"

namespace pcl_spinrec::test {

/// Writes `bytes` to <TempDir>/<name> and returns the path.
inline std::string writeTemp(const std::string& name, const std::string& bytes) {
  const std::string path = ::testing::TempDir() + "/pcl_spinrec_io_" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return path;
}

/// Reads a whole file (for truncating copies of real data).
inline std::string readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// Unit cube [0,1]^3: 8 corners (corner i = (i&1, i>>1&1, i>>2&1)) and 12 outward triangles.
inline std::vector<Eigen::Vector3f> cubeVertices() {
  std::vector<Eigen::Vector3f> v;
  for (int i = 0; i < 8; ++i) v.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  return v;
}
inline std::vector<Eigen::Vector3i> cubeTriangles() {
  return {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
          {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
}

/// Signed volume (divergence theorem): positive when the winding faces outward.
inline double signedVolume(const TriangleMesh& mesh) {
  double volume = 0.0;
  for (const auto& t : mesh.triangles())
    volume += mesh.vertices()[t[0]].cast<double>().dot(mesh.vertices()[t[1]].cast<double>().cross(
                  mesh.vertices()[t[2]].cast<double>())) /
              6.0;
  return volume;
}

/// Fraction of vertices whose normal points away from the vertex centroid (1 for a convex
/// closed shape with outward normals).
inline double fractionPointingOut(const TriangleMesh& mesh) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : mesh.vertices()) centroid += p.cast<double>();
  centroid /= static_cast<double>(mesh.numVertices());
  std::size_t out = 0;
  for (std::size_t v = 0; v < mesh.numVertices(); ++v)
    if (mesh.normals()[v].cast<double>().dot(mesh.vertices()[v].cast<double>() - centroid) > 0)
      ++out;
  return static_cast<double>(out) / static_cast<double>(mesh.numVertices());
}

/// Generalized winding number of a closed mesh at q (sum of the triangles' signed solid angles
/// over 4 pi): about 1 inside and 0 outside when the winding faces outward, -1 inside when it
/// faces inward.
inline double windingNumber(const TriangleMesh& mesh, const Eigen::Vector3d& q) {
  double total = 0.0;
  for (const auto& t : mesh.triangles()) {
    const Eigen::Vector3d a = mesh.vertices()[t[0]].cast<double>() - q;
    const Eigen::Vector3d b = mesh.vertices()[t[1]].cast<double>() - q;
    const Eigen::Vector3d c = mesh.vertices()[t[2]].cast<double>() - q;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    total += 2.0 * std::atan2(a.dot(b.cross(c)),
                              la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb);
  }
  return total / (4.0 * 3.14159265358979323846);
}

/// Fraction of (every `stride`-th) vertex normals of a closed mesh that point out of the solid:
/// the point a small step along the normal is outside (winding number < 1/2) and the point the
/// same step against it is inside. Independent of how the loader oriented anything.
inline double fractionNormalsOutOfSolid(const TriangleMesh& mesh, std::size_t stride) {
  const double step = 0.05 * mesh.resolution();
  std::size_t tested = 0, out = 0;
  for (std::size_t v = 0; v < mesh.numVertices(); v += stride) {
    const Eigen::Vector3d p = mesh.vertices()[v].cast<double>();
    const Eigen::Vector3d n = mesh.normals()[v].cast<double>();
    if (!n.allFinite()) continue;
    ++tested;
    if (windingNumber(mesh, p + step * n) < 0.5 && windingNumber(mesh, p - step * n) > 0.5) ++out;
  }
  return tested == 0 ? 0.0 : static_cast<double>(out) / static_cast<double>(tested);
}

}  // namespace pcl_spinrec::test
