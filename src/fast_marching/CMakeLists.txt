# Sources of the fast_marching stage (paper §4.3).
target_sources(pcl_spinrec_core PRIVATE fast_marcher.cpp iso_line_sampler.cpp mesh_resampling.cpp)
target_sources(pcl_spinrec PRIVATE fast_marching_resampler.cpp)
