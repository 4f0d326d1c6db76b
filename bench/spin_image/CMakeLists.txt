# Benchmarks of the spin_image stage
