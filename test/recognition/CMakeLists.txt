# Tests of the recognition stage: pcl_spinrec_add_test(...)
