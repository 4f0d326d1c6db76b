#include "pcl_spinrec/core/point_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pcl_spinrec {

PointGrid::PointGrid(const std::vector<Eigen::Vector3f>& points, float cell_size)
    : cell_size_(cell_size > 0.f ? cell_size : 1.f) {
  std::vector<int> finite;
  finite.reserve(points.size());
  for (int i = 0; i < static_cast<int>(points.size()); ++i)
    if (points[i].allFinite()) finite.push_back(i);
  if (finite.empty()) return;
  buildDense(points, finite);
  if (!dense_start_.empty()) return;
  std::vector<std::pair<std::int64_t, int>> keyed;
  keyed.reserve(finite.size());
  for (int i : finite) keyed.emplace_back(key(cellOf(points[i])), i);
  std::sort(keyed.begin(), keyed.end());
  order_.resize(keyed.size());
  std::vector<std::pair<std::int64_t, std::pair<int, int>>> cells;
  for (std::size_t k = 0; k < keyed.size();) {
    std::size_t end = k;
    while (end < keyed.size() && keyed[end].first == keyed[k].first) {
      order_[end] = keyed[end].second;
      ++end;
    }
    cells.emplace_back(keyed[k].first, std::make_pair(static_cast<int>(k), static_cast<int>(end)));
    k = end;
  }
  cell_points_.resize(order_.size());
  for (std::size_t k = 0; k < order_.size(); ++k) cell_points_[k] = points[order_[k]];
  cell_count_ = cells.size();
  int bits = 1;
  while ((std::size_t{1} << bits) < 2 * cells.size()) ++bits;
  slot_shift_ = 64 - bits;
  slot_mask_ = (std::uint64_t{1} << bits) - 1;
  slot_keys_.assign(std::size_t{1} << bits, -1);
  slot_cells_.assign(std::size_t{1} << bits, {0, 0});
  for (const auto& [cell_key, range] : cells) {
    std::uint64_t slot =
        (static_cast<std::uint64_t>(cell_key) * 0x9E3779B97F4A7C15ull) >> slot_shift_;
    while (slot_keys_[slot] != -1) slot = (slot + 1) & slot_mask_;
    slot_keys_[slot] = cell_key;
    slot_cells_[slot] = range;
  }
}

void PointGrid::buildDense(const std::vector<Eigen::Vector3f>& points,
                           const std::vector<int>& finite) {
  std::vector<Eigen::Vector3i> cell(finite.size());
  Eigen::Vector3i lo = cellOf(points[finite[0]]), hi = lo;
  for (std::size_t k = 0; k < finite.size(); ++k) {
    cell[k] = cellOf(points[finite[k]]);
    lo = lo.cwiseMin(cell[k]);
    hi = hi.cwiseMax(cell[k]);
  }
  const Eigen::Array3d dims = (hi - lo).cast<double>().array() + 1.0;
  if (dims.prod() >
      std::max(kDenseMinCells, kDenseCellsPerPoint * static_cast<double>(finite.size())))
    return;
  dense_lo_ = lo;
  dense_dims_ = dims.cast<int>().matrix();
  const std::size_t cells = static_cast<std::size_t>(dims.prod());
  // Counting sort by cell; within a cell the points keep ascending index order.
  dense_start_.assign(cells + 1, 0);
  std::vector<std::size_t> index(finite.size());
  for (std::size_t k = 0; k < finite.size(); ++k) {
    index[k] = denseIndex(cell[k].x(), cell[k].y(), cell[k].z());
    ++dense_start_[index[k] + 1];
  }
  std::size_t occupied = 0;
  for (std::size_t c = 0; c < cells; ++c) {
    occupied += dense_start_[c + 1] > 0;
    dense_start_[c + 1] += dense_start_[c];
  }
  cell_count_ = occupied;
  order_.resize(finite.size());
  cell_points_.resize(finite.size());
  std::vector<int> next(dense_start_.begin(), dense_start_.end() - 1);
  for (std::size_t k = 0; k < finite.size(); ++k) {
    const int slot = next[index[k]]++;
    order_[slot] = finite[k];
    cell_points_[slot] = points[finite[k]];
  }
}

void PointGrid::radiusSearch(const Eigen::Vector3f& query, float radius,
                             std::vector<int>& out) const {
  out.clear();
  forEachWithin(query, radius, [&](int i, float) { out.push_back(i); });
  std::sort(out.begin(), out.end());
}

int PointGrid::nearestWithin(const Eigen::Vector3f& query, float radius, float* distance) const {
  float best = radius * radius;
  int best_index = -1;
  forEachWithin(query, radius, [&](int i, float d2) {
    // Ties go to the smaller index so the answer does not depend on cell order.
    if (d2 < best || (d2 == best && (best_index < 0 || i < best_index))) {
      best = d2;
      best_index = i;
    }
  });
  if (distance)
    *distance = best_index >= 0 ? std::sqrt(best) : std::numeric_limits<float>::infinity();
  return best_index;
}

}  // namespace pcl_spinrec
