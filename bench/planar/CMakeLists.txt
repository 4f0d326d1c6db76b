# Benchmarks of the planar-region filter (paper §4.5).
pcl_spinrec_add_benchmark(bench_planar_filter bench_planar_filter.cpp)
