"""Timing helpers shared by the benchmarks: best of several repeats."""

from __future__ import annotations

import os
import sys
import time

# The pure-NumPy references live with the tests; benchmarks use the same.
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))


def best_time(func, *, repeat=5, min_time=0.2):
    """Best wall time of one call of func(), in seconds.

    Each repeat loops until it has run for min_time, so that short calls are
    not dominated by timer resolution.
    """
    func()  # warm-up: plans, caches, JIT
    best = float("inf")
    for _ in range(repeat):
        count = 0
        start = time.perf_counter()
        while True:
            func()
            count += 1
            elapsed = time.perf_counter() - start
            if elapsed >= min_time:
                break
        best = min(best, elapsed / count)
    return best


def row(label, value, unit, width=58):
    print(f"  {label:<{width}} {value:12.4g} {unit}")
