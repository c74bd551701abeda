"""Independent check of the whirl convention (METHODS.md, whirl amplitudes and whirl direction).

Convention checked: a mode ~ exp(i omega t), omega > 0; in the inertial frame a forward whirl
(FW) rotor-disc pattern rotates with the rotor, a backward whirl (BW) against it. In the rotating
frame the blades then move at omega - Omega (FW) and omega + Omega (BW). On the flapwise model the
BW rotor mode frequency decreases with Omega and the FW one increases.
"""
import numpy as np
import pytest

from engine.methods.registry import analyze
from engine.core.coleman import multiblade_matrix
from engine.modal.whirl import blade_harmonic_whirl, whirl_amplitudes
from engine.models import FlapwiseModel


def methods_md_whirl(a0, a1, b1):
    """The three formulas of METHODS.md written out with real and imaginary parts."""
    bw = 0.5 * np.sqrt((a1.real + b1.imag) ** 2 + (b1.real - a1.imag) ** 2)
    fw = 0.5 * np.sqrt((a1.real - b1.imag) ** 2 + (b1.real + a1.imag) ** 2)
    return abs(a0), bw, fw


def test_whirl_amplitudes_equal_methods_md_formulas():
    rng = np.random.default_rng(3)
    for _ in range(20):
        a0, a1, b1 = rng.standard_normal(3) + 1j * rng.standard_normal(3)
        w = whirl_amplitudes(a0, a1, b1)
        np.testing.assert_allclose([w.symmetric, w.backward, w.forward], methods_md_whirl(a0, a1, b1), rtol=1e-14)


def _blade_signals(a1, b1, omega, om, t):
    """Blade motion of a multi-blade pattern Re(a1 e^{i w t}) cos psi_j + Re(b1 e^{i w t}) sin psi_j."""
    psij = om * t[:, None] + 2 * np.pi * np.arange(3)[None, :] / 3
    return (np.real(a1 * np.exp(1j * omega * t))[:, None] * np.cos(psij)
            + np.real(b1 * np.exp(1j * omega * t))[:, None] * np.sin(psij))


@pytest.mark.parametrize("kind", ["FW", "BW"])
def test_whirl_direction_and_rotating_frame_frequency_from_first_principles(kind):
    """b1 = -i a1 is a disc pattern cos(psi - omega t) rotating forward at omega; b1 = +i a1
    rotates backward. Check the inertial rotation sense, the blade frequency omega -/+ Omega, the
    blade phase order, and the engine's amplitudes and blade-harmonic classification."""
    om, omega = 1.0, 3.0
    a1 = 0.8 * np.exp(0.3j)
    b1 = -1j * a1 if kind == "FW" else 1j * a1
    w = whirl_amplitudes(0.0, a1, b1)
    bw, fw = w.backward, w.forward
    if kind == "FW":
        assert fw == pytest.approx(0.8, rel=1e-14) and bw < 1e-15
    else:
        assert bw == pytest.approx(0.8, rel=1e-14) and fw < 1e-15
    # inertial sense of rotation: the azimuth of maximal deflection of the disc pattern
    # a1(t) cos psi + b1(t) sin psi peaks at psi* = atan2(b1(t), a1(t)); its rate is +/- omega
    t = np.linspace(0, 0.2, 3)
    a1t, b1t = np.real(a1 * np.exp(1j * omega * t)), np.real(b1 * np.exp(1j * omega * t))
    rate = np.diff(np.unwrap(np.arctan2(b1t, a1t))) / np.diff(t)
    np.testing.assert_allclose(rate, omega if kind == "FW" else -omega, rtol=1e-12)
    # rotating-frame blade frequency by FFT over an exact common period (omega, Omega integers)
    n = 512
    t = 2 * np.pi * np.arange(n) / n
    u = _blade_signals(a1, b1, omega, om, t)
    spec = np.abs(np.fft.rfft(u, axis=0))
    peak = np.argmax(spec, axis=0)  # in multiples of 1 rad/s
    expected = omega - om if kind == "FW" else omega + om
    assert list(peak) == [expected] * 3
    # blade complex amplitudes at that frequency and METHODS.md's phase rule
    coeffs = np.fft.fft(u, axis=0)[int(expected)] / n
    ph = np.angle(coeffs / coeffs[0])
    step = 2 * np.pi / 3 * (1 if kind == "BW" else -1)
    np.testing.assert_allclose(np.angle(np.exp(1j * (ph - step * np.arange(3)))), 0, atol=1e-12)
    assert blade_harmonic_whirl(coeffs) == kind


