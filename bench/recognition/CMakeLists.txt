# Benchmarks of the recognition stage
pcl_spinrec_add_benchmark(bench_recognition bench_recognition.cpp)
