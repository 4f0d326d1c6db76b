#pragma once
// Synthetic meshes for the fast_marching tests and the accuracy bench (header-only, std+Eigen).

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "pcl_spinrec/core/triangle_mesh.h"

namespace pcl_spinrec::test {

/// Flat nx × ny grid with spacing h, every vertex jittered by up to ±jitter·h per axis and each
/// cell split along a random diagonal: an irregular triangulation full of obtuse triangles.
/// Cells listed in `skip(i, j)` are left out (holes).
template <typename Skip>
TriangleMesh jitteredGrid(int nx, int ny, float h, float jitter, std::uint32_t seed, Skip skip) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> offset(-jitter * h, jitter * h);
  std::bernoulli_distribution flip(0.5);
  std::vector<Eigen::Vector3f> v;
  // Vertices on the outer border or next to a skipped cell stay on the grid, so the domain
  // (and any hole) keeps its exact rectangular shape for the oracles.
  auto on_hole = [&](int i, int j) {
    for (int cj = j - 1; cj <= j; ++cj)
      for (int ci = i - 1; ci <= i; ++ci)
        if (ci >= 0 && cj >= 0 && ci < nx && cj < ny && skip(ci, cj)) return true;
    return false;
  };
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const bool fixed = on_hole(i, j);
      const bool border_x = fixed || i == 0 || i == nx;
      const bool border_y = fixed || j == 0 || j == ny;
      const float dx = offset(rng), dy = offset(rng);
      v.emplace_back(i * h + (border_x ? 0.f : dx), j * h + (border_y ? 0.f : dy), 0.f);
    }
  std::vector<Eigen::Vector3i> t;
  auto id = [&](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const bool diagonal = flip(rng);
      if (skip(i, j)) continue;
      if (diagonal) {
        t.emplace_back(id(i, j), id(i + 1, j), id(i + 1, j + 1));
        t.emplace_back(id(i, j), id(i + 1, j + 1), id(i, j + 1));
      } else {
        t.emplace_back(id(i, j), id(i + 1, j), id(i, j + 1));
        t.emplace_back(id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
      }
    }
  return TriangleMesh(std::move(v), std::move(t));
}

inline TriangleMesh jitteredGrid(int nx, int ny, float h, float jitter, std::uint32_t seed) {
  return jitteredGrid(nx, ny, h, jitter, seed, [](int, int) { return false; });
}

