pcl_spinrec_add_test(test_normal_averaging_core CORE_ONLY SOURCES test_normal_averaging_core.cpp
                     LABELS core)
pcl_spinrec_add_test(test_normal_averaging_filter SOURCES test_normal_averaging_filter.cpp
                     LABELS adapter)
