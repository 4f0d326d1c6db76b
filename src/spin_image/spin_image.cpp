#include "pcl_spinrec/core/spin_image.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "pcl_spinrec/core/haar.h"
#include "spin_image_accumulator.h"
#include "uniform_grid.h"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pcl_spinrec {

int SpinImageParams::descriptorSize() const { return rows() * cols(); }

int SpinImageParams::rows() const {
  return layout == SpinImageLayout::kPcl ? image_width + 1 : image_width;
}

int SpinImageParams::cols() const {
  return layout == SpinImageLayout::kPcl ? 2 * image_width + 1 : image_width;
}

double SpinImageParams::supportRadius() const {
  // Johnson: the far corner of the (W*b) x (W*b/2) half-section; PCL: r = sqrt(2) W b (§1.2-3
  // of pcl_notes: the cylinder of radius and half-height W*b is inscribed in the sphere).
  const double factor = layout == SpinImageLayout::kPcl ? std::sqrt(2.0) : std::sqrt(1.25);
  return factor * image_width * static_cast<double>(bin_size);
}

double SpinImageParams::binSizeForRadius(double radius) const {
  const double factor = layout == SpinImageLayout::kPcl ? std::sqrt(2.0) : std::sqrt(1.25);
  return radius / (factor * image_width);
}

bool SpinImageParams::validate(std::string* why) const {
  std::ostringstream msg;
  if (image_width < 1 || image_width > 256) {
    msg << "image_width must be in [1, 256], got " << image_width;
  } else if (layout == SpinImageLayout::kJohnson && store_mrr && !isPowerOfTwo(image_width)) {
    msg << "image_width must be a power of two for the MRR (store_mrr), got " << image_width;
  } else if (!(bin_size > 0) || !std::isfinite(bin_size)) {
    msg << "bin_size must be > 0 and finite, got " << bin_size;
  } else if (!(support_angle_deg > 0 && support_angle_deg <= 180)) {
    msg << "support_angle_deg must be in (0, 180], got " << support_angle_deg;
  } else if (min_support_points < 0) {
    msg << "min_support_points must be >= 0, got " << min_support_points;
  } else {
    return true;
  }
  if (why) *why = msg.str();
  return false;
}

SpinImageParams spinImageParamsForSize(int descriptor_size) {
  SpinImageParams params;
  for (int w = 1; w <= 256; ++w) {
    if (w * w == descriptor_size && isPowerOfTwo(w)) {
      params.image_width = w;
      return params;
    }
    if ((w + 1) * (2 * w + 1) == descriptor_size) {
      params.layout = SpinImageLayout::kPcl;
      params.image_width = w;
      params.support_angle_deg = 90;
      params.min_support_points = 0;
      return params;
    }
  }
  params.image_width = 0;
  return params;
}

bool computeSpinImage(const Eigen::Vector3f& p, const Eigen::Vector3f& n, const SupportSet& support,
                      const SpinImageParams& params, float* out) {
  detail::SpinImageAccumulator acc(params);
  if (!acc.begin(p, n)) return false;
  if (support.size < static_cast<std::size_t>(params.min_support_points)) return false;
  for (std::size_t i = 0; i < support.size; ++i) acc.add(support.points[i], support.normals[i]);
  return acc.finish(out);
}

