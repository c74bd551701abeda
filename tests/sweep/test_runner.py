"""The one sweep loop (engine/sweep/runner.py) and its picklable model point (engine/sweep/points.py):
order of results, bounded work in flight, progress, cancellation, post-processing in the worker."""
import pickle
import threading
from concurrent.futures import Future, ProcessPoolExecutor

import numpy as np
import pytest

from engine.core.validation import InputError
from engine.methods.registry import analyze
from engine.models import FlapwiseModel
from engine.sweep.campbell import campbell_sweep, model_campbell
from engine.sweep.points import ModelPoint, SystemPoint
from engine.sweep.runner import SweepCancelled, sweep


def square(x):
    return x * x


class RecordingExecutor:
    """Runs each submitted call when its result is asked for and records how many submitted calls
    were not yet collected at every submission (the work in flight)."""

    def __init__(self):
        self.pending = []
        self.in_flight = []
        self.cancelled = 0
        self.lock = threading.Lock()

    def submit(self, fn, *args):
        f = _LazyFuture(self, fn, args)
        self.pending.append(f)
        self.in_flight.append(sum(1 for g in self.pending if not g.collected and not g.cancelled()))
        return f


class _LazyFuture(Future):
    def __init__(self, owner, fn, args):
        super().__init__()
        self.owner, self.fn, self.args, self.collected = owner, fn, args, False

    def result(self, timeout=None):
        if not self.done():
            self.set_result(self.fn(*self.args))
        self.collected = True
        return super().result()

    def cancel(self):
        self.owner.cancelled += 1
        return super().cancel()


def test_serial_sweep_keeps_order_and_reports_progress():
    done = []
    assert sweep(square, [3, 1, 2], progress=lambda i, n: done.append((i, n))) == [9, 1, 4]
    assert done == [(1, 3), (2, 3), (3, 3)]


@pytest.mark.parametrize("executor", [None, "recording"])
def test_each_point_is_handed_on_as_it_is_collected(executor):
    ex = RecordingExecutor() if executor else None
    arrived = []

    def on_point(i, r):
        arrived.append((i, r, None if ex is None else sum(f.collected for f in ex.pending)))

    assert sweep(square, [3, 1, 2], executor=ex, max_in_flight=2, on_point=on_point) == [9, 1, 4]
    assert [(i, r) for i, r, _ in arrived] == [(0, 9), (1, 1), (2, 4)]
    if ex is not None:  # handed on before the next point is collected
        assert [c for _, _, c in arrived] == [1, 2, 3]


@pytest.mark.parametrize("bound, expected_peak", [(1, 1), (3, 3), (None, 10)])
def test_work_in_flight_is_bounded(bound, expected_peak):
    ex = RecordingExecutor()
    assert sweep(square, range(10), executor=ex, max_in_flight=bound) == [v * v for v in range(10)]
    assert max(ex.in_flight) == expected_peak
    assert len(ex.pending) == 10


def test_cancellation_cancels_queued_points_and_raises():
    ex = RecordingExecutor()
    calls = []

    def stop():
        calls.append(1)
        return len(calls) > 2  # stop while collecting the third point

    with pytest.raises(SweepCancelled):
        sweep(square, range(10), executor=ex, max_in_flight=4, should_stop=stop)
    # points 0 and 1 collected, 2..5 submitted and cancelled, 6..9 never submitted
    assert len(ex.pending) == 6 and ex.cancelled == 4
    with pytest.raises(SweepCancelled):
        sweep(square, range(5), should_stop=lambda: True)


def fails_at_three(x):
    if x == 3:
        raise ValueError("point 3 failed")
    return x


def test_a_failing_point_raises_and_cancels_the_queued_points():
    ex = RecordingExecutor()
    done = []
    with pytest.raises(ValueError, match="point 3 failed"):
        sweep(fails_at_three, range(10), executor=ex, max_in_flight=3, progress=lambda i, n: done.append(i))
    # points 0..2 collected; 3 failed while 4 and 5 were queued behind it: the uncollected 3, 4, 5
    # are cancelled (a no-op for a finished future), 6..9 never submitted
    assert done == [1, 2, 3] and len(ex.pending) == 6 and ex.cancelled == 3
    assert [f.collected for f in ex.pending] == [True] * 3 + [False] * 3
    with pytest.raises(ValueError, match="point 3 failed"):
        sweep(fails_at_three, range(10))


def test_bad_bound_is_rejected():
    with pytest.raises(InputError, match="max_in_flight must be >= 1"):
        sweep(square, [1], executor=RecordingExecutor(), max_in_flight=0)


def test_model_point_is_the_models_analysis_at_the_value_compacted():
    model = FlapwiseModel(blade_stiffness_factors=(1.1, 0.95, 0.95))
    point = ModelPoint(model, "rotor_speed", "floquet", {}, max_harmonic=2)
    point = pickle.loads(pickle.dumps(point))
    res = point(2.0)
    full = analyze(model.system(2.0), "floquet")
    np.testing.assert_allclose(res.frequencies_hz, full.frequencies_hz, rtol=1e-13)
    assert [m.label for m in res.modes] == [m.label for m in full.modes]
    for m, f in zip(res.modes, full.modes):
        keep = np.abs(f.harmonics) <= max(2, abs(f.harmonic_index))
        assert keep.sum() < f.harmonics.size and m.harmonics.tolist() == f.harmonics[keep].tolist()
        np.testing.assert_array_equal(m.physical_spectrum, f.physical_spectrum[keep])
    # the rotor-speed axis sets the rotor speed (rad/s); any declared parameter is an axis too
    assert point.model_at(2.0).rotor_speed == 2.0
    assert ModelPoint(model, "J_b").model_at(4e6).J_b == 4e6
    with pytest.raises(InputError, match="no parameter 'nope'"):
        ModelPoint(model, "nope")(1.0)


