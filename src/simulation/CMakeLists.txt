# Sources of the simulation stage: target_sources(pcl_spinrec_core ...) / target_sources(pcl_spinrec ...)
