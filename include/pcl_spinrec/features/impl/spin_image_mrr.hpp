#pragma once

#include <pcl/common/point_tests.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
#include <sstream>

#include "pcl_spinrec/core/haar.h"
#include "pcl_spinrec/features/spin_image_mrr.h"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pcl_spinrec {

template <typename PointInT, typename PointNT, typename PointOutT>
SpinImageMRR<PointInT, PointNT, PointOutT>::SpinImageMRR()
    : params_(spinImageParamsForSize(kDescriptorSize)) {
  feature_name_ = "SpinImageMRR";
}

template <typename PointInT, typename PointNT, typename PointOutT>
void SpinImageMRR<PointInT, PointNT, PointOutT>::setSupportAngleCos(double cos_angle) {
  const double kPi = 3.14159265358979323846;
  // PCL: 0 means "no support angle"; 90 deg disables the PCL-layout test the same way. A value
  // outside [-1, 1] (or NaN) is not clamped: compute() refuses it by name.
  bad_support_angle_cos_ = !(cos_angle >= -1.0 && cos_angle <= 1.0);
  if (bad_support_angle_cos_) {
    bad_cos_value_ = cos_angle;
    return;
  }
  params_.support_angle_deg = static_cast<float>(std::acos(cos_angle) * 180.0 / kPi);
}

template <typename PointInT, typename PointNT, typename PointOutT>
bool SpinImageMRR<PointInT, PointNT, PointOutT>::fail(const std::string& message) {
  PCL_ERROR("[pcl_spinrec::%s::initCompute] %s\n", getClassName().c_str(), message.c_str());
  this->deinitCompute();
  return false;
}

template <typename PointInT, typename PointNT, typename PointOutT>
bool SpinImageMRR<PointInT, PointNT, PointOutT>::initCompute() {
  // Not Feature::initCompute(): it would insist on a radius and build a KdTree (or an
  // OrganizedNeighbor for TLS grids) that the grid path never uses.
  if (!pcl::PCLBase<PointInT>::initCompute()) {
    PCL_ERROR("[pcl_spinrec::%s::initCompute] no input cloud\n", getClassName().c_str());
    return false;
  }
  if (input_->empty()) return fail("the input cloud is empty");
  if (!surface_) {
    fake_surface_ = true;
    surface_ = input_;
  }
  if (k_ != 0) return fail("k-search (setKSearch) is not supported; spin images use a radius");
  if (search_radius_ < 0) return fail("the search radius (setRadiusSearch) must be >= 0");
  if (!normals_) return fail("no normals given (setInputNormals, one per surface point)");
  if (normals_->size() != surface_->size()) {
    std::ostringstream msg;
    msg << "setInputNormals has " << normals_->size() << " normals but the search surface has "
        << surface_->size() << " points (normals belong to the surface)";
    return fail(msg.str());
  }
  if (surface_ != input_) {
    if (origin_normals_ && origin_normals_->size() != input_->size()) {
      return fail("setInputOriginNormals must give one normal per input point");
    }
    if (!origin_normals_ && !pcl::traits::has_normal_v<PointInT>) {
      return fail(
          "the search surface is not the input: give origin normals with "
          "setInputOriginNormals, or use setInputCloud(surface) + setIndices(keypoints)");
    }
  }
  for (const auto index : *indices_) {
    if (index < 0 || static_cast<std::size_t>(index) >= input_->size()) {
      std::ostringstream msg;
      msg << "setIndices holds index " << index << " but the input cloud has " << input_->size()
          << " points";
      return fail(msg.str());
    }
  }
  if (!resolveParams()) return false;
  if (tree_ && tree_->getInputCloud() != surface_) tree_->setInputCloud(surface_);
  return true;
}

