# Benchmarks of the recognition stage
