"""Hostile input through the Python API: the limits are enforced by the engine (InputError naming
the argument and the limit), not only by the command line."""
import numpy as np
import pytest

from engine.core.limits import MAX_DENSE_EIGEN_SIZE, check_memory
from engine.core.propagator import MAX_STEPS, Propagator
from engine.core.validation import InputError
from engine.io.text_file import read_text
from engine.methods.registry import analyze
from engine.models import EdgewiseModel, FlapwiseModel
from sysid_cases import linear_edgewise


@pytest.fixture(scope="module")
def record():
    return linear_edgewise().free_decay(1.0)


@pytest.mark.parametrize("n_harmonics, words", [
    (1000000, ["n_harmonics must be <= 1000"]),
    (400, ["n_harmonics=400", f"limit of {MAX_DENSE_EIGEN_SIZE}", "use at most n_harmonics="]),
    (-1, ["n_harmonics must be an integer >= 0"]),
    (2.5, ["n_harmonics must be an integer"]),
    (True, ["n_harmonics must be an integer"]),
])
def test_hill_harmonics_are_bounded(n_harmonics, words):
    system = FlapwiseModel(rotor_speed=1.4, blade_stiffness_factors=(1.1, 0.95, 0.95)).system()
    with pytest.raises(InputError) as exc:
        analyze(system, "hill", n_harmonics=n_harmonics)
    for w in words:
        assert w in str(exc.value)


def test_the_largest_hill_expansion_offered_fits():
    """The n_harmonics the message offers is accepted (and one more is not)."""
    system = FlapwiseModel(rotor_speed=1.4, blade_stiffness_factors=(1.1, 0.95, 0.95)).system()
    with pytest.raises(InputError) as exc:
        analyze(system, "hill", n_harmonics=400)
    offered = int(str(exc.value).rsplit("n_harmonics=", 1)[1].split()[0])
    assert (2 * offered + 1) * system.n_states <= MAX_DENSE_EIGEN_SIZE < (2 * offered + 3) * system.n_states


@pytest.mark.parametrize("n_steps, words", [(2 ** 30, [f"n_steps must be <= {MAX_STEPS}"]),
                                            (3, ["power of two"]), (64.0, ["power of two"])])
def test_floquet_steps_are_bounded(n_steps, words):
    system = FlapwiseModel(rotor_speed=1.4).system()
    with pytest.raises(InputError) as exc:
        analyze(system, "floquet", n_steps=n_steps)
    for w in words:
        assert w in str(exc.value)


def test_propagator_memory_is_estimated_before_allocating():
    """A large system at the largest step count is refused by its memory estimate."""
    system = FlapwiseModel(rotor_speed=1.4).system()
    Propagator(system, MAX_STEPS)  # 10 states: about 1 GB, accepted
    with pytest.raises(InputError, match=r"would need .* GiB of memory \(limit 2 GiB\)"):
        check_memory("x", 3 * 1024 ** 3)


def test_text_files_are_read_with_a_cap(tmp_path):
    with pytest.raises(InputError, match="'/dev/zero' is not a text file"):
        read_text("/dev/zero", "CSV file")
    p = tmp_path / "big.csv"
    p.write_text("a,b\n" * 1000)
    with pytest.raises(InputError, match=r"larger than the limit of 100 B"):
        read_text(p, "CSV file", limit=100)
    assert read_text(p, "CSV file", limit=4000) == "a,b\n" * 1000
    p.write_bytes("\ufeffé,b\n".encode("utf-8"))
    assert read_text(p, "CSV file") == "é,b\n"       # the byte-order mark is dropped
    p.write_bytes(b"a,b\n\xff\n")
    with pytest.raises(InputError, match="not a text file .invalid UTF-8 at byte 4"):
        read_text(p, "CSV file")
    with pytest.raises(InputError, match="it is a directory"):
        read_text(tmp_path, "CSV file")


def test_stabilisation_ranks_are_bounded_before_any_identification(record):
    from engine.sysid.stabilisation import stabilisation_diagram
    with pytest.raises(InputError, match="at most 200 ranks"):
        stabilisation_diagram(record, range(2, 10 ** 20, 2))
    with pytest.raises(InputError, match="rank 300 too large for the record"):
        stabilisation_diagram(record, [2, 300])


