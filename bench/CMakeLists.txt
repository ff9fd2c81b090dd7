# Benchmarks are added per component.
