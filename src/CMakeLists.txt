# One folder per stage; each adds its core sources (std + Eigen) to pcl_spinrec_core and its
# PCL adapter sources to pcl_spinrec.
add_subdirectory(mesh)
add_subdirectory(io)
add_subdirectory(normal_averaging)
add_subdirectory(spin_image)
add_subdirectory(fast_marching)
add_subdirectory(simulation)
add_subdirectory(recognition)
add_subdirectory(planar)
# The evaluation support library of the apps, tests and benchmarks (not installed).
if(PCL_SPINREC_BUILD_APPS OR PCL_SPINREC_BUILD_TESTS OR PCL_SPINREC_BUILD_BENCHMARKS)
  add_subdirectory(evaluation)
endif()
