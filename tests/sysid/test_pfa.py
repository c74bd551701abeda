"""Partial Floquet analysis (engine/sysid/pfa.py, identify.py) against the Coleman reference.

Acceptance: the linear edgewise model's four modes from PFA with Coleman post-processing
at rank 8 from well under one revolution, from periodic PFA (once per revolution) on a longer
record, and the spread of singular values when raw blade signals are treated as time-invariant.
"""
import numpy as np
import pytest

from engine.methods.registry import analyze
from engine.models import FlapwiseModel
from engine.sysid import SignalRecord, identify, partial_floquet_analysis, simulate_flapwise
from engine.sysid.pfa import hankel_matrices
from engine.core.validation import InputError


from sysid_cases import coleman_reference, linear_edgewise


def _assert_matches_reference(res, freq_tol, damp_tol):
    ref = coleman_reference()
    assert len(res.modes) == 4
    np.testing.assert_allclose(res.frequencies_hz, ref.frequencies_hz, rtol=freq_tol)
    np.testing.assert_allclose(res.damping_ratios, ref.damping_ratios, rtol=damp_tol)


def test_reference_has_tower_bw_fw_symmetric_modes():
    labels = [m.label for m in coleman_reference().modes]
    assert labels == ["1st tower", "1st BW edge", "1st S edge", "1st FW edge"]


@pytest.mark.parametrize("revolutions", [0.25, 0.5])
def test_pfa_cpp_rank8_recovers_all_four_modes_from_under_one_revolution(revolutions):
    rec = linear_edgewise().free_decay(revolutions)
    assert rec.n_samples == int(64 * revolutions)
    res = identify(rec, "pfa-cpp", rank=8)
    _assert_matches_reference(res, 0.005, 0.05)        # acceptance: 0.5 % and 5 %
    _assert_matches_reference(res, 1e-5, 1e-3)         # what it actually achieves (noise-free)
    assert res.fit_error < 1e-8


def test_periodic_pfa_once_per_revolution_recovers_the_modes_from_a_longer_record():
    rec = linear_edgewise().free_decay(16.0)
    res = identify(rec, "pfa", rank=8)
    assert res.pfa.sampling == "periodic" and res.pfa.column_interval == pytest.approx(2 * np.pi)
    _assert_matches_reference(res, 0.005, 0.05)
    _assert_matches_reference(res, 1e-7, 1e-6)
    # the harmonic index moves the principal frequency (|f_p| <= Omega/2) onto the Coleman frequency
    assert sorted(m.harmonic_index for m in res.modes) == [1, 3, 4, 5]
    assert res.fit_error < 1e-8


def test_periodic_pfa_needs_several_revolutions():
    with pytest.raises(InputError, match="rank 8 too large.*revolutions"):
        identify(linear_edgewise().free_decay(4.0), "pfa", rank=8)


def test_raw_blade_signals_as_time_invariant_spread_energy_over_more_singular_values():
    rec = linear_edgewise().free_decay(2.0)
    cpp = identify(rec, "pfa-cpp", rank=8, block_rows=16)
    raw = identify(rec, "pfa-lti", rank=8, block_rows=16)
    s_cpp = cpp.singular_values / cpp.singular_values[0]
    s_raw = raw.singular_values / raw.singular_values[0]
    # Coleman post-processed: exactly 8 singular values above round-off; raw: the blade harmonics
    # omega_k +/- Omega need many more
    assert np.sum(s_cpp > 1e-6) == 8
    assert np.sum(s_raw > 1e-6) >= 16
    assert s_cpp[8] < 1e-8 and s_raw[8] > 1e-3
    # and the rank-8 time-invariant estimates of the raw signals are wrong (by > 10 % somewhere)
    ref = coleman_reference()
    assert np.max(np.abs(raw.frequencies_hz / ref.frequencies_hz - 1)) > 0.1
    assert raw.fit_error > 1e-3


def test_time_invariant_pfa_of_synthetic_damped_sinusoids_is_exact():
    t = 0.05 * np.arange(200)
    lam = np.array([-0.1 + 2.0j, -0.3 + 5.0j])
    h = np.array([np.real(1.5 * np.exp(lam[0] * t) + 0.5j * np.exp(lam[1] * t)),
                  np.real(-0.7 * np.exp(lam[0] * t) + 0.2 * np.exp(lam[1] * t))])
    rec = SignalRecord(t, 0.3 * t, h, ("x", "y"), rotor_speed=0.3)
    res = identify(rec, "pfa-lti", rank=4)
    np.testing.assert_allclose(res.eigenvalues, lam, rtol=1e-9)
    np.testing.assert_allclose(res.synthesis.amplitudes, [[1.5, 0.7], [0.5, 0.2]], rtol=1e-8)


