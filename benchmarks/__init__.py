"""pyrt's benchmarks: ratios against baselines measured in the same run, medians of several."""
