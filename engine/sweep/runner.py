"""One sweep loop: evaluate a point function at every value, serially or on an executor.

``point(value)`` is any picklable callable (post-processing, e.g. labelling and compaction,
happens inside it, so in the worker); its return value is collected in the order of ``values``.
An executor is anything ``concurrent.futures``-like (``submit(fn, *args) -> future`` with
``future.result(timeout=)`` and ``future.cancel()``): a ``ProcessPoolExecutor`` or a Dask
``distributed.Client``. At most ``max_in_flight`` points are submitted ahead of the one being
collected, so a pool shared by several users never holds more than that many points of one sweep
in its first-in, first-out queue. ``should_stop()`` is polled before every point and while
waiting; when it returns True the queued points are cancelled and :class:`SweepCancelled` raised.
"""
from __future__ import annotations

import concurrent.futures
from typing import Callable, Optional, Sequence

from engine.core.validation import require

__all__ = ["SweepCancelled", "sweep", "POLL_SECONDS"]

#: how often a waiting sweep asks ``should_stop()``, s
POLL_SECONDS = 0.1

_TIMEOUTS = (TimeoutError, concurrent.futures.TimeoutError)


class SweepCancelled(RuntimeError):
    """Raised when ``should_stop()`` asks a running sweep to stop (superseded request)."""


def _wait(future, should_stop):
    if should_stop is None:
        return future.result()
    while True:
        if should_stop():
            raise SweepCancelled("sweep superseded")
        try:
            return future.result(timeout=POLL_SECONDS)
        except _TIMEOUTS:
            continue


def sweep(point: Callable, values: Sequence, executor=None, max_in_flight: Optional[int] = None,
          progress: Optional[Callable] = None, should_stop: Optional[Callable] = None,
          on_point: Optional[Callable] = None, first_in_flight: Optional[int] = None) -> list:
    """``[point(v) for v in values]``, serially (``executor=None``) or on ``executor``.

    Parameters
    ----------
    point : callable
        ``value -> anything``; picklable when an executor runs it.
    values : sequence
        The sweep's values (numbers, or any picklable objects).
    max_in_flight : int, optional
        Largest number of submitted, not yet collected points (default: all at once).
    progress : callable, optional
        ``progress(done, total)`` after each collected point.
    should_stop : callable, optional
        Returning True cancels the sweep (queued points are cancelled, :class:`SweepCancelled`).
    on_point : callable, optional
        ``on_point(index, result)`` as each point's result is collected (in the order of
        ``values``), e.g. to show a partial Campbell diagram while the sweep runs; an exception it
        raises stops the sweep (queued points are cancelled).
    first_in_flight : int, optional
        Largest number of submitted points until the first one is collected (default: as
        ``max_in_flight``): what is spent when ``on_point`` refuses the sweep after its first point.
    """
    values = list(values)
    total = len(values)
    if max_in_flight is not None:
        require(int(max_in_flight) >= 1, f"max_in_flight must be >= 1, got {max_in_flight}")
    bound = total if max_in_flight is None else int(max_in_flight)
    first_bound = bound if first_in_flight is None else max(1, min(bound, int(first_in_flight)))
    results = []
    if executor is None:
        for i, v in enumerate(values):
            if should_stop is not None and should_stop():
                raise SweepCancelled("sweep superseded")
            results.append(point(v))
            if on_point is not None:
                on_point(i, results[-1])
            if progress is not None:
                progress(i + 1, total)
        return results
    pending = {}
    submitted = 0
    try:
        for i in range(total):
            while submitted < total and submitted - i < (bound if i else first_bound):
                pending[submitted] = executor.submit(point, values[submitted])
                submitted += 1
            results.append(_wait(pending[i], should_stop))
            del pending[i]
            if on_point is not None:
                on_point(i, results[-1])
            if progress is not None:
                progress(i + 1, total)
    finally:
        for f in pending.values():
            f.cancel()
    return results
