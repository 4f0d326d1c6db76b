# Sources of the fast_marching stage: target_sources(pcl_spinrec_core ...) / target_sources(pcl_spinrec ...)
