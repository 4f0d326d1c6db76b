#pragma once
// Private to the spin_image stage: a sorted uniform grid over a point set. Points are reordered
// by cell key (z fastest), so the cells (x, y, z-1..z+1) of one column are one contiguous run of
// points; a radius query visits 9 runs instead of 27 cells.

#include <Eigen/Core>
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
