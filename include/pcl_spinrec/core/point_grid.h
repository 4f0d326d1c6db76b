#pragma once
/// \file point_grid.h
/// A uniform hash grid over points for fixed-radius queries on resampled point sets, whose
/// spacing is known (std + Eigen only; the PCL adapters use pcl::search::KdTree instead).

#include <Eigen/Core>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace pcl_spinrec {

class PointGrid {
 public:
  PointGrid() = default;
  /// Indexes `points` (kept by reference: they must outlive the grid) in cubic cells of
  /// `cell_size` (input units, > 0). Non-finite points are left out.
  PointGrid(const std::vector<Eigen::Vector3f>& points, float cell_size);

  /// Indices of the points within `radius` of `query` (radius <= cell size is fastest), in
  /// ascending index order.
  void radiusSearch(const Eigen::Vector3f& query, float radius, std::vector<int>& out) const;
  /// Index of the nearest point within `radius`, or -1.
  int nearestWithin(const Eigen::Vector3f& query, float radius, float* distance = nullptr) const;

  float cellSize() const { return cell_size_; }
  std::size_t size() const { return order_.size(); }

 private:
  std::int64_t key(const Eigen::Vector3i& cell) const;
  Eigen::Vector3i cellOf(const Eigen::Vector3f& p) const;
  /// More cells in [lo, hi] than the grid holds: a linear scan is cheaper (and bounded).
  bool spansManyCells(const Eigen::Vector3i& lo, const Eigen::Vector3i& hi) const;

  const std::vector<Eigen::Vector3f>* points_ = nullptr;
  float cell_size_ = 1.f;
  std::vector<int> order_;                                       // point indices grouped by cell
  std::unordered_map<std::int64_t, std::pair<int, int>> cells_;  // key -> [begin, end) in order_
};

}  // namespace pcl_spinrec
