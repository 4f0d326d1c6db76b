// Explicit instantiations of PlanarRegionFilter for the common point types.
#include <pcl/point_types.h>

#include "pcl_spinrec/filters/impl/planar_region_filter.hpp"

template class pcl_spinrec::PlanarRegionFilter<pcl::PointNormal>;
template class pcl_spinrec::PlanarRegionFilter<pcl::PointXYZRGBNormal>;
template class pcl_spinrec::PlanarRegionFilter<pcl::PointXYZINormal>;
template class pcl_spinrec::PlanarRegionFilter<pcl::PointXYZ>;
template class pcl_spinrec::PlanarRegionFilter<pcl::PointXYZI>;  // the usual TLS point type
