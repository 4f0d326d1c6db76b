# Benchmarks of the fast_marching stage