SpinImageBatchResult computeSpinImages(const std::vector<Eigen::Vector3f>& surface_points,
                                       const std::vector<Eigen::Vector3f>& surface_normals,
                                       const std::vector<Eigen::Vector3f>& keypoints,
                                       const std::vector<Eigen::Vector3f>& keypoint_normals,
                                       const SpinImageParams& params,
                                       const SpinImageBatchOptions& options) {
  SpinImageBatchResult result;
  std::string why;
  if (!params.validate(&why)) {
    result.error = why;
    return result;
  }
  if (options.num_threads < 0 || options.num_threads > kMaxThreads) {
    result.error = "num_threads must be in [0, " + std::to_string(kMaxThreads) + "], got " +
                   std::to_string(options.num_threads);
    return result;
  }
  if (surface_points.size() != surface_normals.size()) {
    result.error = "surface_normals size differs from surface_points size";
    return result;
  }
  if (keypoints.size() != keypoint_normals.size()) {
    result.error = "keypoint_normals size differs from keypoints size";
    return result;
  }
  const double lattice_radius = params.supportRadius();
  double radius = lattice_radius;
  if (options.search_radius != 0) {
    // A radius that cannot hold the lattice would silently crop the image (PCL derives the bin
    // size from it instead); refuse it. The tolerance absorbs float rounding of bin_size.
    if (!(options.search_radius >= lattice_radius * (1 - 1e-6))) {
      std::ostringstream msg;
      msg << "search_radius " << options.search_radius << " is smaller than the support radius "
          << lattice_radius << " of the lattice (image_width x bin_size)";
      result.error = msg.str();
      return result;
    }
    radius = options.search_radius;
  }

  // Cells of half the radius: a ball query then touches about 2x the ball's points instead of
  // 3x with radius-sized cells. Coarser cells only if the extent needs too many.
  detail::UniformGrid grid;
  if (!grid.build(surface_points, 0.5 * radius) && !grid.build(surface_points, radius)) {
    std::ostringstream msg;
    msg << "bin_size " << params.bin_size << " (search radius " << radius
        << ") is too small for the extent of the surface: its grid holds at most 2^21 cells of "
           "that size per axis";
    result.error = msg.str();
    return result;
  }
  std::vector<Eigen::Vector3f> normals(grid.order().size());
  for (std::size_t k = 0; k < normals.size(); ++k) {
    normals[k] = surface_normals[grid.order()[k]];
    const float len = normals[k].norm();
    if (len > 0) normals[k] /= len;
  }

  const int size = params.descriptorSize();
  result.descriptor_size = size;
  result.descriptors.assign(keypoints.size() * static_cast<std::size_t>(size),
                            std::numeric_limits<float>::quiet_NaN());
  result.valid.assign(keypoints.size(), 0);
  // FLANN's radius test is `squared distance < r^2` in float; using the same keeps the support
  // counts (min_support_points, PCL's normalisation) identical to a pcl::KdTree search.
  const float radius_sq = static_cast<float>(radius * radius);
  const bool mrr = params.layout == SpinImageLayout::kJohnson && params.store_mrr;
  const std::vector<Eigen::Vector3f>& pts = grid.points();
  const long num_keypoints = static_cast<long>(keypoints.size());

#ifdef _OPENMP
  const int threads = options.num_threads > 0 ? options.num_threads : omp_get_max_threads();
#pragma omp parallel num_threads(threads)
#endif
  {
    detail::SpinImageAccumulator acc(params);
#ifdef _OPENMP
#pragma omp for schedule(dynamic, 32)
#endif
    for (long i = 0; i < num_keypoints; ++i) {
      if (isCancelled(options.cancel)) continue;  // the remaining chunks finish at once
      const Eigen::Vector3f& p = keypoints[i];
      if (!p.allFinite() || !acc.begin(p, keypoint_normals[i])) continue;
      std::size_t count = 0;
      grid.forEachRunInBall(p, radius, [&](std::size_t first, std::size_t last) {
        for (std::size_t k = first; k < last; ++k) {
          if ((pts[k] - p).squaredNorm() >= radius_sq) continue;
          ++count;
          acc.add(pts[k], normals[k]);
        }
      });
      float* out = result.descriptors.data() + static_cast<std::size_t>(i) * size;
      if (count < static_cast<std::size_t>(params.min_support_points) || !acc.finish(out)) {
        std::fill(out, out + size, std::numeric_limits<float>::quiet_NaN());
        continue;
      }
      if (mrr) haarForward2D(out, params.image_width);
      result.valid[i] = 1;
    }
  }
  if (isCancelled(options.cancel)) {
    result.error = cancelledReason();
    return result;
  }
  result.num_invalid = static_cast<std::size_t>(
      std::count(result.valid.begin(), result.valid.end(), std::uint8_t{0}));
  result.ok = true;
  return result;
}

}  // namespace pcl_spinrec
