"""Timing of the benchmark scripts: the best of several repetitions (the machine may be loaded, so
the shortest wall time is the least disturbed one). Imported by the scripts as ``from timing import
best_of`` (a script's own folder is on its path)."""
from __future__ import annotations

import time
from typing import Any, Callable, Optional


def best_of(fn: Callable[[], Any], repeat: int = 3, before: Optional[Callable[[], Any]] = None):
    """``(seconds, value)``: the shortest wall time of ``repeat`` calls of ``fn`` and the last
    call's return value; ``before()`` runs untimed before each call (e.g. clearing a cache)."""
    best, value = float("inf"), None
    for _ in range(max(1, int(repeat))):
        if before is not None:
            before()
        t0 = time.perf_counter()
        value = fn()
        best = min(best, time.perf_counter() - t0)
    return best, value
