# Planar-region filter (paper §4.5).
target_sources(pcl_spinrec_core PRIVATE planar_regions.cpp)
target_sources(pcl_spinrec PRIVATE planar_region_filter.cpp)
