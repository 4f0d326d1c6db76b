# Tests of the spin_image stage (paper §3.1, §4.4).
pcl_spinrec_add_test(test_spin_image_haar CORE_ONLY SOURCES test_haar.cpp LABELS core)
pcl_spinrec_add_test(test_spin_image_core CORE_ONLY SOURCES test_spin_image_core.cpp LABELS core)
pcl_spinrec_add_test(test_spin_image_mrr SOURCES test_spin_image_mrr.cpp LABELS adapter)
pcl_spinrec_add_test(test_spin_image_pcl_reference SOURCES test_spin_image_pcl_reference.cpp
                     LABELS adapter)
pcl_spinrec_add_test(test_spin_image_point_types NO_PCH SOURCES test_point_types.cpp LABELS adapter)
if(PCL_SPINREC_FULL_SUITE)  # a compile-time proof (PCL_NO_PRECOMPILE), 2 minutes of build
  pcl_spinrec_add_test(test_spin_image_no_precompile NO_PCH
                       SOURCES test_spin_image_no_precompile.cpp LABELS adapter)
endif()
