"""Single-threaded BLAS for the engine's many small dense problems.

The identification chain's Hankel SVDs, eigenvalue problems and least-squares fits are small (tens
to hundreds of rows). OpenBLAS threads give nothing at that size and, when other processes compete
for the cores, make a single SVD up to about 100x slower (measured with benchmarks/bench_sysid.py
on a loaded two-core machine). Its public entry points therefore run under
:func:`single_threaded_blas` (:func:`threadpoolctl.threadpool_limits`, one thread, when
threadpoolctl is installed). A sweep's worker processes limit themselves for good with
:func:`one_blas_thread`.
"""
from __future__ import annotations

import contextlib
import functools

try:  # pragma: no cover - depends on the environment
    from threadpoolctl import ThreadpoolController
except ImportError:  # pragma: no cover
    ThreadpoolController = None

__all__ = ["one_blas_thread", "single_threaded_blas"]

_depth = 0
_controller = None


def _get_controller():
    """One controller per process: finding the loaded BLAS libraries costs about 1 ms, limiting a
    known one far less."""
    global _controller
    if _controller is None and ThreadpoolController is not None:
        _controller = ThreadpoolController()
    return _controller


@contextlib.contextmanager
def _limit():
    global _depth
    controller = _get_controller()
    if controller is None or _depth:
        # nested entry points: the outer one already limits (saves ~1 ms per call)
        _depth += 1
        try:
            yield
        finally:
            _depth -= 1
        return
    _depth += 1
    try:
        with controller.limit(limits=1, user_api="blas"):
            yield
    finally:
        _depth -= 1


def single_threaded_blas(fn):
    """Decorator: run ``fn`` with one BLAS thread (no-op when nested or without threadpoolctl)."""
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        with _limit():
            return fn(*args, **kwargs)
    return wrapper


def one_blas_thread() -> None:
    """Limit this process's BLAS to one thread for good (a sweep worker's initializer): the points'
    matrices are small (tens of states), so BLAS threads only compete with the other workers for the
    cores. On the 2-core machine of the benchmarks the 11-point turbine sweep with two workers took
    5.9-6.9 s wall with the default two BLAS threads per worker, and 4.1-4.4 s with one."""
    controller = _get_controller()
    if controller is not None:
        controller.limit(limits=1, user_api="blas")   # applied at once, never restored
