#include <algorithm>
#include <cmath>
#include <limits>

#include "pcl_spinrec/core/spin_image.h"
#include "uniform_grid.h"

namespace pcl_spinrec {

double estimateSamplingInterval(const std::vector<Eigen::Vector3f>& points,
                                std::size_t max_samples) {
  std::vector<int> finite;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
  Eigen::Vector3d hi = -lo;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) continue;
    finite.push_back(static_cast<int>(i));
    lo = lo.cwiseMin(points[i].cast<double>());
    hi = hi.cwiseMax(points[i].cast<double>());
  }
  if (finite.size() < 2 || max_samples == 0) return 0;
  // Cell size only affects speed: about one point per cell for a volume-filling cloud, more for
  // a surface. Flat extents are floored so a planar cloud still gets a sane cell.
  const Eigen::Vector3d extent = (hi - lo).cwiseMax((hi - lo).maxCoeff() * 1e-3);
  if (!(extent.maxCoeff() > 0)) return 0;  // all points coincide
  const double cell = std::cbrt(extent.prod() / static_cast<double>(finite.size()));
  detail::UniformGrid grid;
  if (!grid.build(points, cell)) return 0;

  const std::size_t samples = std::min(max_samples, finite.size());
  std::vector<double> nearest;
  nearest.reserve(samples);
  for (std::size_t s = 0; s < samples; ++s) {
    const int index = finite[s * finite.size() / samples];
    const Eigen::Vector3f& q = points[index];
    std::int64_t c[3];
    grid.cellOf(q, c);
    double best_sq = std::numeric_limits<double>::max();
    auto visit = [&](std::size_t first, std::size_t last) {
      for (std::size_t k = first; k < last; ++k) {
        if (grid.order()[k] == index) continue;
        const double d_sq = (grid.points()[k] - q).cast<double>().squaredNorm();
        if (d_sq > 0 && d_sq < best_sq) best_sq = d_sq;
      }
    };
    // Expanding rings: once ring k is done, every unvisited point is at least k cells away.
    // Ring k looks up (2k+1)^2 columns, so a point whose nearest distinct neighbour is far
    // (an outlier, or one whose neighbours all coincide with it) would walk O(maxRing^3) mostly
    // empty columns; once the lookups outnumber the points, testing every point is cheaper.
    double lookups = 0;
    for (int ring = 0; ring <= grid.maxRing(); ++ring) {
      lookups += (2.0 * ring + 1) * (2.0 * ring + 1);
      if (lookups > static_cast<double>(grid.points().size())) {
        visit(0, grid.points().size());
        break;
      }
      grid.forEachRunOnRing(c, ring, visit);
      const double reached = ring * grid.cellSize();
      if (best_sq <= reached * reached) break;
    }
    if (best_sq < std::numeric_limits<double>::max()) nearest.push_back(std::sqrt(best_sq));
  }
  if (nearest.empty()) return 0;
  std::nth_element(nearest.begin(), nearest.begin() + nearest.size() / 2, nearest.end());
  return nearest[nearest.size() / 2];
}

}  // namespace pcl_spinrec
