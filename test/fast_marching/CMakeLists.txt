# Tests of the fast_marching stage (paper §4.3).
pcl_spinrec_add_test(test_fast_marching_core CORE_ONLY SOURCES test_fast_marching_core.cpp LABELS core)
pcl_spinrec_add_test(test_mesh_resampling_core CORE_ONLY SOURCES test_mesh_resampling_core.cpp LABELS core)
pcl_spinrec_add_test(test_fast_marching_resampler SOURCES test_fast_marching_resampler.cpp LABELS adapter)
