target_sources(pcl_spinrec_core PRIVATE similarity.cpp correspondences.cpp grouping.cpp
                                        verification.cpp point_grid.cpp recognition.cpp)
