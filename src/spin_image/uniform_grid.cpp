#include "uniform_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace pcl_spinrec {
namespace detail {

namespace {
constexpr std::int64_t kMaxCellsPerAxis = std::int64_t{1} << 21;  // 3 x 21 bits fit a uint64
}

bool UniformGrid::build(const std::vector<Eigen::Vector3f>& points, double cell) {
  cell_keys_.clear();
  cell_starts_.clear();
  order_.clear();
  points_.clear();
  dims_[0] = dims_[1] = dims_[2] = 0;
  if (!(cell > 0) || !std::isfinite(cell)) return false;
  cell_ = cell;

  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
  Eigen::Vector3d hi = -lo;
  std::vector<int> finite;
  finite.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) continue;
    finite.push_back(static_cast<int>(i));
    lo = lo.cwiseMin(points[i].cast<double>());
    hi = hi.cwiseMax(points[i].cast<double>());
  }
  if (finite.empty()) return true;
  origin_ = lo;
  for (int a = 0; a < 3; ++a) {
    const double n = std::floor((hi[a] - lo[a]) / cell) + 1;
    if (n > static_cast<double>(kMaxCellsPerAxis)) return false;
    dims_[a] = static_cast<std::int64_t>(n);
  }

  std::vector<std::pair<std::uint64_t, int>> keyed;
  keyed.reserve(finite.size());
  for (int i : finite) {
    std::int64_t c[3];
    cellOf(points[i], c);
    keyed.emplace_back(key(c[0], c[1], c[2]), i);
  }
  // Pairs are unique (the index breaks ties), so the order is deterministic.
  std::sort(keyed.begin(), keyed.end());

  order_.resize(keyed.size());
  points_.resize(keyed.size());
  for (std::size_t k = 0; k < keyed.size(); ++k) {
    order_[k] = keyed[k].second;
    points_[k] = points[keyed[k].second];
    if (k == 0 || keyed[k].first != keyed[k - 1].first) {
      cell_keys_.push_back(keyed[k].first);
      cell_starts_.push_back(k);
    }
  }
  cell_starts_.push_back(keyed.size());
  return true;
}

void UniformGrid::cellOf(const Eigen::Vector3f& q, std::int64_t* c) const {
  for (int a = 0; a < 3; ++a) {
    const double f = std::floor((static_cast<double>(q[a]) - origin_[a]) / cell_);
    // Far-away queries clamp to one cell beyond the grid: their neighbourhood is empty anyway
    // unless they are within reach, and the clamp keeps the integer arithmetic in range.
    const double clamped = std::max(-2.0, std::min(f, static_cast<double>(dims_[a] + 1)));
    c[a] = static_cast<std::int64_t>(clamped);
  }
}

int UniformGrid::maxRing() const {
  return static_cast<int>(std::max({dims_[0], dims_[1], dims_[2], std::int64_t{1}})) + 2;
}

bool UniformGrid::runOf(std::uint64_t lo, std::uint64_t hi, std::size_t* first,
                        std::size_t* last) const {
  const auto begin = std::lower_bound(cell_keys_.begin(), cell_keys_.end(), lo);
  if (begin == cell_keys_.end() || *begin > hi) return false;
  const auto end = std::upper_bound(begin, cell_keys_.end(), hi);
  *first = cell_starts_[static_cast<std::size_t>(begin - cell_keys_.begin())];
  *last = cell_starts_[static_cast<std::size_t>(end - cell_keys_.begin())];
  return true;
}

}  // namespace detail
}  // namespace pcl_spinrec
