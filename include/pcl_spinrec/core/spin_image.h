#pragma once
/// \file spin_image.h
/// Spin images of oriented points (paper §3.1, Eq. (1); Johnson & Hebert 1999), in two lattice
/// layouts, and a batch function over many keypoints. std + Eigen only.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "pcl_spinrec/core/execution_context.h"

namespace pcl_spinrec {

/// Which lattice the spin map of Eq. (1) is accumulated onto.
enum class SpinImageLayout {
  /// Johnson & Hebert: W x W lattice nodes, row r at height beta = (r - W/2) * b (row 0 is the
  /// most negative beta), column c at radial distance alpha = c * b. A point contributes when
  /// alpha in [0, W*b) and beta in [-W*b/2, W*b/2). Its four bilinear weights go to the nodes
  /// around it; a weight that would land on the missing node row/column W is dropped, so the
  /// image changes continuously when a point crosses the support border. Values are raw weight
  /// sums (each point adds at most 1); Johnson's correlation is invariant to scale. Width must
  /// be a power of two for the MRR (§4.4).
  kJohnson,
  /// pcl::SpinImageEstimation (rectangular mode): (W+1) alpha rows x (2W+1) beta columns,
  /// beta offset by +W, |cos| support-angle test, the image normalised to sum 1. Support radius
  /// r = sqrt(2) * W * b (PCL derives b = r / (W sqrt 2)); the cylinder of radius and half-height
  /// W*b is inscribed in the search sphere. Never transformed to MRR.
  kPcl,
};

/// Parameters of one spin image. Lengths are in the input's units.
struct SpinImageParams {
  int image_width = 16;  ///< W: Johnson W x W nodes, PCL (W+1) x (2W+1). Johnson needs 2^k.
  float bin_size = 0;    ///< b, input units; 0 = the caller must derive it (sampling interval)
  /// Support angle A_s (degrees). Johnson: x contributes if angle(n, n_x) < A_s (signed normals;
  /// >= 180 disables). PCL: |cos angle| >= cos A_s (unoriented; >= 90 disables, like PCL's 0).
  float support_angle_deg = 60;
  /// Fewer points than this in the support sphere (supportRadius(), the origin included, as PCL
  /// counts them) gives a NaN descriptor.
  int min_support_points = 4;
  SpinImageLayout layout = SpinImageLayout::kJohnson;
  /// Johnson layout: store the Haar MRR of the image (haar.h, paper §4.4: "all spin images are
  /// stored by MRR") instead of the plain image. Ignored for the PCL layout.
  bool store_mrr = true;

