"""Stabilisation data and graceful degradation with measurement noise."""
from functools import lru_cache

import numpy as np
import pytest

from engine.sysid import identify, stabilisation_diagram
from engine.core.validation import InputError
from sysid_cases import coleman_reference, linear_edgewise


@lru_cache(maxsize=None)
def noisy(noise):
    return linear_edgewise().with_noise(noise, seed=3)


def reference():
    return coleman_reference()


def _physical(points, ref_f, tol=0.01):
    """Points within tol (relative) of a reference frequency: index of the mode, else -1."""
    out = []
    for p in points:
        rel = np.abs(ref_f - p.frequency_hz) / ref_f
        out.append(int(np.argmin(rel)) if rel.min() < tol else -1)
    return out


def test_noise_free_physical_modes_are_stable_across_ranks():
    st = stabilisation_diagram(noisy(0.0).free_decay(2.0), ranks=range(2, 17, 2))
    ref = reference()
    np.testing.assert_array_equal(st.ranks, [2, 4, 6, 8, 10, 12, 14, 16])
    for r in (10, 12, 14, 16):
        pts = st.at_rank(r)
        idx = _physical(pts, ref.frequencies_hz)
        found = {i: p for i, p in zip(idx, pts) if i >= 0}
        assert sorted(found) == [0, 1, 2, 3]
        assert all(p.stable for p in found.values())
        for i, p in found.items():
            assert p.frequency_hz == pytest.approx(ref.frequencies_hz[i], rel=1e-6)
            assert p.damping_ratio == pytest.approx(ref.damping_ratios[i], rel=1e-4)
    # one H_0 for every rank: the same singular values, 8 above round-off
    assert np.sum(st.singular_values / st.singular_values[0] > 1e-6) == 8
    cols = st.arrays()
    assert set(cols) == {"rank", "frequency_hz", "damping_ratio", "sigma", "amplitude", "stable"}
    assert cols["rank"].size == len(st.points)


def _errors(noise, revolutions):
    res = identify(noisy(noise).free_decay(revolutions), "pfa-cpp", rank=8)
    ref = reference()
    return (np.max(np.abs(res.frequencies_hz / ref.frequencies_hz - 1)),
            np.max(np.abs(res.damping_ratios / ref.damping_ratios - 1)))


def test_estimates_degrade_gracefully_with_noise():
    errors = {n: _errors(n, 4.0) for n in (0.0, 0.01, 0.05)}
    f0, z0 = errors[0.0]
    f1, z1 = errors[0.01]
    f5, z5 = errors[0.05]
    assert f0 < 1e-8 and z0 < 1e-6
    # 1 % noise: still within the acceptance tolerances; errors grow with the noise level but stay
    # bounded (no mode lost, no jump)
    assert f1 < 0.005 and z1 < 0.05
    assert f1 < f5 < 0.005 and z1 < z5 < 0.3
    # a longer record averages the noise: 1 revolution is worse than 4
    f1_short, z1_short = _errors(0.01, 1.0)
    assert f1_short > f1 and z1_short > z1


def test_noise_shows_in_the_stabilisation_data():
    ranks = range(8, 21, 2)
    clean = stabilisation_diagram(noisy(0.0).free_decay(4.0), ranks)
    dirty = stabilisation_diagram(noisy(0.05).free_decay(4.0), ranks)
    ref = reference()
    # noise lifts the singular-value floor from round-off to the noise level
    sv_c = clean.singular_values / clean.singular_values[0]
    sv_d = dirty.singular_values / dirty.singular_values[0]
    assert sv_c[8] < 1e-8 and sv_d[8] > 1e-3
    # physical modes stay stable at every rank; their spread over rank grows with noise
    def spread(st, mode):
        z = [p.damping_ratio for p in st.points if _physical([p], ref.frequencies_hz)[0] == mode]
        return np.ptp(z), len(z)
    for mode in range(4):
        s_c, n_c = spread(clean, mode)
        s_d, n_d = spread(dirty, mode)
        assert n_c >= len(ranks) and n_d >= len(ranks)
        assert s_d > s_c
    # extra (noise-fitting) modes appear at high rank and are mostly flagged unstable
    extra = [p for p in dirty.points if p.rank > 8 and _physical([p], ref.frequencies_hz)[0] < 0]
    assert extra and np.mean([p.stable for p in extra]) < 0.5


def test_bad_ranks_are_input_errors():
    with pytest.raises(InputError, match="ranks must be integers >= 1"):
        stabilisation_diagram(noisy(0.0).free_decay(1.0), ranks=[0, 2])
    with pytest.raises(InputError, match="unknown method"):
        stabilisation_diagram(noisy(0.0).free_decay(1.0), method="foo")


def test_noise_fitting_poles_are_not_marked_stable():
    """Noise-free linear record: at ranks above 8 the extra poles fit round-off (1.2..3.8 Hz) and
    repeat from rank to rank; the amplitude criterion keeps them out of the stable set."""
    from engine.sysid import simulate_edgewise
    from engine.sysid.stabilisation import stabilisation_diagram
    rec = simulate_edgewise().free_decay()
    loose = stabilisation_diagram(rec, ranks=range(2, 21, 2), amplitude_tolerance=0.0)
    strict = stabilisation_diagram(rec, ranks=range(2, 21, 2))
    assert sum(p.stable and p.frequency_hz > 1.0 for p in loose.points) > 0
    assert sum(p.stable and p.frequency_hz > 1.0 for p in strict.points) == 0
    # the four physical modes (0.19..0.78 Hz) stay stable
    stable_f = {round(p.frequency_hz, 2) for p in strict.points if p.stable}
    assert {0.19, 0.46, 0.62, 0.78} <= stable_f
