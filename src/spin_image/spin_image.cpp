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

namespace {

/// The checks of computeSpinImages()'s inputs; sets the search radius (the lattice's support
/// radius unless options.search_radius is set). An empty string when they pass.
std::string checkBatchInputs(const std::vector<Eigen::Vector3f>& surface_points,
                             const std::vector<Eigen::Vector3f>& surface_normals,
                             const std::vector<Eigen::Vector3f>& keypoints,
                             const std::vector<Eigen::Vector3f>& keypoint_normals,
                             const SpinImageParams& params, const SpinImageBatchOptions& options,
                             const ExecutionContext& ctx, double& radius) {
  std::string why;
  if (!params.validate(&why)) return why;
  if (!ctx.validate(&why)) return why;
  if (surface_points.size() != surface_normals.size())
    return "surface_normals size differs from surface_points size";
  if (keypoints.size() != keypoint_normals.size())
    return "keypoint_normals size differs from keypoints size";
  if (!(options.skip_flat_fraction > 0.f && options.skip_flat_fraction <= 1.f))
    return "skip_flat_fraction must be in (0, 1], got " +
           std::to_string(options.skip_flat_fraction);
  const double lattice_radius = params.supportRadius();
  radius = lattice_radius;
  if (options.search_radius != 0) {
    // A radius that cannot hold the lattice would silently crop the image (PCL derives the bin
    // size from it instead); refuse it. The tolerance absorbs float rounding of bin_size.
    if (!(options.search_radius >= lattice_radius * (1 - 1e-6))) {
      std::ostringstream msg;
      msg << "search_radius " << options.search_radius << " is smaller than the support radius "
          << lattice_radius << " of the lattice (image_width x bin_size)";
      return msg.str();
    }
    radius = options.search_radius;
  }
  return {};
}

/// The surface of a batch in grid order (points, unit normals and, for the flat pre-test,
/// coordinate arrays) and the images of single keypoints against it.
class SpinImageBatch {
 public:
  SpinImageBatch(const std::vector<Eigen::Vector3f>& surface_normals, const SpinImageParams& params,
                 const SpinImageBatchOptions& options, double radius)
      : params_(params), radius_(radius) {
    const int size = params.descriptorSize();
    // FLANN's radius test is `squared distance < r^2` in float; using the same keeps the
    // support counts (min_support_points, PCL's normalisation) identical to a pcl::KdTree
    // search.
    radius_sq_ = static_cast<float>(radius * radius);
    mrr_ = params.layout == SpinImageLayout::kJohnson && params.store_mrr;
    skip_flat_ = params.layout == SpinImageLayout::kJohnson && options.skip_flat_fraction < 1.f;
    // The margin covers the float image's rounding and the round-off cut of comparisonImages()
    // (bins below 1e-5 of the largest are zeroed: at most bins x 1e-5 of the total weight).
    flat_cut_ =
        static_cast<double>(options.skip_flat_fraction) + 0.01 + 1e-5 * static_cast<double>(size);
    surface_normals_ = &surface_normals;
  }

  /// Builds the grid of `surface_points`; false (with `error`) when the extent needs too many
  /// cells. Cells of half the radius: a ball query then touches about 2x the ball's points
  /// instead of 3x with radius-sized cells. Coarser cells only if the extent needs too many.
  bool build(const std::vector<Eigen::Vector3f>& surface_points, std::string& error) {
    if (!grid_.build(surface_points, 0.5 * radius_) && !grid_.build(surface_points, radius_)) {
      std::ostringstream msg;
      msg << "bin_size " << params_.bin_size << " (search radius " << radius_
          << ") is too small for the extent of the surface: its grid holds at most 2^21 cells "
             "of that size per axis";
      error = msg.str();
      return false;
    }
    normals_.resize(grid_.order().size());
    for (std::size_t k = 0; k < normals_.size(); ++k) {
      normals_[k] = (*surface_normals_)[grid_.order()[k]];
      const float len = normals_[k].norm();
      if (len > 0) normals_[k] /= len;
    }
    // The pre-test reads the surface as coordinate arrays (it vectorises).
    const std::vector<Eigen::Vector3f>& pts = grid_.points();
    if (skip_flat_) {
      for (auto& a : soa_) a.resize(pts.size());
      for (std::size_t k = 0; k < pts.size(); ++k)
        for (int a = 0; a < 3; ++a) {
          soa_[a][k] = pts[k][a];
          soa_[3 + a][k] = normals_[k][a];
        }
    }
    return true;
  }