  /// Number of values of one descriptor: W*W or (W+1)*(2W+1).
  int descriptorSize() const;
  /// Rows (alpha for PCL, beta for Johnson) and columns of the row-major image.
  int rows() const;
  int cols() const;
  /// Radius of the smallest sphere around p holding every point that can contribute (input
  /// units): W*b*sqrt(1.25) for Johnson, W*b*sqrt(2) for PCL.
  double supportRadius() const;
  /// Inverse of supportRadius(): the bin size whose support sphere has this radius.
  double binSizeForRadius(double radius) const;
  /// True when usable; otherwise `why` (if given) names the offending parameter.
  bool validate(std::string* why = nullptr) const;
};

/// Default parameters for a descriptor of `descriptor_size` values: (W+1)(2W+1) values give
/// the PCL layout with pcl::SpinImageEstimation's constructor defaults (support angle off,
/// min_support_points 0); W*W values (W = 2^k) give the Johnson layout with the defaults above.
/// Other sizes return image_width = 0 (fails validate()).
SpinImageParams spinImageParamsForSize(int descriptor_size);

/// A read-only view of support points and their unit normals (same length).
struct SupportSet {
  const Eigen::Vector3f* points = nullptr;
  const Eigen::Vector3f* normals = nullptr;
  std::size_t size = 0;
};

/// Computes one plain spin image (row-major, rows() x cols(); never MRR) of the oriented point
/// (p, n) from `support`, the points the caller found within supportRadius() of p (points
/// farther away are cropped anyway but count toward min_support_points). `n` is normalised
/// here; support normals must be unit length. Returns false and leaves `out` unspecified when
/// n is zero or not finite, when support.size < min_support_points, or when no weight lands on
/// the image (the caller writes NaN). `params` must validate().
bool computeSpinImage(const Eigen::Vector3f& p, const Eigen::Vector3f& n, const SupportSet& support,
                      const SpinImageParams& params, float* out);

/// Options of the batch function that are not part of the descriptor (threads and cancellation
/// are the ExecutionContext's).
struct SpinImageBatchOptions {
  double search_radius = 0;  ///< input units; 0 = params.supportRadius(); smaller is an error
  /// Streaming, for scenes whose descriptors would not fit in memory at once: when set, the
  /// keypoints are processed in consecutive blocks of `block_size` (0 = all at once) and each
  /// block's descriptors (count x descriptor_size, NaN rows where valid[i] is 0) are handed to
  /// `on_block` from the calling thread, in keypoint order, instead of being stored in the
  /// result (whose `descriptors` and `valid` then stay empty). The buffers are reused after
  /// the call returns. Returning false stops the batch: the result is !ok with error
  /// "stopped by on_block".
  std::size_t block_size = 0;
  std::function<bool(std::size_t first, std::size_t count, const float* descriptors,
                     const std::uint8_t* valid)>
      on_block;
  /// Flat supports (Johnson layout; 1 = off): a keypoint whose image would have more than
  /// this fraction of its weight in the three rows around beta = 0 (every point of a plane has
  /// that image) gets no image (valid 0, NaN row). A first pass over its support sums the two
  /// weights without building the image; only supports flat by a margin (0.01 + 1e-5 x the
  /// descriptor size) are skipped, so the images near the fraction are computed and left to
  /// the caller's own test (comparisonImages() applies max_planar_fraction to the finished
  /// images). Must be in (0, 1].
  float skip_flat_fraction = 1.f;
};

/// Descriptors of many keypoints.
struct SpinImageBatchResult {
  bool ok = false;                  ///< false: bad parameters or input, see `error`
  std::string error;                ///< what was wrong when !ok
  int descriptor_size = 0;          ///< values per keypoint
  std::vector<float> descriptors;   ///< keypoints x descriptor_size; NaN rows where !valid
  std::vector<std::uint8_t> valid;  ///< 1 when the keypoint's descriptor was computed
  ///< (both empty when streamed: SpinImageBatchOptions::on_block)
  std::size_t num_invalid = 0;  ///< number of NaN rows
};

/// Spin images (MRR when params.store_mrr and Johnson layout) of the oriented keypoints
/// (keypoints[i], keypoint_normals[i]) over the surface (surface_points, surface_normals). The
/// surface is indexed by a uniform grid of cell size = search radius; non-finite surface points
/// are ignored; surface normals are normalised. Deterministic for any thread count.
/// `ctx`: ctx.num_threads OpenMP threads (output does not depend on it); when ctx.cancel is set,
/// the remaining keypoints are skipped and the result is !ok.
SpinImageBatchResult computeSpinImages(const std::vector<Eigen::Vector3f>& surface_points,
                                       const std::vector<Eigen::Vector3f>& surface_normals,
                                       const std::vector<Eigen::Vector3f>& keypoints,
                                       const std::vector<Eigen::Vector3f>& keypoint_normals,
                                       const SpinImageParams& params,
                                       const SpinImageBatchOptions& options = {},
                                       const ExecutionContext& ctx = ExecutionContext());

/// Median nearest-neighbour distance (input units) over at most `max_samples` evenly spaced
/// finite points: the sampling interval used as the default bin size (§3.1: b ~ resolution).
/// Returns 0 when fewer than two finite points exist.
double estimateSamplingInterval(const std::vector<Eigen::Vector3f>& points,
                                std::size_t max_samples = 2000);

}  // namespace pcl_spinrec
