#include "pcl_spinrec/core/normal_averaging.h"
#include "pcl_spinrec/core/resource_guard.h"

#include <omp.h>

#include <cmath>
#include <limits>

namespace pcl_spinrec {

void NeighborGraph::addNode(const std::vector<int>& neighbor_list) {
  indices.insert(indices.end(), neighbor_list.begin(), neighbor_list.end());
  offsets.push_back(static_cast<int>(indices.size()));
}

NeighborGraph NeighborGraph::fromMesh(const TriangleMesh& mesh) {
  NeighborGraph graph;
  graph.offsets.resize(mesh.numVertices() + 1);
  graph.offsets[0] = 0;
  for (std::size_t v = 0; v < mesh.numVertices(); ++v)
    graph.offsets[v + 1] =
        graph.offsets[v] + static_cast<int>(mesh.vertexNeighbors(static_cast<int>(v)).size());
  graph.indices.reserve(graph.offsets.back());
  for (std::size_t v = 0; v < mesh.numVertices(); ++v)
    for (int u : mesh.vertexNeighbors(static_cast<int>(v))) graph.indices.push_back(u);
  return graph;
}

bool NormalAveragingParams::validate(std::string* why) const {
  if (iterations < 0 || iterations > kMaxSmoothingIterations) {
    if (why)
      *why = "iterations must be in [0, " + std::to_string(kMaxSmoothingIterations) + "] (got " +
             std::to_string(iterations) + ")";
    return false;
  }
  return true;
}

NormalAveragingResult averageNormals(const std::vector<Eigen::Vector3f>& normals,
                                     const NeighborGraph& graph,
                                     const NormalAveragingParams& params, int num_threads) {
  NormalAveragingResult result;
  result.normals = normals;
  const int n = static_cast<int>(normals.size());
  for (const auto& normal : normals) result.nan_normals += normal.allFinite() ? 0 : 1;
  if (!params.validate() || graph.size() != normals.size()) {
    result.normals.clear();
    return result;
  }
  if (num_threads <= 0) num_threads = omp_get_max_threads();

  std::vector<Eigen::Vector3f> next(normals.size());
  std::vector<char> isolated(normals.size(), 0);
  for (int it = 0; it < params.iterations; ++it) {
    const std::vector<Eigen::Vector3f>& cur = result.normals;
#pragma omp parallel for schedule(static) num_threads(num_threads)
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3f& own = cur[i];
      if (!own.allFinite()) {
        next[i] = own;
        continue;
      }
      Eigen::Vector3f sum = params.include_self ? own : Eigen::Vector3f::Zero();
      int used = 0;
      for (int j : graph.neighbors(i)) {
        const Eigen::Vector3f& other = cur[j];
        if (j == i || !other.allFinite()) continue;
        sum += other.dot(own) < 0.f ? Eigen::Vector3f(-other) : other;  // keep i's orientation
        ++used;
      }
      const float len = sum.norm();
      if (used == 0 || !(len > 0.f)) {
        next[i] = own;
        isolated[i] = 1;
      } else {
        next[i] = sum / len;
      }
    }
    result.normals.swap(next);
  }
  for (char c : isolated) result.isolated += c;
  return result;
}

NormalAveragingResult averageNormals(const TriangleMesh& mesh, const NormalAveragingParams& params,
                                     int num_threads) {
  if (mesh.hasNormals())
    return averageNormals(mesh.normals(), NeighborGraph::fromMesh(mesh), params, num_threads);
  TriangleMesh copy = mesh;
  copy.computeVertexNormals();
  return averageNormals(copy.normals(), NeighborGraph::fromMesh(copy), params, num_threads);
}

}  // namespace pcl_spinrec
