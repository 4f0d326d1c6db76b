// Explicit instantiations of FastMarchingResampler for the common point types.
#include <pcl/point_types.h>

#include "pcl_spinrec/filters/impl/fast_marching_resampler.hpp"

template class pcl_spinrec::FastMarchingResampler<pcl::PointNormal>;
template class pcl_spinrec::FastMarchingResampler<pcl::PointXYZRGBNormal>;
template class pcl_spinrec::FastMarchingResampler<pcl::PointXYZINormal>;
template class pcl_spinrec::FastMarchingResampler<pcl::PointXYZ>;
template class pcl_spinrec::FastMarchingResampler<pcl::PointXYZI>;  // the usual TLS point type
