#include "pcl_spinrec/core/point_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pcl_spinrec {

PointGrid::PointGrid(const std::vector<Eigen::Vector3f>& points, float cell_size)
    : points_(&points), cell_size_(cell_size > 0.f ? cell_size : 1.f) {
  std::vector<std::pair<std::int64_t, int>> keyed;
  keyed.reserve(points.size());
  for (int i = 0; i < static_cast<int>(points.size()); ++i)
    if (points[i].allFinite()) keyed.emplace_back(key(cellOf(points[i])), i);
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
  cell_count_ = cells.size();
  if (cells.empty()) return;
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

Eigen::Vector3i PointGrid::cellOf(const Eigen::Vector3f& p) const {
  // Clamped before the conversion: a tiny cell or a huge radius must not overflow int (keys
  // of clamped cells may collide; candidates are distance-checked, so results stay exact).
  const Eigen::Array3f c = (p / cell_size_).array().floor();
  const float limit = 1e9f;
  return Eigen::Vector3i(static_cast<int>(std::max(-limit, std::min(limit, c.x()))),
                         static_cast<int>(std::max(-limit, std::min(limit, c.y()))),
                         static_cast<int>(std::max(-limit, std::min(limit, c.z()))));
}

bool PointGrid::spansManyCells(const Eigen::Vector3i& lo, const Eigen::Vector3i& hi) const {
  const Eigen::Array3d span = (hi - lo).cast<double>().array() + 1.0;
  return span.prod() > static_cast<double>(cell_count_) + 27.0;
}

std::int64_t PointGrid::key(const Eigen::Vector3i& c) const {
  // 21 bits per axis: unique for |cell index| < 2^20, i.e. extents up to a million cells.
  const std::int64_t mask = (1 << 21) - 1;
  return (std::int64_t(c.x()) & mask) | ((std::int64_t(c.y()) & mask) << 21) |
         ((std::int64_t(c.z()) & mask) << 42);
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
