# Tests of the spin_image stage: pcl_spinrec_add_test(...)