def test_hankel_layout():
    v = np.arange(20.0).reshape(2, 10)
    hk = hankel_matrices(v, block_rows=3, column_step=2)
    h0, h1 = hk.h0, hk.h1
    # column l: samples 2l .. 2l+2 of both signals, sample-major
    np.testing.assert_array_equal(h0[:, 0], [0, 10, 1, 11, 2, 12])
    np.testing.assert_array_equal(h1[:, 0], h0[:, 1] if h0.shape[1] > 1 else h1[:, 0])
    np.testing.assert_array_equal(h1[:, -1], [6, 16, 7, 17, 8, 18])
    assert h0.shape == h1.shape == (6, 3)


def test_pfa_cpp_on_flapwise_model_matches_coleman():
    sim = simulate_flapwise(FlapwiseModel(), rotor_speed=1.4, decay_revolutions=2.0)
    res = identify(sim.free_decay(1.0), "pfa-cpp", rank=10)
    ref = analyze(FlapwiseModel().system(1.4), method="coleman")
    np.testing.assert_allclose(res.frequencies_hz, ref.frequencies_hz, rtol=1e-4)
    np.testing.assert_allclose(res.damping_ratios, ref.damping_ratios, rtol=1e-3)


def test_bad_rank_and_sampling_are_input_errors():
    rec = linear_edgewise().free_decay(0.5)
    with pytest.raises(InputError, match="rank must be an integer >= 1"):
        partial_floquet_analysis(rec, 0)
    with pytest.raises(InputError, match="unknown sampling"):
        partial_floquet_analysis(rec, 8, sampling="daily")
    with pytest.raises(InputError, match="unknown method"):
        identify(rec, "era", 8)
    t = 0.1 * np.arange(100)
    one_mode = SignalRecord(t, t, np.cos(2 * t)[None, :], ("x",), rotor_speed=1.0)
    with pytest.raises(InputError, match="rank 4 exceeds the numerical rank"):
        identify(one_mode, "pfa-lti", rank=4)


def test_periodic_pfa_tolerates_small_noise_but_cpp_is_far_more_robust():
    # once-per-revolution sampling folds the three edge modes onto principal frequencies 0.092,
    # 0.107, 0.117 rad/s and a 16-revolution record gives only 14 Hankel columns: 0.1 % noise is
    # fine, 1 % loses a mode; Coleman post-processing at 1 % noise stays within the tolerances
    ref = coleman_reference()
    small = identify(linear_edgewise().with_noise(0.001, seed=3).free_decay(16.0), "pfa", rank=8)
    np.testing.assert_allclose(small.frequencies_hz, ref.frequencies_hz, rtol=0.005)
    np.testing.assert_allclose(small.damping_ratios, ref.damping_ratios, rtol=0.05)
    noisy = linear_edgewise().with_noise(0.01, seed=3).free_decay(16.0)
    cpp = identify(noisy, "pfa-cpp", rank=8)
    np.testing.assert_allclose(cpp.frequencies_hz, ref.frequencies_hz, rtol=0.005)
    np.testing.assert_allclose(cpp.damping_ratios, ref.damping_ratios, rtol=0.05)
    periodic = identify(noisy, "pfa", rank=8)
    assert np.max(np.abs(periodic.frequencies_hz / ref.frequencies_hz - 1)) > 0.05


@pytest.mark.parametrize("method, revolutions", [("pfa-cpp", 1.0), ("pfa", 16.0)])
def test_identified_whirl_amplitudes_and_labels_match_the_coleman_mode_shapes(method, revolutions):
    # independent check of the mode shapes: the mean multi-blade components of each synthesised
    # mode give the same S/BW/FW/tower amplitudes as the Coleman eigenvectors
    res = identify(linear_edgewise().free_decay(revolutions), method, rank=8)
    ref = coleman_reference()
    assert [m.label for m in res.modes] == [m.label for m in ref.modes]
    for mode, r in zip(res.modes, ref.modes):
        assert set(mode.whirl_amplitudes) == set(r.amplitudes)
        for key, value in r.amplitudes.items():
            assert mode.whirl_amplitudes[key] == pytest.approx(value, abs=1e-4)
