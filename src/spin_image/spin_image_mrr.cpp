// Explicit instantiations of SpinImageMRR for the advertised point types (DESIGN: templates only
// at the PCL boundary). Other types: define PCL_NO_PRECOMPILE before including the header.
#include "pcl_spinrec/features/spin_image_mrr.h"

#include <pcl/point_types.h>
#include <pcl/impl/instantiate.hpp>

#include "pcl_spinrec/features/impl/spin_image_mrr.hpp"
#include "pcl_spinrec/point_types.h"

#ifndef PCL_NO_PRECOMPILE
// PCL_INSTANTIATE_PRODUCT expands PCL_INSTANTIATE_<name>(...) for every combination.
#define PCL_INSTANTIATE_SpinImageMRR(T, NT, OutT) PCL_SPINREC_INSTANTIATE_SpinImageMRR(T, NT, OutT)
PCL_INSTANTIATE_PRODUCT(SpinImageMRR,
                        ((pcl::PointXYZ)(pcl::PointXYZI)(pcl::PointNormal)(pcl::PointXYZRGBNormal))(
                            (pcl::Normal)(pcl::PointNormal))((pcl_spinrec::SpinImageMRR256)(
                            pcl_spinrec::SpinImageMRR64)(pcl_spinrec::SpinImage153)))
#endif
