#include "pcl_spinrec/mesh/mesh_winding.h"

#include <algorithm>
#include <cstdint>
#include <deque>

namespace pcl_spinrec {
namespace {

struct HalfEdge {
  std::uint64_t key;  // undirected edge
  int triangle;
  int from;  // start vertex of the directed edge in this triangle
};

std::uint64_t edgeKey(int a, int b) {
  const auto lo = static_cast<std::uint64_t>(static_cast<std::uint32_t>(std::min(a, b)));
  const auto hi = static_cast<std::uint64_t>(static_cast<std::uint32_t>(std::max(a, b)));
  return (lo << 32) | hi;
}

}  // namespace

WindingReport makeWindingConsistent(std::vector<Eigen::Vector3i>& triangles) {
  WindingReport report;
  const int num_t = static_cast<int>(triangles.size());
  std::vector<HalfEdge> half_edges;
  half_edges.reserve(triangles.size() * 3);
  for (int t = 0; t < num_t; ++t)
    for (int k = 0; k < 3; ++k) {
      const int a = triangles[t][k], b = triangles[t][(k + 1) % 3];
      half_edges.push_back({edgeKey(a, b), t, a});
    }
  std::sort(half_edges.begin(), half_edges.end(), [](const HalfEdge& p, const HalfEdge& q) {
    return p.key != q.key ? p.key < q.key : p.triangle < q.triangle;
  });

  // Manifold adjacency: for each triangle up to three (neighbour, same_direction) pairs.
  struct Link {
    int other;
    bool same_direction;  // both traverse the edge the same way: one must be flipped
  };
  std::vector<std::vector<Link>> links(triangles.size());
  for (std::size_t i = 0; i < half_edges.size();) {
    std::size_t j = i + 1;
    while (j < half_edges.size() && half_edges[j].key == half_edges[i].key) ++j;
    if (j - i == 2 && half_edges[i].triangle != half_edges[i + 1].triangle) {
      const bool same = half_edges[i].from == half_edges[i + 1].from;
      links[half_edges[i].triangle].push_back({half_edges[i + 1].triangle, same});
      links[half_edges[i + 1].triangle].push_back({half_edges[i].triangle, same});
    }
    i = j;
  }

  // BFS per patch: orientation +1 keeps, -1 flips; 0 = not reached yet.
  std::vector<int> orientation(triangles.size(), 0);
  std::vector<int> patch;
  std::deque<int> queue;
  for (int seed = 0; seed < num_t; ++seed) {
    if (orientation[seed] != 0) continue;
    ++report.patches;
    patch.clear();
    orientation[seed] = 1;
    queue.push_back(seed);
    while (!queue.empty()) {
      const int t = queue.front();
      queue.pop_front();
      patch.push_back(t);
      for (const Link& link : links[t]) {
        const int wanted = link.same_direction ? -orientation[t] : orientation[t];
        if (orientation[link.other] == 0) {
          orientation[link.other] = wanted;
          queue.push_back(link.other);
        } else if (orientation[link.other] != wanted && t < link.other) {
          ++report.conflicting_edges;  // counted once per edge
        }
      }
    }
    // Keep the orientation most of the patch already had.
    const auto flips = static_cast<std::size_t>(
        std::count_if(patch.begin(), patch.end(), [&](int t) { return orientation[t] < 0; }));
    if (2 * flips > patch.size())
      for (int t : patch) orientation[t] = -orientation[t];
  }
  for (int t = 0; t < num_t; ++t) {
    if (orientation[t] < 0) {
      std::swap(triangles[t][1], triangles[t][2]);
      ++report.triangles_flipped;
    }
  }
  return report;
}

TriangleMesh flipComponents(const TriangleMesh& mesh, const std::vector<char>& flip) {
  std::vector<Eigen::Vector3i> triangles = mesh.triangles();
  const auto& component = mesh.triangleComponents();
  for (std::size_t t = 0; t < triangles.size(); ++t)
    if (flip[component[t]]) std::swap(triangles[t][1], triangles[t][2]);
  TriangleMesh out(mesh.vertices(), std::move(triangles));
  if (mesh.hasNormals()) out.computeVertexNormals();
  return out;
}

std::vector<double> componentFacing(const TriangleMesh& mesh, const Eigen::Vector3f& viewpoint) {
  std::vector<double> facing(mesh.numComponents(), 0.0);
  for (int t = 0; t < static_cast<int>(mesh.numTriangles()); ++t) {
    const auto& tri = mesh.triangles()[t];
    const Eigen::Vector3d a = mesh.vertices()[tri[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices()[tri[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices()[tri[2]].cast<double>();
    const Eigen::Vector3d to_view = viewpoint.cast<double>() - (a + b + c) / 3.0;
    const double dist = to_view.norm();
    // The cross product weights by area; dividing by the distance makes far triangles count
    // as much as near ones of the same area.
    if (dist > 0.0)
      facing[mesh.triangleComponents()[t]] += (b - a).cross(c - a).dot(to_view) / dist;
  }
  return facing;
}

}  // namespace pcl_spinrec
