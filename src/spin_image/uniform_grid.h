#pragma once
// Private to the spin_image stage: a sorted uniform grid over a point set. Points are reordered
// by cell key (z fastest), so neighbouring cells of one column are one contiguous run of points.
// forEachRunInBall() visits only the cells whose box meets the query ball.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace pcl_spinrec {
namespace detail {

class UniformGrid {
 public:
  /// Builds the grid of cell size `cell` over the finite points. Returns false when the extent
  /// needs more than 2^21 cells along an axis (cell far too small for the data) or cell <= 0.
  bool build(const std::vector<Eigen::Vector3f>& points, double cell);

  /// Original indices of the stored points, in cell order.
  const std::vector<int>& order() const { return order_; }
  /// Stored (cell-ordered) points.
  const std::vector<Eigen::Vector3f>& points() const { return points_; }
  double cellSize() const { return cell_; }

  /// Calls visit(begin, end) for each contiguous run of stored points in the cells whose integer
  /// coordinates are within `reach` cells (Chebyshev) of the cell holding q.
  template <typename Visit>
  void forEachRun(const Eigen::Vector3f& q, int reach, Visit&& visit) const {
    std::int64_t c[3];
    cellOf(q, c);
    forEachRunAround(c, reach, visit);
  }

  /// Calls visit(begin, end) for contiguous runs of stored points covering every non-empty cell
  /// whose box may intersect the ball (q, radius), in cell order (deterministic). Per column
  /// (x, y) only the z range the ball spans is looked up, by a galloping search from the
  /// previous column's position, so tall columns (walls) cost no more than short ones.
  template <typename Visit>
  void forEachRunInBall(const Eigen::Vector3f& q, double radius, Visit&& visit) const {
    if (cell_keys_.empty()) return;
    const double qx = (static_cast<double>(q.x()) - origin_.x()) / cell_;
    const double qy = (static_cast<double>(q.y()) - origin_.y()) / cell_;
    const double qz = (static_cast<double>(q.z()) - origin_.z()) / cell_;
    const double rc = radius / cell_;  // radius in cells
    if (!(rc >= 0) || !std::isfinite(qx + qy + qz + rc)) return;
    const double rc_sq = rc * rc;
    std::int64_t x0, x1, y0, y1;
    if (!axisRange(qx - rc, qx + rc, 0, &x0, &x1) || !axisRange(qy - rc, qy + rc, 1, &y0, &y1))
      return;
    std::size_t run_first = 0, run_last = 0;
    bool open = false;
    std::size_t c = 0;  // keys only grow along the loops: each search starts where the last ended
    for (std::int64_t x = x0; x <= x1; ++x) {
      const double dx = gap(qx, x);
      const double rem_x = rc_sq - dx * dx;
      if (rem_x < 0) continue;
      for (std::int64_t y = y0; y <= y1; ++y) {
        const double dy = gap(qy, y);
        const double rem = rem_x - dy * dy;
        if (rem < 0) continue;
        const double h = std::sqrt(rem);
        std::int64_t z0, z1;
        if (!axisRange(qz - h, qz + h, 2, &z0, &z1)) continue;
        const std::uint64_t lo = key(x, y, z0), hi = key(x, y, z1);
        c = gallop(c, lo);
        for (; c < cell_keys_.size() && cell_keys_[c] <= hi; ++c) {
          const std::size_t first = cell_starts_[c], last = cell_starts_[c + 1];
          if (open && first == run_last) {
            run_last = last;  // the next cell in memory: extend the run
            continue;
          }
          if (open) visit(run_first, run_last);
          run_first = first;
          run_last = last;
          open = true;
        }
      }
    }
    if (open) visit(run_first, run_last);
  }

