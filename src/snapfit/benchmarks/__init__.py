"""snapfit.benchmarks."""
