// Explicit instantiations of NormalAveraging for the tested point types.
#include <pcl/point_types.h>

#include "pcl_spinrec/filters/impl/normal_averaging.hpp"

template class pcl_spinrec::NormalAveraging<pcl::PointNormal>;
template class pcl_spinrec::NormalAveraging<pcl::PointXYZRGBNormal>;
template class pcl_spinrec::NormalAveraging<pcl::PointXYZINormal>;