  /// Same, for the cells at exactly Chebyshev distance `ring` from cell c (ring 0 = c itself).
  template <typename Visit>
  void forEachRunOnRing(const std::int64_t* c, int ring, Visit&& visit) const {
    for (std::int64_t x = c[0] - ring; x <= c[0] + ring; ++x) {
      for (std::int64_t y = c[1] - ring; y <= c[1] + ring; ++y) {
        const bool edge =
            x == c[0] - ring || x == c[0] + ring || y == c[1] - ring || y == c[1] + ring;
        if (edge) {
          visitColumn(x, y, c[2] - ring, c[2] + ring, visit);
        } else {
          visitColumn(x, y, c[2] - ring, c[2] - ring, visit);
          if (ring > 0) visitColumn(x, y, c[2] + ring, c[2] + ring, visit);
        }
      }
    }
  }

  void cellOf(const Eigen::Vector3f& q, std::int64_t* c) const;
  /// Largest useful ring (covers the whole grid from anywhere).
  int maxRing() const;

 private:
  // Distance (in cells) from coordinate v to the cell interval [i, i + 1].
  static double gap(double v, std::int64_t i) {
    const double lo = static_cast<double>(i);
    return v < lo ? lo - v : (v > lo + 1 ? v - lo - 1 : 0.0);
  }
  // Cells [floor(lo), floor(hi)] along axis a, intersected with the grid; false when empty.
  bool axisRange(double lo, double hi, int a, std::int64_t* first, std::int64_t* last) const {
    const double f0 = std::max(0.0, std::floor(lo));
    const double f1 = std::min(static_cast<double>(dims_[a] - 1), std::floor(hi));
    if (!(f0 <= f1)) return false;
    *first = static_cast<std::int64_t>(f0);
    *last = static_cast<std::int64_t>(f1);
    return true;
  }
  // First cell index >= from whose key is >= k (galloping, then binary search).
  std::size_t gallop(std::size_t from, std::uint64_t k) const {
    const std::size_t n = cell_keys_.size();
    if (from >= n || cell_keys_[from] >= k) return from;
    std::size_t step = 1, lo = from, hi = from + 1;
    while (hi < n && cell_keys_[hi] < k) {
      lo = hi;
      step *= 2;
      hi = std::min(n, hi + step);
    }
    return static_cast<std::size_t>(
        std::lower_bound(cell_keys_.begin() + static_cast<std::ptrdiff_t>(lo) + 1,
                         cell_keys_.begin() + static_cast<std::ptrdiff_t>(hi), k) -
        cell_keys_.begin());
  }

  template <typename Visit>
  void forEachRunAround(const std::int64_t* c, int reach, Visit& visit) const {
    for (std::int64_t x = c[0] - reach; x <= c[0] + reach; ++x) {
      for (std::int64_t y = c[1] - reach; y <= c[1] + reach; ++y) {
        visitColumn(x, y, c[2] - reach, c[2] + reach, visit);
      }
    }
  }

  template <typename Visit>
  void visitColumn(std::int64_t x, std::int64_t y, std::int64_t z0, std::int64_t z1,
                   Visit& visit) const {
    if (x < 0 || y < 0 || x >= dims_[0] || y >= dims_[1]) return;
    if (z0 < 0) z0 = 0;
    if (z1 >= dims_[2]) z1 = dims_[2] - 1;
    if (z0 > z1) return;
    std::size_t first = 0, last = 0;
    if (runOf(key(x, y, z0), key(x, y, z1), &first, &last)) visit(first, last);
  }

  std::uint64_t key(std::int64_t x, std::int64_t y, std::int64_t z) const {
    return (static_cast<std::uint64_t>(x) * static_cast<std::uint64_t>(dims_[1]) +
            static_cast<std::uint64_t>(y)) *
               static_cast<std::uint64_t>(dims_[2]) +
           static_cast<std::uint64_t>(z);
  }
  // Stored points [first, last) of the cells with keys in [lo, hi]; false when none.
  bool runOf(std::uint64_t lo, std::uint64_t hi, std::size_t* first, std::size_t* last) const;

  double cell_ = 0;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  std::int64_t dims_[3] = {0, 0, 0};
  std::vector<std::uint64_t> cell_keys_;  // sorted unique keys of non-empty cells
  std::vector<std::size_t> cell_starts_;  // start of each cell's points; one extra at the end
  std::vector<int> order_;
  std::vector<Eigen::Vector3f> points_;
};

}  // namespace detail
}  // namespace pcl_spinrec
