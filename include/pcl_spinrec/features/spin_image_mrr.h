#pragma once
/// \file spin_image_mrr.h
/// SpinImageMRR: spin images (paper §3.1, Eq. (1)) with the Haar multiresolution representation
/// (§4.4) as a pcl::FeatureFromNormals, and a faster drop-in for pcl::SpinImageEstimation.

#include <pcl/features/feature.h>

#include <string>

#include "pcl_spinrec/core/spin_image.h"
#include "pcl_spinrec/point_types.h"

namespace pcl_spinrec {

/// Computes one spin image per keypoint (setInputCloud + setIndices) over the search surface
/// (setSearchSurface; default the input), whose normals are given with setInputNormals
/// (FeatureFromNormals: the normals belong to the surface, unlike pcl::SpinImageEstimation).
///
/// - Layout and defaults follow PointOutT: SpinImage153 (or any 153-value type) gives PCL's
///   (W+1) x (2W+1) layout with W = 8 and PCL's constructor defaults (support angle off, no
///   minimum), so it replaces pcl::SpinImageEstimation; SpinImageMRR256 / SpinImageMRR64 give the
///   Johnson W x W layout, 60 deg support angle, stored as Haar MRR (haar.h) unless
///   setStoreMrr(false).
/// - Bin size: setBinSize(b); else derived from setRadiusSearch(r) as PCL does (b = r/(W sqrt 2)
///   for the PCL layout, r/(W sqrt 1.25) for Johnson); else the surface's sampling interval
///   (median nearest-neighbour distance, §3.1: b ~ mesh resolution). A radius smaller than the
///   lattice needs is an error, not a silent crop. k-search is refused.
/// - Search: with no setSearchMethod(), an internal uniform grid (never OrganizedNeighbor, also
///   for organized TLS grids); a user-given pcl::search object is used as given.
/// - Origin normals: the surface normal of the keypoint when the surface is the input;
///   otherwise setInputOriginNormals() (one per input point) or, if PointInT has normals, the
///   input point's own normal.
/// - A keypoint with a non-finite position or normal, fewer than getMinPointCountInNeighbourhood()
///   support points or an empty image gets NaN and output.is_dense = false; compute() never
///   throws. Results do not depend on the number of threads.
template <typename PointInT, typename PointNT, typename PointOutT>
class SpinImageMRR : public pcl::FeatureFromNormals<PointInT, PointNT, PointOutT> {
 public:
  using Ptr = pcl::shared_ptr<SpinImageMRR<PointInT, PointNT, PointOutT>>;
  using ConstPtr = pcl::shared_ptr<const SpinImageMRR<PointInT, PointNT, PointOutT>>;
  using PointCloudIn = pcl::PointCloud<PointInT>;
  using PointCloudN = pcl::PointCloud<PointNT>;
  using PointCloudNConstPtr = typename PointCloudN::ConstPtr;
  using PointCloudOut = pcl::PointCloud<PointOutT>;

  /// Number of values in PointOutT::histogram.
  static constexpr int kDescriptorSize =
      static_cast<int>(sizeof(PointOutT::histogram) / sizeof(float));

  SpinImageMRR();

  /// All spin-image parameters at once (bin_size 0 = derive, see the class comment).
  void setParams(const SpinImageParams& params) { params_ = params; }
  const SpinImageParams& getParams() const { return params_; }

  void setImageWidth(int width) { params_.image_width = width; }
  int getImageWidth() const { return params_.image_width; }
  /// Bin size b in input units (0 = derive).
  void setBinSize(float bin_size) { params_.bin_size = bin_size; }
  float getBinSize() const { return params_.bin_size; }
  /// As pcl::SpinImageEstimation::setSupportAngle(): the cosine of the support angle, in
  /// [-1, 1] (PCL's 0 = no support angle test; SpinImageParams::support_angle_deg says how each
  /// layout applies it), so that code ported from PCL means the same. A value outside [-1, 1]
  /// is not clamped: compute() refuses it by name.
  void setSupportAngle(double support_angle_cos) { setSupportAngleCos(support_angle_cos); }
  /// The same as setSupportAngle(cosine).
  void setSupportAngleCos(double cos_angle);
  /// Support angle in degrees (SpinImageParams::support_angle_deg).
  void setSupportAngleDegrees(float degrees) {
    params_.support_angle_deg = degrees;
    bad_support_angle_cos_ = false;
  }
  float getSupportAngleDegrees() const { return params_.support_angle_deg; }
  void setMinPointCountInNeighbourhood(unsigned count) {
    params_.min_support_points = static_cast<int>(count);
  }
  unsigned getMinPointCountInNeighbourhood() const {
    return static_cast<unsigned>(params_.min_support_points);
  }
  void setLayout(SpinImageLayout layout) { params_.layout = layout; }
  SpinImageLayout getLayout() const { return params_.layout; }
  /// Johnson layout: true (default) stores the Haar MRR in `histogram`, false the plain image.
  void setStoreMrr(bool store_mrr) { params_.store_mrr = store_mrr; }
  bool getStoreMrr() const { return params_.store_mrr; }
  /// OpenMP threads; 0 = all cores.
  void setNumberOfThreads(unsigned threads) { threads_ = threads; }
  unsigned getNumberOfThreads() const { return threads_; }
  /// Normals of the input cloud (one per input point), used as origin normals when the search
  /// surface is not the input.
  void setInputOriginNormals(const PointCloudNConstPtr& normals) { origin_normals_ = normals; }

  /// The parameters the last compute() used (bin size resolved), and its search radius.
  const SpinImageParams& getResolvedParams() const { return resolved_; }
  double getResolvedRadius() const { return resolved_radius_; }

  /// "SpinImageMRR" (public here; protected in pcl::Feature).
  using pcl::Feature<PointInT, PointOutT>::getClassName;

 protected:
  using pcl::Feature<PointInT, PointOutT>::feature_name_;
  using pcl::Feature<PointInT, PointOutT>::input_;
  using pcl::Feature<PointInT, PointOutT>::indices_;
  using pcl::Feature<PointInT, PointOutT>::surface_;
  using pcl::Feature<PointInT, PointOutT>::fake_surface_;
  using pcl::Feature<PointInT, PointOutT>::tree_;
  using pcl::Feature<PointInT, PointOutT>::search_radius_;
  using pcl::Feature<PointInT, PointOutT>::k_;
  using pcl::FeatureFromNormals<PointInT, PointNT, PointOutT>::normals_;

  /// PCLBase::initCompute + the Feature checks, without building a default search tree.
  bool initCompute() override;
  void computeFeature(PointCloudOut& output) override;

 private:
  bool fail(const std::string& message);
  bool resolveParams();
  bool originNormal(int input_index, Eigen::Vector3f* normal) const;
  void computeWithSearch(const std::vector<Eigen::Vector3f>& surface_points,
                         const std::vector<Eigen::Vector3f>& surface_normals,
                         const std::vector<Eigen::Vector3f>& keypoints,
                         const std::vector<Eigen::Vector3f>& keypoint_normals,
                         SpinImageBatchResult* result) const;

  SpinImageParams params_;
  SpinImageParams resolved_;
  double resolved_radius_ = 0;
  unsigned threads_ = 0;
  PointCloudNConstPtr origin_normals_;
  bool bad_support_angle_cos_ = false;  ///< setSupportAngleCos() got a value outside [-1, 1]
  double bad_cos_value_ = 0.0;
};

}  // namespace pcl_spinrec

#ifdef PCL_NO_PRECOMPILE
#include "pcl_spinrec/features/impl/spin_image_mrr.hpp"
#endif
