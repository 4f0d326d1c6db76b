# Benchmarks of the fast_marching stage
pcl_spinrec_add_benchmark(bench_fast_marching bench_fast_marching.cpp)
