# Sources of the recognition stage: target_sources(pcl_spinrec_core ...) / target_sources(pcl_spinrec ...)
