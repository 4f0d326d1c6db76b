# Tests of the planar-region filter (paper §4.5).
pcl_spinrec_add_test(test_planar_regions_core CORE_ONLY SOURCES test_planar_regions_core.cpp LABELS core)
pcl_spinrec_add_test(test_planar_region_filter SOURCES test_planar_region_filter.cpp LABELS adapter)
pcl_spinrec_add_test(test_planar_case3 SOURCES test_planar_case3.cpp LABELS integration slow)
