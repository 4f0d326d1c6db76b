# Benchmarks of the simulation stage
