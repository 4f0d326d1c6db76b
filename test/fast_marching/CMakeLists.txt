# Tests of the fast_marching stage: pcl_spinrec_add_test(...)
