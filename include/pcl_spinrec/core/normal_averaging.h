#pragma once
/// \file normal_averaging.h
/// Normal averaging (paper §4.2): n_i <- sum_{j in i*} n_j / |sum_{j in i*} n_j|, iterated.
/// std + Eigen only.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "pcl_spinrec/core/triangle_mesh.h"

namespace pcl_spinrec {

/// Adjacency in compressed rows: the neighbours of i are indices[offsets[i] .. offsets[i+1]).
struct NeighborGraph {
  std::vector<int> offsets{0};
  std::vector<int> indices;

  std::size_t size() const { return offsets.size() - 1; }
  IndexRange neighbors(int i) const {
    return {indices.data() + offsets[i], indices.data() + offsets[i + 1]};
  }
  /// Appends the neighbour list of the next node.
  void addNode(const std::vector<int>& neighbor_list);
  /// The mesh one-rings (vertex i's neighbours are the vertices sharing an edge with it).
  static NeighborGraph fromMesh(const TriangleMesh& mesh);
};

struct NormalAveragingParams {
  int iterations = 1;  ///< how many times the averaging step is applied (>= 0)
  /// i* is taken as the closed neighbourhood (i and its neighbours). The paper's formula sums the
  /// neighbours; including i damps the checkerboard mode that pure neighbour averaging keeps on
  /// regular scanner grids, and leaves a vertex without neighbours unchanged.
  bool include_self = true;

  bool validate(std::string* why = nullptr) const;
};

struct NormalAveragingResult {
  std::vector<Eigen::Vector3f> normals;  ///< unit normals (NaN where the input normal was NaN)
  std::size_t nan_normals = 0;           ///< input normals that were NaN (kept NaN, skipped)
  std::size_t isolated = 0;              ///< nodes with no finite neighbour (kept as they were)
};

/// Averages `normals` over `graph` (graph.size() must equal normals.size()). Each neighbour's
/// normal is flipped to the hemisphere of the node's own normal before summing, so orientation
/// stays consistent even for unoriented input. NaN normals stay NaN and are skipped as
/// neighbours. Deterministic; OpenMP over nodes with `num_threads` (0 = all cores).
NormalAveragingResult averageNormals(const std::vector<Eigen::Vector3f>& normals,
                                     const NeighborGraph& graph,
                                     const NormalAveragingParams& params, int num_threads = 0);

/// Averages the mesh's vertex normals over its one-rings (computes them first if absent).
NormalAveragingResult averageNormals(const TriangleMesh& mesh, const NormalAveragingParams& params,
                                     int num_threads = 0);

}  // namespace pcl_spinrec
