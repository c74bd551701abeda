"""Mode tracking within classes: the turbine's aerodynamic lag modes (mostly in the first-order
separation states) and the structural modes are assigned separately, so the structural tracks of
a Campbell sweep do not depend on how many heavily damped lag modes come out oscillating (which
changes with round-off: the step count, the integration frame)."""
import dataclasses

import numpy as np
import pytest

from engine.models.turbine.model import TurbineModel
from engine.sweep.campbell import LAG_SHARE, track_modes, tracked_campbell
from engine.sweep.points import ModelPoint


@pytest.fixture(scope="module")
def results():
    point = ModelPoint(TurbineModel(shear_exponent=0.3), "wind_speed", "floquet", {}, 0)
    return [point(v) for v in (4.0, 6.0, 8.0)]


def _structural_tracks(campbell):
    return {lab: campbell.eigenvalues[t] for t, lab in enumerate(campbell.labels) if not lab.startswith("aero lag")}


def test_structural_tracks_do_not_depend_on_the_lag_modes(results):
    lag = [[i for i, m in enumerate(r.modes) if m.first_order_share > LAG_SHARE] for r in results]
    assert all(len(x) >= 5 for x in lag)
    # the same results with most lag modes of the middle point dropped
    fewer = list(results)
    keep = [m for i, m in enumerate(results[1].modes) if i not in lag[1][1:]]
    fewer[1] = dataclasses.replace(results[1], modes=tuple(keep))
    full = _structural_tracks(tracked_campbell(results, "floquet", "wind_speed", [4.0, 6.0, 8.0]))
    cut = _structural_tracks(tracked_campbell(fewer, "floquet", "wind_speed", [4.0, 6.0, 8.0]))
    assert full.keys() == cut.keys() and len(full) >= 14
    for lab in full:
        np.testing.assert_array_equal(full[lab], cut[lab])
    # at 4 m/s (2.4 rpm) the tower and flap modes keep their own tracks: 1st tower FA 0.31 Hz,
    # 1st flap S 0.69 Hz (the lag modes no longer take part in the structural assignment)
    freq = {lab: ev.imag / (2 * np.pi) for lab, ev in full.items()}
    assert freq["1st tower FA"][0] == pytest.approx(0.313, abs=2e-3)
    assert freq["1st flap S"][0] == pytest.approx(0.689, abs=2e-3)


def test_a_lag_mode_never_continues_a_structural_track(results):
    tracks = track_modes(results).tracks
    for tr in tracks:
        kinds = {results[s].modes[k].first_order_share > LAG_SHARE for s, k in enumerate(tr) if k >= 0}
        assert len(kinds) == 1
