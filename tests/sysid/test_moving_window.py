"""Moving-window analysis and mode association (engine/sysid/moving_window.py).

Acceptance: with the edgewise model's cubic damping or stiffness the window estimates
change with amplitude in the physically right direction and converge to the linear (Coleman)
values as the free decay dies out; a linear record gives constant estimates.
"""
from functools import lru_cache

import numpy as np
import pytest

from engine.sysid import moving_window_analysis
from engine.sysid.moving_window import associate_modes
from engine.core.validation import InputError
from sysid_cases import coleman_reference, linear_edgewise, nonlinear_edgewise_decay

BW = 1  # index of the BW edge mode (frequency order: tower, BW, S, FW)


def decay(**params):
    if not params:
        return linear_edgewise().free_decay(12.0)
    return nonlinear_edgewise_decay(**params)


@lru_cache(maxsize=None)
def windows(**params):
    return moving_window_analysis(decay(**params), 1.0, step_revolutions=0.5)


def reference():
    return coleman_reference()


def test_linear_record_gives_constant_estimates_at_the_coleman_values():
    mw = windows()
    assert len(mw.windows) == 23 and mw.start_revolutions[1] == pytest.approx(0.5)
    ref = reference()
    for track, f, z in zip(mw.tracks, ref.frequencies_hz, ref.damping_ratios):
        assert track.found.all()
        np.testing.assert_allclose(track.frequency_hz, f, rtol=1e-5)
        np.testing.assert_allclose(track.damping_ratio, z, rtol=1e-3)
        # the amplitude decays as exp(sigma t) along the windows
        slope = np.polyfit(mw.start_times, np.log(track.amplitude), 1)[0]
        assert slope == pytest.approx(track.sigma.mean(), rel=1e-3)


def _first_last(values):
    return values[0], values[-1]


@pytest.mark.parametrize("params, sign", [({"g_t": 0.01, "g_b": 0.04}, +1), ({"g_t": -0.002, "g_b": -0.01}, -1)])
def test_cubic_damping_changes_damping_with_amplitude_and_converges_to_linear(params, sign):
    mw = windows(**params)
    z_lin = reference().damping_ratios[BW]
    tr = mw.tracks[BW]
    assert tr.found.all()
    first, last = _first_last(tr.damping_ratio)
    # at large amplitude the cubic term adds (g > 0) or removes (g < 0) damping: > 10 % (g > 0)
    # or > 3 % (g < 0, smaller coefficient) away from the linear value
    assert sign * (first - z_lin) / z_lin > (0.10 if sign > 0 else 0.03)
    assert abs(last - z_lin) / z_lin < 0.005               # converged as the amplitude decayed
    # damping versus amplitude: monotonic relation (amplitude decays along the windows)
    assert tr.amplitude[0] > 20 * tr.amplitude[-1]
    assert sign * np.corrcoef(tr.amplitude, tr.damping_ratio)[0, 1] > 0.9
    # frequency barely changes with cubic damping
    np.testing.assert_allclose(tr.frequency_hz, reference().frequencies_hz[BW], rtol=2e-3)


@pytest.mark.parametrize("params, sign", [({"d_t": -0.01, "d_b": -0.03}, -1), ({"d_t": 0.01, "d_b": 0.04}, +1)])
def test_cubic_stiffness_changes_frequency_with_amplitude_and_converges_to_linear(params, sign):
    mw = windows(**params)
    f_lin = reference().frequencies_hz[BW]
    tr = mw.tracks[BW]
    assert tr.found.all()
    first, last = _first_last(tr.frequency_hz)
    assert sign * (first - f_lin) / f_lin > 0.003            # softening lowers, stiffening raises f
    assert abs(last - f_lin) / f_lin < 1e-4
    assert sign * np.corrcoef(tr.amplitude, tr.frequency_hz)[0, 1] > 0.9


def test_association_follows_modes_not_frequency_order():
    track_f = np.array([1.0, 2.0, 3.0]); track_z = np.array([0.01, 0.02, 0.03])
    # window lists the modes in another order, with one spurious mode and mode 3 missing
    f = np.array([2.05, 0.99, 9.0]); z = np.array([0.021, 0.011, 0.5])
    np.testing.assert_array_equal(associate_modes(track_f, track_z, f, z, 0.05), [1, 0, -1])
    # a pole at the right frequency but with a damping jump (noise fit) is refused with a gate
    z_jump = np.array([0.021, 0.3, 0.5])
    np.testing.assert_array_equal(associate_modes(track_f, track_z, f, z_jump, 0.05), [1, 0, -1])
    np.testing.assert_array_equal(associate_modes(track_f, track_z, f, z_jump, 0.05, 0.02), [-1, 0, -1])


def test_window_longer_than_record_is_an_input_error():
    with pytest.raises(InputError, match="window_revolutions 20 is longer than the record"):
        moving_window_analysis(decay(), 20.0)
    with pytest.raises(InputError, match="step_revolutions"):
        moving_window_analysis(decay(), 1.0, step_revolutions=-1.0)
