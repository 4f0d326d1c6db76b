# Benchmarks of the spin_image stage
pcl_spinrec_add_benchmark(bench_spin_image bench_spin_image.cpp)
