# Tests of the simulation stage: pcl_spinrec_add_test(...)
