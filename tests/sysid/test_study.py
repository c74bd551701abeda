"""The bundled identification chain (engine/sysid/study.py) and signal reconstruction."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from engine.sysid import edgewise_study, identify
from engine.core.validation import InputError
from sysid_cases import coleman_reference, linear_edgewise

ROOT = Path(__file__).resolve().parents[2]


def test_reconstruction_returns_blade_signals_for_cpp_and_periodic_methods():
    rec = linear_edgewise().free_decay(1.0)
    for method, revs in (("pfa-cpp", 1.0), ("pfa", 16.0)):
        r = linear_edgewise().free_decay(revs)
        res = identify(r, method, 8)
        back = res.reconstruction()
        assert back.names == r.names == ("theta_1", "theta_2", "theta_3", "tower")
        np.testing.assert_allclose(back.values, r.values, atol=1e-8 * np.abs(r.values).max())
    assert rec.n_samples == 64


def test_study_bundles_simulation_identification_stabilisation_window_and_reference():
    st = edgewise_study(record_revolutions=1.0, window_revolutions=2.0, step_revolutions=2.0,
                        stabilisation_ranks=(4, 8, 12), simulation=linear_edgewise())
    ref = coleman_reference()
    np.testing.assert_allclose(st.identification.frequencies_hz, ref.frequencies_hz, rtol=1e-6)
    np.testing.assert_allclose(st.reference.frequencies_hz, ref.frequencies_hz)
    assert list(st.stabilisation.ranks) == [4, 8, 12]
    assert len(st.moving_window.windows) == 8 and len(st.moving_window.tracks) == 4
    assert st.settings["rank"] == 8
    # changing only the noise reuses the simulation
    noisy = edgewise_study(noise=0.02, record_revolutions=1.0, window_revolutions=None,
                           stabilisation_ranks=(8,), simulation=st.simulation)
    assert noisy.simulation.noise_free is st.simulation.record
    assert noisy.moving_window is None
    assert 0 < noisy.identification.fit_error < 0.1
    np.testing.assert_allclose(noisy.identification.frequencies_hz, ref.frequencies_hz, rtol=5e-3)


def test_engine_sysid_imports_no_gui_library():
    code = ("import sys, engine.sysid, engine.cli.identify; "
            "print(any(m in sys.modules for m in ('panel', 'holoviews', 'bokeh')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert out.returncode == 0 and out.stdout.strip() == "False"


def test_study_rejects_a_simulation_of_another_case():
    with pytest.raises(InputError, match="simulation was run with g_b=0"):
        edgewise_study(g_b=0.04, simulation=linear_edgewise(), window_revolutions=None, stabilisation_ranks=(8,))


@pytest.mark.parametrize("kw, match", [({"rotor_speed": -1.0}, "rotor_speed"), ({"method": "x"}, "unknown method")])
def test_study_input_errors(kw, match):
    with pytest.raises(InputError, match=match):
        edgewise_study(simulation=linear_edgewise(), window_revolutions=None, stabilisation_ranks=(8,), **kw)
