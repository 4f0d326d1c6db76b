#pragma once
// Private to the fast_marching stage: the marcher works on caller-owned per-vertex arrays so that
// several components can march in parallel over disjoint vertex sets with O(V) memory in total.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "pcl_spinrec/core/fast_marching.h"

namespace pcl_spinrec::detail {

/// Vertex tags of Kimmel & Sethian (paper §4.3: alive / close / far).
enum class Tag : std::uint8_t { kFar = 0, kClose = 1, kAlive = 2 };

/// Per-vertex state shared by all marchers of one mesh; each marcher only touches the vertices
/// of the component it runs on.
struct MarchState {
  explicit MarchState(std::size_t num_vertices);
  std::vector<double> times;   // arrival times, +inf until reached
  std::vector<Tag> tags;       // alive / close / far
  std::vector<int> heap_slot;  // position in the owning marcher's heap, -1 when not in it
};

/// One fast marching run at a time; holds only its heap (the narrow band).
class FastMarcher {
 public:
  FastMarcher(const TriangleMesh& mesh, const FastMarchingParams& params, MarchState& state);

  /// Marches from `sources` (time 0) until every reachable vertex is alive.
  void run(const std::vector<int>& sources);

 private:
  void seedNearSources(const std::vector<int>& sources);
  Eigen::Vector3d fanNormal(int v) const;
  void freeze(int v);
  void relax(int c, double candidate);
  double updateFromTriangle(int c, int a, int b, int t) const;
  double updateThroughUnfolding(int c, int a, int b, int t, double cos_c) const;

  void heapPush(int v);
  void heapSiftUp(int slot);
  void heapSiftDown(int slot);
  int heapPop();

  const TriangleMesh& mesh_;
  FastMarchingParams params_;
  MarchState& state_;
  std::vector<int> heap_;
};

/// True when triangle t has (numerically) zero area.
bool isDegenerateTriangle(const TriangleMesh& mesh, int t);

}  // namespace pcl_spinrec::detail
