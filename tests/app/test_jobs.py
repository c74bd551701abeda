"""The server's result caches are bounded by memory, not only by entry count."""
import dataclasses

import numpy as np

from app.jobs import _LRU, approx_nbytes


@dataclasses.dataclass(frozen=True)
class _Result:
    values: np.ndarray
    parts: tuple = ()


def test_approx_nbytes_counts_arrays_inside_results_once():
    a = np.zeros(125_000)  # 1 MB
    r = _Result(a, parts=(a, {"x": np.zeros(12_500)}))
    n = approx_nbytes(r)
    assert 1_100_000 <= n <= 1_110_000  # 1 MB + 0.1 MB + small containers; ``a`` counted once


def test_lru_evicts_by_memory():
    cache = _LRU(size=100, max_bytes=3_500_000)
    for k in range(5):
        cache.put(k, _Result(np.zeros(125_000)))  # about 1 MB each
    assert len(cache) == 3 and cache.get(0) is None and cache.get(1) is None
    assert cache.get(4) is not None and 3_000_000 <= cache.nbytes <= 3_500_000
    cache.get(2)  # recently used: kept over 3
    cache.put(5, _Result(np.zeros(125_000)))
    assert cache.get(2) is not None and cache.get(3) is None


def test_lru_does_not_keep_an_entry_larger_than_its_bound():
    cache = _LRU(size=10, max_bytes=500_000)
    cache.put("small", _Result(np.zeros(10)))
    cache.put("big", _Result(np.zeros(125_000)))
    assert cache.get("big") is None and cache.get("small") is not None
    cache.put("small", _Result(np.zeros(20)))  # replacing an entry counts its memory once
    assert len(cache) == 1 and cache.nbytes < 2_000
    cache.clear()
    assert len(cache) == 0 and cache.nbytes == 0


def test_lru_bounded_by_count():
    cache = _LRU(size=2, max_bytes=10**9)
    for k in range(4):
        cache.put(k, k)
    assert len(cache) == 2 and cache.get(3) == 3 and cache.get(1) is None


def test_the_memory_count_is_mended_by_the_next_entry():
    """A count left off (an update interrupted between its steps) is recounted at the next put."""
    cache = _LRU(size=10, max_bytes=10**9)
    cache.put("a", np.zeros(1000))
    cache.nbytes = 0  # as if the addition of "a" had been cut off
    cache.put("b", np.zeros(1000))
    assert cache.nbytes == approx_nbytes(np.zeros(1000)) * 2
