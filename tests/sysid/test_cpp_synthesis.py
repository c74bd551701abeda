"""Coleman post-processing of blade signals and least-squares signal synthesis."""
import numpy as np
import pytest

from engine.sysid import SignalRecord, coleman_post_process, identify, synthesize
from engine.core.validation import InputError
from sysid_cases import linear_edgewise


def _rotor_record(blades, t, omega, extra=None):
    names = ("b1", "b2", "b3") + (("tower",) if extra is not None else ())
    values = np.vstack([blades] + ([extra[None, :]] if extra is not None else []))
    return SignalRecord(t, omega * t, values, names, omega, ("b1", "b2", "b3"))


def test_pure_rotating_frame_pattern_gives_constant_multiblade_coordinates():
    # u_j = a0 + a1 cos(psi_j) + b1 sin(psi_j) with constant a0, a1, b1 (a pattern fixed in space)
    omega, t = 1.3, np.linspace(0, 10, 301)
    psi = omega * t
    a0, a1, b1 = 0.2, -0.7, 0.4
    blades = np.array([a0 + a1 * np.cos(psi + 2 * np.pi * j / 3) + b1 * np.sin(psi + 2 * np.pi * j / 3)
                       for j in range(3)])
    out = coleman_post_process(_rotor_record(blades, t, omega, extra=np.sin(t)))
    assert out.names == ("a0", "a1", "b1", "tower") and out.blade_names is None
    np.testing.assert_allclose(out.values[:3], np.array([[a0], [a1], [b1]]) * np.ones(t.size), atol=1e-13)
    np.testing.assert_array_equal(out.signal("tower"), np.sin(t))


def test_cpp_formula_for_three_blades():
    rng = np.random.default_rng(0)
    t = np.linspace(0, 3, 50)
    blades = rng.standard_normal((3, 50))
    out = coleman_post_process(_rotor_record(blades, t, 2.0))
    psij = 2.0 * t[None, :] + 2 * np.pi * np.arange(3)[:, None] / 3
    np.testing.assert_allclose(out.signal("a0"), blades.mean(axis=0), atol=1e-13)
    np.testing.assert_allclose(out.signal("a1"), 2 / 3 * np.sum(np.cos(psij) * blades, axis=0), atol=1e-13)
    np.testing.assert_allclose(out.signal("b1"), 2 / 3 * np.sum(np.sin(psij) * blades, axis=0), atol=1e-13)


def test_cpp_needs_blade_signals():
    t = np.linspace(0, 1, 10)
    rec = SignalRecord(t, t, np.sin(t)[None, :], ("tower",), 1.0)
    with pytest.raises(InputError, match="needs blade signals"):
        coleman_post_process(rec)


def test_synthesis_recovers_known_amplitudes_phases_and_reports_fit_error():
    t = 0.02 * np.arange(400)
    lam = np.array([-0.05 + 3.0j, -0.2 + 7.0j, -0.4 + 0.0j])
    h = np.array([2.0 * np.exp(-0.05 * t) * np.cos(3 * t + 0.3) + 0.1 * np.exp(-0.4 * t),
                  0.5 * np.exp(-0.2 * t) * np.cos(7 * t - 1.0)])
    rec = SignalRecord(t, t, h, ("x", "y"), 1.0)
    syn = synthesize(rec, lam)
    np.testing.assert_allclose(syn.amplitudes, [[2.0, 0.0], [0.0, 0.5], [0.1, 0.0]], atol=1e-10)
    assert syn.phases[0, 0] == pytest.approx(0.3) and syn.phases[1, 1] == pytest.approx(-1.0)
    assert syn.fit_error < 1e-12
    # a missing mode leaves a residual of the size of its share of the signal
    partial = synthesize(rec, lam[:1])
    assert 0.05 < partial.fit_error < 0.5
    assert partial.fit_error_per_signal[1] == pytest.approx(1.0, abs=0.05)


def test_edgewise_cpp_amplitudes_separate_symmetric_and_whirling_modes():
    res = identify(linear_edgewise().free_decay(1.0), "pfa-cpp", rank=8)
    tower, bw, sym, fw = res.modes
    # the symmetric edge mode lives in a0 only; the whirling modes in a1, b1 (and a little tower);
    # the tower mode is dominated by the tower
    assert sym.amplitudes["a0"] > 1e6 * max(sym.amplitudes["a1"], sym.amplitudes["b1"], sym.amplitudes["tower"])
    for m in (bw, fw):
        assert m.amplitudes["a0"] < 1e-6 * m.amplitudes["a1"]
        assert m.amplitudes["a1"] == pytest.approx(m.amplitudes["b1"], rel=0.05)   # circular whirl
    assert tower.amplitudes["tower"] > 3 * max(tower.amplitudes["a1"], tower.amplitudes["b1"])
    # reconstruction of the analysed (a0, a1, b1, tower) signals
    np.testing.assert_allclose(res.synthesis.reconstructed, res.analysed.values, atol=1e-9)


def test_periodic_synthesis_with_harmonics_fits_raw_blade_signals():
    sim = linear_edgewise()
    res = identify(sim.free_decay(), "pfa", rank=8)
    assert res.fit_error < 1e-8
    without_harmonics = synthesize(sim.free_decay(), res.eigenvalues, harmonics=0)
    assert without_harmonics.fit_error > 0.1


def test_cpp_for_four_blades_recovers_the_pattern():
    # B = 4: u_j = a0 + a1 cos psi_j + b1 sin psi_j + a2 (-1)^j, j = 1..4 (closed-form inverse)
    omega, t = 0.9, np.linspace(0, 6, 80)
    psi = omega * t
    a0, a1, b1, a2 = 0.1, 0.6, -0.35, 0.25
    blades = np.array([a0 + a1 * np.cos(psi + np.pi * j / 2) + b1 * np.sin(psi + np.pi * j / 2)
                       + a2 * (-1) ** (j + 1) for j in range(4)])
    names = ("b1", "b2", "b3", "b4")
    out = coleman_post_process(SignalRecord(t, psi, blades, names, omega, names))
    assert out.names == ("a0", "a1", "b1", "a2")
    np.testing.assert_allclose(out.values, np.array([[a0], [a1], [b1], [a2]]) * np.ones(t.size), atol=1e-13)
