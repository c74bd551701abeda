"""``engine.cli.options.Executor``: the process pool of ``--workers N``."""
import pytest

from engine.cli import options

threadpoolctl = pytest.importorskip("threadpoolctl")


def _blas_threads():
    return sorted({d["num_threads"] for d in threadpoolctl.threadpool_info() if d["user_api"] == "blas"})


def test_pool_workers_run_one_blas_thread():
    """The points' matrices are small: a worker's BLAS threads would only compete with the other
    workers for the cores, so every worker runs one, whatever this process runs."""
    with threadpoolctl.threadpool_limits(limits=2, user_api="blas"):
        if _blas_threads() != [2]:
            pytest.skip("this BLAS runs only one thread here")
        with options.Executor(workers=2) as pool:
            counts = [pool.submit(_blas_threads).result(timeout=60) for _ in range(4)]
    assert counts == [[1]] * 4


def test_no_pool_for_fewer_than_two_workers():
    for workers in (0, 1):
        with options.Executor(workers=workers) as pool:
            assert pool is None