/// Latitude-longitude sphere (skinny and obtuse triangles near the poles), radius r.
inline TriangleMesh uvSphere(int stacks, int slices, float r) {
  std::vector<Eigen::Vector3f> v{{0.f, 0.f, r}};
  for (int i = 1; i < stacks; ++i) {
    const double phi = M_PI * i / stacks;
    for (int j = 0; j < slices; ++j) {
      const double theta = 2.0 * M_PI * j / slices;
      v.emplace_back(r * std::sin(phi) * std::cos(theta), r * std::sin(phi) * std::sin(theta),
                     r * std::cos(phi));
    }
  }
  v.emplace_back(0.f, 0.f, -r);
  const int south = static_cast<int>(v.size()) - 1;
  auto id = [&](int ring, int j) { return 1 + ring * slices + ((j % slices) + slices) % slices; };
  std::vector<Eigen::Vector3i> t;
  for (int j = 0; j < slices; ++j) t.emplace_back(0, id(0, j), id(0, j + 1));
  for (int i = 0; i + 1 < stacks - 1; ++i)
    for (int j = 0; j < slices; ++j) {
      t.emplace_back(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      t.emplace_back(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  for (int j = 0; j < slices; ++j) t.emplace_back(south, id(stacks - 2, j + 1), id(stacks - 2, j));
  return TriangleMesh(std::move(v), std::move(t));
}

/// Icosahedron subdivided `levels` times and projected onto the sphere of radius r.
inline TriangleMesh icoSphere(int levels, float r) {
  const float g = (1.f + std::sqrt(5.f)) / 2.f;
  std::vector<Eigen::Vector3f> v{{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0},
                                 {0, -1, g}, {0, 1, g}, {0, -1, -g}, {0, 1, -g},
                                 {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
  std::vector<Eigen::Vector3i> t{{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                 {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                 {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                 {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::vector<Eigen::Vector3i> next;
    std::vector<std::pair<std::pair<int, int>, int>> mids;
    auto mid = [&](int a, int b) {
      const auto key = std::make_pair(std::min(a, b), std::max(a, b));
      for (const auto& m : mids)
        if (m.first == key) return m.second;
      v.push_back(0.5f * (v[a] + v[b]));
      mids.push_back({key, static_cast<int>(v.size()) - 1});
      return static_cast<int>(v.size()) - 1;
    };
    for (const auto& f : t) {
      const int ab = mid(f[0], f[1]), bc = mid(f[1], f[2]), ca = mid(f[2], f[0]);
      next.insert(next.end(), {{f[0], ab, ca}, {f[1], bc, ab}, {f[2], ca, bc}, {ab, bc, ca}});
    }
    t.swap(next);
  }
  for (auto& p : v) p = r * p.normalized();
  return TriangleMesh(std::move(v), std::move(t));
}

/// Flat annular sector r ∈ [r0, r1], angle [0, angle], vertices on a polar grid whose spacing
/// grows like r: vertex density falls like 1/r² (a TLS scan of a wall; 12× from 2 m to 7 m).
inline TriangleMesh scanDensityPlane(float r0, float r1, float angle, float spacing_at_r0) {
  const double ratio = spacing_at_r0 / r0;
  const int nr = static_cast<int>(std::ceil(std::log(r1 / r0) / std::log1p(ratio)));
  const int na = static_cast<int>(std::ceil(angle / ratio));
  std::vector<Eigen::Vector3f> v;
  for (int i = 0; i <= nr; ++i) {
    const double r = r0 * std::pow(r1 / r0, static_cast<double>(i) / nr);
    for (int j = 0; j <= na; ++j) {
      const double a = angle * j / na;
      v.emplace_back(r * std::cos(a), r * std::sin(a), 0.f);
    }
  }
  std::vector<Eigen::Vector3i> t;
  auto id = [&](int i, int j) { return i * (na + 1) + j; };
  for (int i = 0; i < nr; ++i)
    for (int j = 0; j < na; ++j) {
      t.emplace_back(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      t.emplace_back(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  return TriangleMesh(std::move(v), std::move(t));
}

/// Appends mesh b to mesh a (vertices re-indexed): several components in one mesh.
inline TriangleMesh concatenate(const TriangleMesh& a, const TriangleMesh& b,
                                const Eigen::Vector3f& shift_b) {
  std::vector<Eigen::Vector3f> v = a.vertices();
  std::vector<Eigen::Vector3i> t = a.triangles();
  const int base = static_cast<int>(v.size());
  for (const auto& p : b.vertices()) v.push_back(p + shift_b);
  for (const auto& f : b.triangles()) t.push_back(f + Eigen::Vector3i::Constant(base));
  return TriangleMesh(std::move(v), std::move(t));
}

/// Relative error statistics of a distance field against an oracle, over vertices whose true
/// distance is at least `min_distance`.
struct ErrorStats {
  double mean = 0.0, max = 0.0;
  std::size_t count = 0;
};

template <typename Oracle>
ErrorStats relativeErrors(const TriangleMesh& mesh, const std::vector<float>& field, Oracle oracle,
                          double min_distance) {
  ErrorStats s;
  for (std::size_t v = 0; v < mesh.numVertices(); ++v) {
    const double truth = oracle(mesh.vertices()[v]);
    if (!(truth >= min_distance) || !std::isfinite(truth)) continue;
    const double e = std::abs(field[v] - truth) / truth;
    s.mean += e;
    s.max = std::max(s.max, e);
    ++s.count;
  }
  if (s.count) s.mean /= static_cast<double>(s.count);
  return s;
}

/// Fraction of triangles with an angle above 90°.
inline double obtuseFraction(const TriangleMesh& mesh) {
  std::size_t obtuse = 0;
  for (const auto& f : mesh.triangles())
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f p = mesh.vertices()[f[k]];
      if ((mesh.vertices()[f[(k + 1) % 3]] - p).dot(mesh.vertices()[f[(k + 2) % 3]] - p) < 0.f) {
        ++obtuse;
        break;
      }
    }
  return static_cast<double>(obtuse) / static_cast<double>(mesh.numTriangles());
}

}  // namespace pcl_spinrec::test