def test_campbell_sweeps_agree_with_per_point_analysis_on_processes():
    model = FlapwiseModel(blade_stiffness_factors=(1.1, 0.95, 0.95))
    speeds = np.linspace(0.5, 3.0, 6)
    serial = campbell_sweep(model.system, speeds, "coleman")
    with ProcessPoolExecutor(max_workers=2) as pool:
        done = []
        parallel = model_campbell(model, speeds, "rotor_speed", "coleman", executor=pool, max_in_flight=2,
                                  progress=lambda i, n: done.append(i))
    assert done == [1, 2, 3, 4, 5, 6]
    np.testing.assert_array_equal(parallel.mode_index, serial.mode_index)
    assert parallel.labels == serial.labels and parallel.parameter == "rotor_speed"
    np.testing.assert_allclose(parallel.eigenvalues, serial.eigenvalues, rtol=1e-13)
    for s, v in enumerate(speeds):
        direct = analyze(model.system(v), "coleman")
        np.testing.assert_allclose(serial.eigenvalues[:, s], direct.eigenvalues[serial.mode_index[:, s]], rtol=1e-13)
    assert parallel.results == ()  # model sweeps keep the tracked exponents only (by default)
    # the point function post-processes in the worker: spectra cut to the mean shape (and the
    # harmonic of the principal exponent)
    compact = SystemPoint(model.system, "coleman", {}, 0)(2.5)
    assert all(set(m.harmonics.tolist()) == set(range(-abs(m.harmonic_index), abs(m.harmonic_index) + 1))
               for m in compact.modes)
    assert any(m.harmonic_index != 0 for m in compact.modes)


def test_tracked_campbell_labels_from_rotating_points_first():
    """``label_fallback`` points (a parked rotor: no whirl names) label a track only when no other
    point does; ``model`` names the model."""
    import dataclasses

    from engine.sweep.campbell import tracked_campbell
    results = [analyze(FlapwiseModel().system(om), "coleman") for om in (1.0, 1.2, 1.4)]
    parked = [dataclasses.replace(r, modes=tuple(dataclasses.replace(m, label="parked") for m in r.modes))
              for r in results[:2]]
    mixed = [*parked, results[2]]
    rotating = sorted(m.label for m in results[2].modes)
    # without the fallback the majority label names one track; the others, one label per track
    # (engine.modal.labels.track_labels), keep the label of their rotating point
    plain = tracked_campbell(mixed, "coleman", "rotor_speed", [1.0, 1.2, 1.4]).labels
    assert plain.count("parked") == 1 and len(set(plain)) == 5 and set(plain) - {"parked"} < set(rotating)
    c = tracked_campbell(mixed, "coleman", "rotor_speed", [1.0, 1.2, 1.4], model="openfast",
                         label_fallback=[True, True, False])
    assert sorted(c.labels) == rotating and c.model == "openfast"
    assert tracked_campbell(mixed, "coleman", "rotor_speed", [1.0, 1.2, 1.4]).model == results[0].model
    only_parked = tracked_campbell(parked, "coleman", "rotor_speed", [1.0, 1.2], label_fallback=[True, True])
    assert only_parked.labels == ["parked, 1st of 5", "parked, 2nd of 5", "parked, 3rd of 5", "parked, 4th of 5",
                                  "parked, 5th of 5"] and only_parked.eigenvalues.shape == (5, 2)


def test_first_in_flight_bounds_the_points_submitted_before_the_first_result():
    ex = RecordingExecutor()
    assert sweep(square, range(8), executor=ex, max_in_flight=5, first_in_flight=2) == [x * x for x in range(8)]
    # two submitted before the first result is collected, then up to five
    assert ex.in_flight[:2] == [1, 2] and max(ex.in_flight) == 5 and len(ex.in_flight) == 8


def test_budgeted_sweep_on_an_executor_refuses_after_its_first_point_and_cancels_the_rest():
    """On an executor the first point runs there as well; its estimate refuses the sweep before
    more than FIRST_IN_FLIGHT points were submitted, and those not started are cancelled."""
    from engine.methods.cost import estimated_seconds
    from engine.sweep.campbell import FIRST_IN_FLIGHT, budgeted_sweep
    point = ModelPoint(FlapwiseModel(), "rotor_speed", "coleman", {}, 0)
    one = estimated_seconds(point(1.0))
    ex = RecordingExecutor()
    with pytest.raises(InputError, match=r"sweep of 50 points is estimated at .* more than the limit"):
        budgeted_sweep(point, np.linspace(0.5, 2, 50), executor=ex, max_seconds=49 * one)
    assert len(ex.pending) == FIRST_IN_FLIGHT
    assert sum(f.collected for f in ex.pending) == 1 and ex.cancelled == FIRST_IN_FLIGHT - 1
    seen, got = [], []
    ex = RecordingExecutor()
    out = budgeted_sweep(point, [0.5, 1.0, 1.5], executor=ex, progress=lambda d, n: seen.append((d, n)),
                         on_point=lambda i, r: got.append(i), max_seconds=4 * one)
    assert len(out) == 3 and seen == [(1, 3), (2, 3), (3, 3)] and got == [0, 1, 2]
    assert [r.rotor_speed for r in out] == [0.5, 1.0, 1.5]