template <typename PointInT, typename PointNT, typename PointOutT>
bool SpinImageMRR<PointInT, PointNT, PointOutT>::resolveParams() {
  SpinImageParams params = params_;
  std::ostringstream msg;
  if (bad_support_angle_cos_) {
    msg << "setSupportAngleCos: the cosine must be in [-1, 1], got " << bad_cos_value_;
    return fail(msg.str());
  }
  if (threads_ > static_cast<unsigned>(kMaxThreads)) {
    msg << "setNumberOfThreads: num_threads must be in [0, " << kMaxThreads << "], got "
        << threads_;
    return fail(msg.str());
  }
  if (params.min_support_points < 0) {
    msg << "setMinPointCountInNeighbourhood: min_support_points must be at most " << INT_MAX;
    return fail(msg.str());
  }
  if (!(params.bin_size >= 0) || !std::isfinite(params.bin_size)) {
    msg << "bin_size must be > 0 (or 0 to derive it), got " << params.bin_size;
    return fail(msg.str());
  }
  if (params.bin_size == 0 && params.image_width > 0) {
    if (search_radius_ > 0) {
      params.bin_size = static_cast<float>(params.binSizeForRadius(search_radius_));
    } else {
      std::vector<Eigen::Vector3f> points(surface_->size());
      for (std::size_t i = 0; i < points.size(); ++i) points[i] = (*surface_)[i].getVector3fMap();
      params.bin_size = static_cast<float>(estimateSamplingInterval(points));
      if (!(params.bin_size > 0)) {
        return fail("bin_size is 0 and no radius is set, and the surface has no sampling interval");
      }
    }
  }
  std::string why;
  if (!params.validate(&why)) return fail(why);
  if (params.descriptorSize() != kDescriptorSize) {
    msg << "image_width " << params.image_width << " with this layout gives "
        << params.descriptorSize() << " values but the output type holds " << kDescriptorSize;
    return fail(msg.str());
  }
  const double lattice_radius = params.supportRadius();
  if (search_radius_ > 0 && search_radius_ < lattice_radius * (1 - 1e-6)) {
    msg << "the search radius " << search_radius_ << " is smaller than the support radius "
        << lattice_radius << " that image_width x bin_size needs";
    return fail(msg.str());
  }
  resolved_ = params;
  resolved_radius_ = search_radius_ > 0 ? search_radius_ : lattice_radius;
  return true;
}

template <typename PointInT, typename PointNT, typename PointOutT>
bool SpinImageMRR<PointInT, PointNT, PointOutT>::originNormal(int input_index,
                                                              Eigen::Vector3f* normal) const {
  if (surface_ == input_) {
    *normal = (*normals_)[input_index].getNormalVector3fMap();
  } else if (origin_normals_) {
    *normal = (*origin_normals_)[input_index].getNormalVector3fMap();
  } else if constexpr (pcl::traits::has_normal_v<PointInT>) {
    *normal = (*input_)[input_index].getNormalVector3fMap();
  } else {
    return false;
  }
  return true;
}

template <typename PointInT, typename PointNT, typename PointOutT>
void SpinImageMRR<PointInT, PointNT, PointOutT>::computeFeature(PointCloudOut& output) {
  std::vector<Eigen::Vector3f> surface_points(surface_->size());
  std::vector<Eigen::Vector3f> surface_normals(surface_->size());
  for (std::size_t i = 0; i < surface_points.size(); ++i) {
    surface_points[i] = (*surface_)[i].getVector3fMap();
    surface_normals[i] = (*normals_)[i].getNormalVector3fMap();
  }
  const Eigen::Vector3f nan = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  std::vector<Eigen::Vector3f> keypoints(indices_->size());
  std::vector<Eigen::Vector3f> keypoint_normals(indices_->size(), nan);
  for (std::size_t i = 0; i < indices_->size(); ++i) {
    const int index = (*indices_)[i];
    keypoints[i] = (*input_)[index].getVector3fMap();
    if (!originNormal(index, &keypoint_normals[i])) keypoint_normals[i] = nan;
  }

  SpinImageBatchResult result;
  if (!tree_) {
    SpinImageBatchOptions options;
    options.search_radius = resolved_radius_;
    ExecutionContext ctx;
    ctx.num_threads = static_cast<int>(threads_);  // at most kMaxThreads (resolveParams())
    result = computeSpinImages(surface_points, surface_normals, keypoints, keypoint_normals,
                               resolved_, options, ctx);
  } else {
    computeWithSearch(surface_points, surface_normals, keypoints, keypoint_normals, &result);
  }
  if (!result.ok) {
    PCL_ERROR("[pcl_spinrec::%s::computeFeature] %s\n", getClassName().c_str(),
              result.error.c_str());
    output.width = output.height = 0;
    output.clear();
    return;
  }
  for (std::size_t i = 0; i < output.size(); ++i) {
    const float* row = result.descriptors.data() + i * kDescriptorSize;
    std::copy(row, row + kDescriptorSize, output[i].histogram);
    if (!result.valid[i]) output.is_dense = false;
  }
}