  /// The block's keypoints [first, first + count) in grid-cell order (position -> k).
  void spatialOrder(const std::vector<Eigen::Vector3f>& keypoints, std::size_t first, long count,
                    std::vector<std::pair<std::uint64_t, long>>& spatial) const {
    spatial.resize(static_cast<std::size_t>(count));
    for (long k = 0; k < count; ++k) {
      std::int64_t c[3];
      grid_.cellOf(keypoints[first + static_cast<std::size_t>(k)], c);
      // Cells are in [-2, 2^21 + 1] per axis: 22 bits each after the shift by 2.
      const std::uint64_t cell = (static_cast<std::uint64_t>(c[0] + 2) << 44) |
                                 (static_cast<std::uint64_t>(c[1] + 2) << 22) |
                                 static_cast<std::uint64_t>(c[2] + 2);
      spatial[static_cast<std::size_t>(k)] = {cell, k};
    }
    std::sort(spatial.begin(), spatial.end());
  }

  /// The image of keypoint (p, n) into `out`; false leaves `out` to be written NaN.
  bool compute(const Eigen::Vector3f& p, const Eigen::Vector3f& n,
               detail::SpinImageAccumulator& acc, detail::FlatWeight& flat, float* out) const {
    if (!p.allFinite()) return false;
    // The flat pre-test runs first: most scene keypoints of a large scan stop here, before
    // their image is zeroed. (Both begin() calls refuse the same normals.)
    if (skip_flat_) {
      if (!flat.begin(p, n)) return false;
      // (The lattice lies within the support ball: no ball test needed for the weights.)
      grid_.forEachRunInBall(p, radius_, [&](std::size_t run_first, std::size_t run_last) {
        flat.addRun(soa_[0].data() + run_first, soa_[1].data() + run_first,
                    soa_[2].data() + run_first, soa_[3].data() + run_first,
                    soa_[4].data() + run_first, soa_[5].data() + run_first, run_last - run_first);
      });
      if (flat.total() > 0 && flat.flat() > flat_cut_ * flat.total()) return false;
    }
    if (!acc.begin(p, n)) return false;
    std::size_t support = 0;
    const std::vector<Eigen::Vector3f>& pts = grid_.points();
    grid_.forEachRunInBall(p, radius_, [&](std::size_t run_first, std::size_t run_last) {
      for (std::size_t j = run_first; j < run_last; ++j) {
        if ((pts[j] - p).squaredNorm() >= radius_sq_) continue;
        ++support;
        acc.add(pts[j], normals_[j]);
      }
    });
    if (support < static_cast<std::size_t>(params_.min_support_points) || !acc.finish(out))
      return false;
    if (mrr_) haarForward2D(out, params_.image_width);
    return true;
  }

 private:
  const SpinImageParams& params_;
  const double radius_;
  float radius_sq_ = 0.f;
  bool mrr_ = false, skip_flat_ = false;
  double flat_cut_ = 1.0;
  const std::vector<Eigen::Vector3f>* surface_normals_ = nullptr;
  detail::UniformGrid grid_;
  std::vector<Eigen::Vector3f> normals_;
  std::vector<float> soa_[6];
};

}  // namespace

