target_sources(pcl_spinrec PRIVATE mesh_io.cpp)
