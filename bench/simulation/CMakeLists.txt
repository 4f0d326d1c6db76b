# Benchmarks of the simulation stage
pcl_spinrec_add_benchmark(bench_scan_simulator bench_scan_simulator.cpp)
