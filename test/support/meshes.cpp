#include "support/meshes.h"

#include <cmath>
#include <map>
#include <utility>

namespace pcl_spinrec::test {

TriangleMesh makeGridMesh(int nx, int ny, float h) {
  std::vector<Eigen::Vector3f> v;
  std::vector<Eigen::Vector3i> t;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) v.emplace_back(i * h, j * h, 0.f);
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const int a = j * nx + i;
      t.emplace_back(a, a + 1, a + nx + 1);
      t.emplace_back(a, a + nx + 1, a + nx);
    }
  return TriangleMesh(std::move(v), std::move(t));
}

TriangleMesh makeTriangularLattice(int nx, int ny, float h) {
  std::vector<Eigen::Vector3f> v;
  std::vector<Eigen::Vector3i> t;
  const float row = h * std::sqrt(3.f) / 2.f;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) v.emplace_back(i * h + (j % 2) * 0.5f * h, j * row, 0.f);
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const int a = j * nx + i, b = a + 1, c = a + nx, d = c + 1;
      if (j % 2 == 0) {  // odd rows are shifted right by h/2
        t.emplace_back(a, b, c);
        t.emplace_back(b, d, c);
      } else {
        t.emplace_back(a, d, c);
        t.emplace_back(a, b, d);
      }
    }
  return TriangleMesh(std::move(v), std::move(t));
}

TriangleMesh makeIcosphere(float radius, int subdivisions) {
  const float g = (1.f + std::sqrt(5.f)) / 2.f;
  std::vector<Eigen::Vector3f> v = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0},
                                    {0, -1, g}, {0, 1, g}, {0, -1, -g}, {0, 1, -g},
                                    {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
  std::vector<Eigen::Vector3i> t = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (auto& p : v) p.normalize();
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> midpoint;
    auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      return midpoint[key] = static_cast<int>(v.size()) - 1;
    };
    std::vector<Eigen::Vector3i> finer;
    for (const auto& tri : t) {
      const int ab = mid(tri[0], tri[1]), bc = mid(tri[1], tri[2]), ca = mid(tri[2], tri[0]);
      finer.emplace_back(tri[0], ab, ca);
      finer.emplace_back(tri[1], bc, ab);
      finer.emplace_back(tri[2], ca, bc);
      finer.emplace_back(ab, bc, ca);
    }
    t.swap(finer);
  }
  for (auto& p : v) p *= radius;
  return TriangleMesh(std::move(v), std::move(t));
}

}  // namespace pcl_spinrec::test