template <typename PointInT, typename PointNT, typename PointOutT>
void SpinImageMRR<PointInT, PointNT, PointOutT>::computeWithSearch(
    const std::vector<Eigen::Vector3f>& surface_points,
    const std::vector<Eigen::Vector3f>& surface_normals,
    const std::vector<Eigen::Vector3f>& keypoints,
    const std::vector<Eigen::Vector3f>& keypoint_normals, SpinImageBatchResult* result) const {
  std::vector<Eigen::Vector3f> unit_normals(surface_normals.size());
  for (std::size_t i = 0; i < unit_normals.size(); ++i) {
    const float len = surface_normals[i].norm();
    unit_normals[i] = len > 0 ? Eigen::Vector3f(surface_normals[i] / len) : surface_normals[i];
  }
  const int size = kDescriptorSize;
  result->descriptor_size = size;
  result->descriptors.assign(keypoints.size() * size, std::numeric_limits<float>::quiet_NaN());
  result->valid.assign(keypoints.size(), 0);
  const bool mrr = resolved_.layout == SpinImageLayout::kJohnson && resolved_.store_mrr;
  const long num_keypoints = static_cast<long>(keypoints.size());
#ifdef _OPENMP
  const int threads = threads_ > 0 ? static_cast<int>(threads_) : omp_get_max_threads();
#pragma omp parallel num_threads(threads)
#endif
  {
    pcl::Indices neighbours;
    std::vector<float> sqr_distances;
    std::vector<Eigen::Vector3f> points, normals;
#ifdef _OPENMP
#pragma omp for schedule(dynamic, 32)
#endif
    for (long i = 0; i < num_keypoints; ++i) {
      const PointInT& query = (*input_)[(*indices_)[i]];
      if (!pcl::isFinite(query)) continue;
      tree_->radiusSearch(query, resolved_radius_, neighbours, sqr_distances, 0);
      points.clear();
      normals.clear();
      for (const auto k : neighbours) {
        points.push_back(surface_points[k]);
        normals.push_back(unit_normals[k]);
      }
      const SupportSet support{points.data(), normals.data(), points.size()};
      float* out = result->descriptors.data() + static_cast<std::size_t>(i) * size;
      if (!computeSpinImage(keypoints[i], keypoint_normals[i], support, resolved_, out)) {
        std::fill(out, out + size, std::numeric_limits<float>::quiet_NaN());
        continue;
      }
      if (mrr) haarForward2D(out, resolved_.image_width);
      result->valid[i] = 1;
    }
  }
  result->num_invalid = static_cast<std::size_t>(
      std::count(result->valid.begin(), result->valid.end(), std::uint8_t{0}));
  result->ok = true;
}

}  // namespace pcl_spinrec

#define PCL_SPINREC_INSTANTIATE_SpinImageMRR(T, NT, OutT) \
  template class pcl_spinrec::SpinImageMRR<T, NT, OutT>;
