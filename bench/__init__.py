"""Benchmarks: training throughput against Stable-Baselines3 and the machine's floors."""
