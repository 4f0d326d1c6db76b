#pragma once
/// \file point_grid.h
/// A uniform hash grid over points for fixed-radius queries on resampled point sets, whose
/// spacing is known (std + Eigen only; the PCL adapters use pcl::search::KdTree instead).

#include <Eigen/Core>
#include <cstdint>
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
  /// Calls `visit(index, squared distance)` for each point within `radius` of `query`, in no
  /// particular order (cheaper than radiusSearch(): nothing collected, nothing sorted).
  template <class Visit>
  void forEachWithin(const Eigen::Vector3f& query, float radius, Visit&& visit) const;
  /// Index of the nearest point within `radius`, or -1.
  int nearestWithin(const Eigen::Vector3f& query, float radius, float* distance = nullptr) const;

  float cellSize() const { return cell_size_; }
  std::size_t size() const { return order_.size(); }

 private:
  std::int64_t key(const Eigen::Vector3i& cell) const;
  Eigen::Vector3i cellOf(const Eigen::Vector3f& p) const;
  /// More cells in [lo, hi] than the grid holds: a linear scan is cheaper (and bounded).
  bool spansManyCells(const Eigen::Vector3i& lo, const Eigen::Vector3i& hi) const;

  /// [begin, end) in order_ of the cell with `key`, or nullptr for an empty cell.
  const std::pair<int, int>* findCell(std::int64_t key) const;

  const std::vector<Eigen::Vector3f>* points_ = nullptr;
  float cell_size_ = 1.f;
  std::vector<int> order_;  // point indices grouped by cell
  // The occupied cells in an open-addressing table (linear probing, a power-of-two size at
  // most half full): a lookup costs a multiply and a mask where std::unordered_map divided,
  // per lookup and per chained node (the verifier's nearest-match search does 8-27 lookups
  // per model sample and hypothesis). Keys use 63 bits, so -1 marks an empty slot.
  std::vector<std::int64_t> slot_keys_;
  std::vector<std::pair<int, int>> slot_cells_;
  std::uint64_t slot_mask_ = 0;
  int slot_shift_ = 64;
  std::size_t cell_count_ = 0;
};

inline const std::pair<int, int>* PointGrid::findCell(std::int64_t key) const {
  if (slot_keys_.empty()) return nullptr;
  // Fibonacci hashing: the top bits of key x 2^64 / golden ratio.
  std::uint64_t slot = (static_cast<std::uint64_t>(key) * 0x9E3779B97F4A7C15ull) >> slot_shift_;
  while (true) {
    const std::int64_t k = slot_keys_[slot];
    if (k == key) return &slot_cells_[slot];
    if (k == -1) return nullptr;
    slot = (slot + 1) & slot_mask_;
  }
}

template <class Visit>
void PointGrid::forEachWithin(const Eigen::Vector3f& query, float radius, Visit&& visit) const {
  if (!points_ || !query.allFinite() || !(radius >= 0.f)) return;
  const Eigen::Vector3i lo = cellOf(query - Eigen::Vector3f::Constant(radius));
  const Eigen::Vector3i hi = cellOf(query + Eigen::Vector3f::Constant(radius));
  const float r2 = radius * radius;
  const std::vector<Eigen::Vector3f>& points = *points_;
  if (spansManyCells(lo, hi)) {  // a radius far above the cell size: scan the points instead
    for (int i : order_) {
      const float d2 = (points[i] - query).squaredNorm();
      if (d2 <= r2) visit(i, d2);
    }
    return;
  }
  for (int x = lo.x(); x <= hi.x(); ++x)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int z = lo.z(); z <= hi.z(); ++z) {
        const std::pair<int, int>* cell = findCell(key(Eigen::Vector3i(x, y, z)));
        if (!cell) continue;
        for (int k = cell->first; k < cell->second; ++k) {
          const int i = order_[k];
          const float d2 = (points[i] - query).squaredNorm();
          if (d2 <= r2) visit(i, d2);
        }
      }
}

}  // namespace pcl_spinrec
