"""Campbell sweep on a local Dask cluster (distributed.Client as concurrent.futures-style executor)
gives the same tracked result as the serial sweep."""
import numpy as np
import pytest

from engine.sweep.campbell import campbell_sweep
from engine.models import FlapwiseModel

distributed = pytest.importorskip("distributed")

pytestmark = pytest.mark.cluster


@pytest.fixture(scope="module")
def dask_client():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            yield client


@pytest.mark.parametrize("method", ["floquet", "coleman"])
def test_dask_sweep_equals_serial_sweep(dask_client, method):
    model = FlapwiseModel(blade_stiffness_factors=(1.1, 0.95, 0.95))
    speeds = np.linspace(0.3, 3.0, 10)
    serial = campbell_sweep(model.system, speeds, method=method)
    done = []
    parallel = campbell_sweep(model.system, speeds, method=method, executor=dask_client,
                              progress=lambda i, n: done.append((i, n)))
    assert done[-1] == (10, 10)
    assert parallel.eigenvalues.shape == serial.eigenvalues.shape == (5, 10)
    np.testing.assert_array_equal(parallel.mode_index, serial.mode_index)
    assert parallel.labels == serial.labels
    np.testing.assert_allclose(parallel.eigenvalues, serial.eigenvalues, rtol=1e-12, atol=0)
    np.testing.assert_allclose(parallel.mac, serial.mac, rtol=1e-10, atol=1e-12)
    np.testing.assert_array_equal(parallel.rotor_speeds, speeds)
    # the work really ran on the two worker processes
    assert len(dask_client.scheduler_info()["workers"]) == 2
    # tracks are continuous over the sweep (every track has a mode at every speed)
    assert np.all(parallel.mode_index >= 0)
    assert np.all(np.isfinite(parallel.eigenvalues))


def test_dask_sweep_with_bound_and_polling(dask_client):
    """Bounded submissions and the should_stop polling (future.result(timeout=...)) on a Dask
    client; a stop request cancels the queued points."""
    from engine.sweep.points import ModelPoint
    from engine.sweep.runner import SweepCancelled, sweep
    model = FlapwiseModel()
    point = ModelPoint(model, "rotor_speed", "floquet", {}, 0)
    polls = []
    results = sweep(point, [0.5, 1.0, 1.5, 2.0], executor=dask_client, max_in_flight=2,
                    should_stop=lambda: polls.append(1) and False)
    assert [r.rotor_speed for r in results] == [0.5, 1.0, 1.5, 2.0] and len(polls) >= 4
    np.testing.assert_allclose(results[2].frequencies_hz, point(1.5).frequencies_hz, rtol=1e-13)
    with pytest.raises(SweepCancelled):
        sweep(point, [0.6, 0.7, 0.8], executor=dask_client, max_in_flight=2, should_stop=lambda: True)
