#pragma once
/// \file point_grid.h
/// A uniform hash grid over points for fixed-radius queries on resampled point sets, whose
/// spacing is known (std + Eigen only; the PCL adapters use pcl::search::KdTree instead).

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <vector>

namespace pcl_spinrec {

class PointGrid {
 public:
  PointGrid() = default;
  /// Indexes `points` (copied, in cell order) in cubic cells of `cell_size` (input units, > 0).
  /// Non-finite points are left out.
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

  /// Cell index in the dense grid (x, y, z within [dense_lo_, dense_lo_ + dense_dims_)).
  std::size_t denseIndex(int x, int y, int z) const {
    return (static_cast<std::size_t>(x - dense_lo_.x()) * dense_dims_.y() + (y - dense_lo_.y())) *
               dense_dims_.z() +
           (z - dense_lo_.z());
  }
  /// Orders the points by dense cell (z fastest) when the occupied cells' bounding box has at
  /// most kDenseMinCells cells or kDenseCellsPerPoint cells per point (4 bytes a cell): a
  /// lookup is then an array index, and the cells of one (x, y) column are one contiguous range.
  void buildDense(const std::vector<Eigen::Vector3f>& points, const std::vector<int>& finite);

  static constexpr double kDenseMinCells = 1 << 20;
  static constexpr double kDenseCellsPerPoint = 8.0;

  float cell_size_ = 1.f;
  std::vector<int> order_;                    // point indices grouped by cell
  std::vector<Eigen::Vector3f> cell_points_;  // the points in order_'s order (contiguous reads)
  // Dense mode (compact point sets): dense_start_[c] .. dense_start_[c + 1] is cell c's range
  // in order_; empty in hashed mode.
  std::vector<int> dense_start_;
  Eigen::Vector3i dense_lo_ = Eigen::Vector3i::Zero(), dense_dims_ = Eigen::Vector3i::Zero();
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

// Inline: the verifier calls these for every cell of every query.
inline Eigen::Vector3i PointGrid::cellOf(const Eigen::Vector3f& p) const {
  // Clamped before the conversion: a tiny cell or a huge radius must not overflow int (keys
  // of clamped cells may collide; candidates are distance-checked, so results stay exact).
  const Eigen::Array3f c = (p / cell_size_).array().floor();
  const float limit = 1e9f;
  return Eigen::Vector3i(static_cast<int>(std::max(-limit, std::min(limit, c.x()))),
                         static_cast<int>(std::max(-limit, std::min(limit, c.y()))),
                         static_cast<int>(std::max(-limit, std::min(limit, c.z()))));
}

inline bool PointGrid::spansManyCells(const Eigen::Vector3i& lo, const Eigen::Vector3i& hi) const {
  const Eigen::Array3d span = (hi - lo).cast<double>().array() + 1.0;
  return span.prod() > static_cast<double>(cell_count_) + 27.0;
}

inline std::int64_t PointGrid::key(const Eigen::Vector3i& c) const {
  // 21 bits per axis: unique for |cell index| < 2^20, i.e. extents up to a million cells.
  const std::int64_t mask = (1 << 21) - 1;
  return (std::int64_t(c.x()) & mask) | ((std::int64_t(c.y()) & mask) << 21) |
         ((std::int64_t(c.z()) & mask) << 42);
}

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
  if (order_.empty() || !query.allFinite() || !(radius >= 0.f)) return;
  const Eigen::Vector3i lo = cellOf(query - Eigen::Vector3f::Constant(radius));
  const Eigen::Vector3i hi = cellOf(query + Eigen::Vector3f::Constant(radius));
  const float r2 = radius * radius;
  auto range = [&](int begin, int end) {
    for (int k = begin; k < end; ++k) {
      const float d2 = (cell_points_[k] - query).squaredNorm();
      if (d2 <= r2) visit(order_[k], d2);
    }
  };
  if (spansManyCells(lo, hi)) {  // a radius far above the cell size: scan the points instead
    range(0, static_cast<int>(order_.size()));
    return;
  }
  if (!dense_start_.empty()) {
    const Eigen::Vector3i a = lo.cwiseMax(dense_lo_);
    const Eigen::Vector3i b = hi.cwiseMin(dense_lo_ + dense_dims_ - Eigen::Vector3i::Ones());
    if (a.z() > b.z()) return;
    for (int x = a.x(); x <= b.x(); ++x)
      for (int y = a.y(); y <= b.y(); ++y)
        range(dense_start_[denseIndex(x, y, a.z())], dense_start_[denseIndex(x, y, b.z()) + 1]);
    return;
  }
  for (int x = lo.x(); x <= hi.x(); ++x)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int z = lo.z(); z <= hi.z(); ++z)
        if (const std::pair<int, int>* cell = findCell(key(Eigen::Vector3i(x, y, z))))
          range(cell->first, cell->second);
}

}  // namespace pcl_spinrec