def _own_coleman_modes(om, factors=(1.0, 1.0, 1.0)):
    """Coleman eigenanalysis written independently (METHODS.md second-order form, azimuth 0),
    returns (eigenvalue, (A0, ABW, AFW)) of the flap coordinate for the positive-frequency members."""
    model = FlapwiseModel(blade_stiffness_factors=factors)
    m, c, k = (a[0] for a in model.mck(np.array([0.0]), om))
    bu = np.eye(5); bu[:3, :3] = multiblade_matrix(0.0, 3)
    binv = np.linalg.inv(bu)
    w = np.zeros((5, 5)); w[1, 2], w[2, 1] = om, -om  # B' = B w: d(cos)/dt = -Om sin, d(sin)/dt = Om cos
    mb, cb, kb = binv @ m @ bu, binv @ c @ bu, binv @ k @ bu
    a_b = np.block([[-w, np.eye(5)], [-np.linalg.solve(mb, kb), -np.linalg.solve(mb, cb) - w]])
    lam, vec = np.linalg.eig(a_b)
    out = []
    for i in np.flatnonzero(lam.imag > 0):
        a0, a1, b1 = vec[:3, i]
        out.append((lam[i], methods_md_whirl(a0, a1, b1)))
    return sorted(out, key=lambda x: x[0].imag)


def test_own_generator_matches_multiblade_derivative():
    om = 1.3
    bm = multiblade_matrix(0.7, 3)
    w = np.zeros((3, 3)); w[1, 2], w[2, 1] = om, -om
    np.testing.assert_allclose(om * multiblade_matrix(0.7, 3, derivative=1), bm @ w, atol=1e-14)


@pytest.mark.parametrize("om", [0.5, 1.4, 3.0])
def test_engine_labels_agree_with_independent_whirl_classification(om):
    """The engine's BW/FW/S labels on the isotropic flapwise model agree with a classification
    from an independently computed Coleman eigenvector, and the Floquet periodic shapes put the
    blade motion of the BW mode at omega + Omega (j = +1), FW at omega - Omega (j = -1), S at j = 0,
    with the inertial (tilt, yaw) motion at omega alone."""
    own = _own_coleman_modes(om)
    res = analyze(FlapwiseModel().system(om), "floquet")
    assert len(res.modes) == 5
    for mode, (lam, (s, bw, fw)) in zip(res.modes, own):
        assert mode.eigenvalue == pytest.approx(lam, rel=1e-8)
        if "flap" in mode.label:
            whirl = mode.label.split()[1]
            dominant = ["S", "BW", "FW"][int(np.argmax([s, bw, fw]))]
            assert whirl == dominant
            # blade harmonic content in the rotating frame
            blade = np.abs(mode.physical_spectrum[:, :3]).max(axis=1)
            j_blade = int(mode.harmonics[np.argmax(blade)])
            assert j_blade == {"S": 0, "BW": 1, "FW": -1}[whirl]
            row = mode.physical_spectrum[mode.harmonics == j_blade][0, :3]
            assert blade_harmonic_whirl(row) == whirl
        inertial = np.abs(mode.physical_spectrum[:, 3:5]).max(axis=1)
        if inertial.max() > 1e-8:
            assert int(mode.harmonics[np.argmax(inertial)]) == 0
            assert np.sort(inertial)[-2] < 1e-10 * inertial.max()  # only j = 0 (isotropic)


def test_bw_frequency_decreases_and_fw_increases_with_rotor_speed():
    # up to 2.2 rad/s: above it the FW flap mode couples strongly with yaw near 1.1..1.5 Hz and the
    # dominant-amplitude labels of FW / yaw / tilt swap
    speeds = np.linspace(0.2, 2.2, 11)
    f = {"BW": [], "FW": [], "S": []}
    for om in speeds:
        res = analyze(FlapwiseModel().system(om), "coleman")
        by_label = {m.label: m.frequency_hz for m in res.modes}
        for w in f:
            f[w].append(by_label[f"1st {w} flap"])
        # independent classification: the lowest mode whose flap motion is mainly BW is the one the
        # engine calls "1st BW flap" (tilt and yaw modes above may also carry mostly BW flap motion)
        own = [lam.imag / (2 * np.pi) for lam, (s, bw, fw) in _own_coleman_modes(om) if bw > max(s, fw)]
        assert own[0] == pytest.approx(by_label["1st BW flap"], rel=1e-10)
        own_fw = [lam.imag / (2 * np.pi) for lam, (s, bw, fw) in _own_coleman_modes(om) if fw > max(s, bw)]
        assert own_fw[0] == pytest.approx(by_label["1st FW flap"], rel=1e-10)
    assert np.all(np.diff(f["BW"]) < 0)
    assert np.all(np.diff(f["FW"]) > 0)
    assert np.all(np.diff(f["S"]) > 0)  # centrifugal stiffening
    # the cyclic pair splits by roughly 2 Omega (exactly 2 Omega for a rotor on a rigid support)
    split = 2 * np.pi * (np.array(f["FW"]) - np.array(f["BW"]))
    assert np.all(split > 1.0 * speeds) and np.all(split < 2.0 * speeds + 0.5)