SpinImageBatchResult computeSpinImages(const std::vector<Eigen::Vector3f>& surface_points,
                                       const std::vector<Eigen::Vector3f>& surface_normals,
                                       const std::vector<Eigen::Vector3f>& keypoints,
                                       const std::vector<Eigen::Vector3f>& keypoint_normals,
                                       const SpinImageParams& params,
                                       const SpinImageBatchOptions& options,
                                       const ExecutionContext& ctx) {
  SpinImageBatchResult result;
  double radius = 0.0;
  result.error = checkBatchInputs(surface_points, surface_normals, keypoints, keypoint_normals,
                                  params, options, ctx, radius);
  if (!result.error.empty()) return result;
  SpinImageBatch batch(surface_normals, params, options, radius);
  if (!batch.build(surface_points, result.error)) return result;

  const int size = params.descriptorSize();
  result.descriptor_size = size;
  const std::size_t num_keypoints = keypoints.size();
  const bool streamed = static_cast<bool>(options.on_block);
  const std::size_t block =
      streamed && options.block_size > 0
          ? std::min(options.block_size, std::max<std::size_t>(1, num_keypoints))
          : std::max<std::size_t>(1, num_keypoints);
  std::vector<float> buffer;
  std::vector<std::uint8_t> buffer_valid;
  float* descriptors = nullptr;
  std::uint8_t* valid = nullptr;
  if (streamed) {
    buffer.resize(block * static_cast<std::size_t>(size));
    buffer_valid.resize(block);
    descriptors = buffer.data();
    valid = buffer_valid.data();
  } else {
    result.descriptors.resize(num_keypoints * static_cast<std::size_t>(size));
    result.valid.assign(num_keypoints, 0);
    descriptors = result.descriptors.data();
    valid = result.valid.data();
  }
#ifdef _OPENMP
  const int threads = ctx.num_threads > 0 ? ctx.num_threads : omp_get_max_threads();
#endif
  std::size_t num_invalid = 0;
  std::vector<std::pair<std::uint64_t, long>> spatial;
  for (std::size_t first = 0; first < num_keypoints; first += block) {
    const long count = static_cast<long>(std::min(block, num_keypoints - first));
    // Streamed blocks reuse the buffer from index 0; stored ones write in place.
    const std::size_t offset = streamed ? 0 : first;
    // The block's keypoints are visited in grid-cell order (each writes its own slot, so the
    // output does not change): neighbouring keypoints share their support's cells, which then
    // come from cache instead of memory.
    batch.spatialOrder(keypoints, first, count, spatial);
#ifdef _OPENMP
#pragma omp parallel num_threads(threads)
#endif
    {
      detail::SpinImageAccumulator acc(params);
      detail::FlatWeight flat(params);
#ifdef _OPENMP
#pragma omp for schedule(dynamic, 32)
#endif
      for (long position = 0; position < count; ++position) {
        const long k = spatial[static_cast<std::size_t>(position)].second;
        const std::size_t slot = offset + static_cast<std::size_t>(k);
        const std::size_t i = first + static_cast<std::size_t>(k);
        float* out = descriptors + slot * size;
        // A cancelled run finishes the remaining chunks at once.
        const bool ok =
            !ctx.cancelled() && batch.compute(keypoints[i], keypoint_normals[i], acc, flat, out);
        valid[slot] = ok ? 1 : 0;
        if (!ok) std::fill(out, out + size, std::numeric_limits<float>::quiet_NaN());
      }
    }
    if (ctx.cancelled()) break;
    num_invalid += static_cast<std::size_t>(
        std::count(valid + offset, valid + offset + count, std::uint8_t{0}));
    if (streamed && !options.on_block(first, static_cast<std::size_t>(count), descriptors, valid)) {
      result.error = "stopped by on_block";
      return result;
    }
  }
  if (ctx.cancelled()) {
    result.error = cancelledReason();
    return result;
  }
  result.num_invalid = num_invalid;
  result.ok = true;
  return result;
}

}  // namespace pcl_spinrec
