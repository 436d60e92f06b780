"""Shared helpers of the Python benchmarks."""
import time


def best_time(fn, repeat: int):
    """(best wall time, last result) over `repeat` calls of fn()."""
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out
