"""A stability map on a local Dask cluster and on local worker processes gives the serial map's
numbers (the point function travels to the workers; the tracking runs where the map is made)."""
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

from engine.models import FlapwiseModel
from engine.sweep.stability_map import MapAxis, stability_map

distributed = pytest.importorskip("distributed")

pytestmark = pytest.mark.cluster

MODEL = FlapwiseModel(blade_stiffness_factors=(1.0, 0.95, 0.95))
X = MapAxis("rotor_speed", np.linspace(0.5, 2.5, 5), "rad/s")
Y = MapAxis("blade_stiffness_factors_1", np.linspace(0.9, 1.1, 3))


def assert_same(a, b):
    assert a.labels == b.labels
    np.testing.assert_array_equal(a.mode_index, b.mode_index)
    np.testing.assert_array_equal(a.eigenvalues, b.eigenvalues)  # the same arithmetic, bit for bit
    np.testing.assert_array_equal(a.rotor_speeds, b.rotor_speeds)
    np.testing.assert_array_equal(a.least_damped.damping_ratio, b.least_damped.damping_ratio)


@pytest.mark.parametrize("processes", [False, True])
def test_dask_cluster_and_process_pool_equal_the_serial_map(processes):
    serial = stability_map(MODEL, X, Y)
    assert np.all(serial.mode_index >= 0) and serial.eigenvalues.shape == (5, 3, 5)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=processes,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        done = []
        on_dask = stability_map(MODEL, X, Y, executor=client, max_in_flight=4,
                                progress=lambda i, n: done.append((i, n)))
        assert len(client.scheduler_info()["workers"]) == 2
    assert done[-1] == (15, 15)
    assert_same(on_dask, serial)
    with ProcessPoolExecutor(max_workers=2) as pool:
        assert_same(stability_map(MODEL, X, Y, executor=pool), serial)