def test_moving_window_sizes_do_not_overflow(record):
    from engine.sysid.moving_window import moving_window_analysis
    with pytest.raises(InputError, match="window_revolutions 1e\\+308 is longer than the record"):
        moving_window_analysis(record, 1e308)
    res = moving_window_analysis(record, 0.9, step_revolutions=1e308)   # one window
    assert len(res.windows) == 1


def test_hankel_memory_is_estimated(record):
    from engine.sysid.pfa import check_rank
    m, step, n_cols = check_rank(record, 8)
    assert m * record.n_signals >= 8 and n_cols >= 8
    from engine.sysid.signals import SignalRecord
    n = 10 ** 6  # a long record (32 MB): H_0 and H_1 of 64 samples per column would need 6 GB
    t = 0.01 * np.arange(n)
    long = SignalRecord(t, t, np.zeros((4, n)), ("a", "b", "c", "d"), 1.0)
    with pytest.raises(InputError, match=r"Hankel matrices \(256 x 999936\) would need 5.72 GiB"):
        check_rank(long, 8)


@pytest.mark.parametrize("kwargs, words", [
    (dict(decay_revolutions=1e5), ["decay_revolutions", "limit of 1000"]),
    (dict(samples_per_revolution=10 ** 5), ["samples_per_revolution", "[4, 4096]"]),
    (dict(samples_per_revolution=4096, decay_revolutions=500), ["samples_per_revolution", "limit of 1048576"]),
    (dict(decay_revolutions=float("nan")), ["decay_revolutions", "finite"]),
])
def test_simulated_records_are_bounded(kwargs, words):
    from engine.sysid.simulate import simulate_edgewise
    with pytest.raises(InputError) as exc:
        simulate_edgewise(EdgewiseModel(), **kwargs)
    for w in words:
        assert w in str(exc.value)


def test_a_diverging_simulation_is_bad_input():
    from engine.sysid.simulate import simulate_edgewise
    with pytest.raises(InputError, match="simulated response diverges"):
        simulate_edgewise(EdgewiseModel(g_t=-1.0, g_b=-1.0), decay_revolutions=1.0)


def test_excitation_frequency_is_resolved():
    from engine.sysid.turbine_excitation import check_excitation_frequency
    nyquist = 64 * 1.2 / (4 * np.pi)
    assert check_excitation_frequency(nyquist, 1.2, 64) == nyquist
    with pytest.raises(InputError, match="above the Nyquist frequency"):
        check_excitation_frequency(1e308, 1.2, 64)


def test_sweep_budget_from_the_first_point():
    """The estimate is the first point's work times the number of points; refused before the
    remaining points are computed."""
    from engine.methods.cost import estimated_seconds
    from engine.sweep.campbell import budgeted_sweep
    from engine.sweep.points import SystemPoint
    computed = []

    def factory(speed):
        computed.append(speed)
        return FlapwiseModel(rotor_speed=speed).system()

    point = SystemPoint(factory, "coleman", {}, 0)
    one = estimated_seconds(point(1.0))
    computed.clear()
    with pytest.raises(InputError, match=r"sweep of 1000 points is estimated at .* more than the limit"):
        budgeted_sweep(point, np.linspace(0.5, 2, 1000), max_seconds=999 * one)
    assert computed == [0.5]
    seen = []
    out = budgeted_sweep(point, [0.5, 1.0, 1.5], progress=lambda d, n: seen.append((d, n)), max_seconds=4 * one)
    assert len(out) == 3 and seen == [(1, 3), (2, 3), (3, 3)]


def test_unknown_method_options_are_named():
    system = FlapwiseModel().system()
    with pytest.raises(InputError, match=r"unknown option 'foo' for method 'floquet'; it takes n_steps, order"):
        analyze(system, "floquet", foo=1)


def test_compact_checks_its_argument():
    result = analyze(FlapwiseModel().system(), "coleman")
    with pytest.raises(InputError, match="max_harmonic must be an integer >= 0, got 'a'"):
        result.compact("a")
