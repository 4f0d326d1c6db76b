# Sources of the spin_image stage: target_sources(pcl_spinrec_core ...) / target_sources(pcl_spinrec ...)
