#pragma once
/// \file point_types.h
/// Registered spin-image descriptor types. Unlike pcl::Histogram<N>, these are registered with
/// POINT_CLOUD_REGISTER_POINT_STRUCT (PCD save/load works) and specialise
/// pcl::DefaultPointRepresentation, so pcl::KdTreeFLANN / pcl::search::KdTree search all of
/// their dimensions (Histogram<N> silently uses 3; pcl_notes §0.2).
///
/// Using them with a PCL template that PCL did not precompile for them (e.g. KdTreeFLANN) needs
/// the template's impl: define PCL_NO_PRECOMPILE before the PCL includes, or include the impls,
/// e.g. <pcl/kdtree/impl/kdtree_flann.hpp> (+ <pcl/search/impl/search.hpp> and
/// <pcl/search/impl/kdtree.hpp> for pcl::search::KdTree).

#include <pcl/point_cloud.h>
#include <pcl/point_representation.h>
#include <pcl/point_types.h>
#include <pcl/register_point_struct.h>

#include <algorithm>
#include <ostream>

namespace pcl_spinrec {
namespace detail {
inline std::ostream& printHistogram(std::ostream& os, const float* values, int size) {
  os << "(";
  for (int i = 0; i < size; ++i) os << (i ? ", " : "") << values[i];
  return os << ")";
}
}  // namespace detail

/// 16 x 16 Johnson-layout spin image (SpinImageLayout::kJohnson, W = 16), the default output of
/// SpinImageMRR. `histogram` holds the Haar MRR (haar.h ordering: the first (16 >> L)^2 values
/// describe level L) unless SpinImageMRR::setStoreMrr(false) asked for the plain image.
struct SpinImageMRR256 {
  float histogram[256];
  static constexpr int descriptorSize() { return 256; }
  static constexpr int imageWidth() { return 16; }
  SpinImageMRR256() { std::fill_n(histogram, 256, 0.0f); }
  friend std::ostream& operator<<(std::ostream& os, const SpinImageMRR256& p) {
    return detail::printHistogram(os, p.histogram, 256);
  }
};

/// 8 x 8 Johnson-layout spin image (MRR or plain, as SpinImageMRR256).
struct SpinImageMRR64 {
  float histogram[64];
  static constexpr int descriptorSize() { return 64; }
  static constexpr int imageWidth() { return 8; }
  SpinImageMRR64() { std::fill_n(histogram, 64, 0.0f); }
  friend std::ostream& operator<<(std::ostream& os, const SpinImageMRR64& p) {
    return detail::printHistogram(os, p.histogram, 64);
  }
};

/// pcl::SpinImageEstimation's layout for W = 8: 9 alpha rows x 17 beta columns, row-major,
/// normalised to sum 1 (SpinImageLayout::kPcl). A drop-in for pcl::Histogram<153>.
struct SpinImage153 {
  float histogram[153];
  static constexpr int descriptorSize() { return 153; }
  static constexpr int imageWidth() { return 8; }
  SpinImage153() { std::fill_n(histogram, 153, 0.0f); }
  friend std::ostream& operator<<(std::ostream& os, const SpinImage153& p) {
    return detail::printHistogram(os, p.histogram, 153);
  }
};

}  // namespace pcl_spinrec

// Registration must be in the global namespace with fully qualified names (pcl_notes §2.6).
POINT_CLOUD_REGISTER_POINT_STRUCT(pcl_spinrec::SpinImageMRR256,
                                  (float[256], histogram, spin_image_mrr))
POINT_CLOUD_REGISTER_POINT_STRUCT(pcl_spinrec::SpinImageMRR64,
                                  (float[64], histogram, spin_image_mrr))
POINT_CLOUD_REGISTER_POINT_STRUCT(pcl_spinrec::SpinImage153, (float[153], histogram, spin_image))

namespace pcl {
/// All 256 values are search dimensions.
template <>
class DefaultPointRepresentation<pcl_spinrec::SpinImageMRR256>
    : public DefaultFeatureRepresentation<pcl_spinrec::SpinImageMRR256> {};
/// All 64 values are search dimensions.
template <>
class DefaultPointRepresentation<pcl_spinrec::SpinImageMRR64>
    : public DefaultFeatureRepresentation<pcl_spinrec::SpinImageMRR64> {};
/// All 153 values are search dimensions.
template <>
class DefaultPointRepresentation<pcl_spinrec::SpinImage153>
    : public DefaultFeatureRepresentation<pcl_spinrec::SpinImage153> {};
}  // namespace pcl
