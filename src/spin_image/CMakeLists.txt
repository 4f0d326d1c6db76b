# Sources of the spin_image stage (paper §3.1, §4.4).
target_sources(pcl_spinrec_core PRIVATE spin_image.cpp haar.cpp uniform_grid.cpp
                                        sampling_interval.cpp)
target_sources(pcl_spinrec PRIVATE spin_image_mrr.cpp)
