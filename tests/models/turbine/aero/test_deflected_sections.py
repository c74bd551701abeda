"""Deflected blade sections as ElastoDyn turns them and AeroDyn 15 sees them
(engine.models.turbine.aero.geometry: small_rotation, euler_angles, aerodyn_section_axes)."""
import numpy as np
import scipy.linalg
import pytest

from engine.models.turbine.aero.geometry import (aerodyn_section_axes, chord_axis, euler_angles,
                                                 euler_matrix, rotor_frames, small_rotation)

TILT, PRECONE = np.radians(-5.0), np.radians(-2.5)


def _frames(psi, precone, theta):
    """Row frames (e_c x e_s, e_c, e_s) of a section twisted by theta and (e_x, -t, e_s)."""
    fr = rotor_frames(psi, TILT, precone)
    e_c = chord_axis(fr.tangential, fr.cone_normal, np.full(np.size(psi), theta))
    section = np.stack([np.cross(e_c, fr.span), e_c, fr.span], axis=-2)
    nopitch = np.stack([fr.cone_normal, -fr.tangential, fr.span], axis=-2)
    return fr, section, nopitch


def _turned(frame, w):
    """Rows of ``frame`` turned by the rotation of vector w."""
    return frame @ np.swapaxes(small_rotation(w), -1, -2)


def test_euler_angles_invert_euler_matrix():
    rng = np.random.default_rng(3)
    t = rng.uniform(-1.2, 1.2, (200, 3)) * np.array([1.0, 1.0, 2.5])
    m = euler_matrix(*t.T)
    np.testing.assert_allclose(m @ np.swapaxes(m, 1, 2), np.broadcast_to(np.eye(3), m.shape), atol=1e-14)
    np.testing.assert_allclose(np.stack(euler_angles(m), axis=-1), t, atol=1e-12)
    # R_x(t1) alone as a change of basis: y -> (0, cos, sin) (OpenFAST's EulerConstruct)
    np.testing.assert_allclose(euler_matrix(0.3, 0.0, 0.0)[1], [0.0, np.cos(0.3), np.sin(0.3)])


def test_small_rotation_is_elastodyn_smllrottrans():
    """NWTC library SmllRotTrans: the transformation matrix of small angles (t1, t2, t3),
    written out here from its closed form (rows of the new axes in the old ones)."""
    def smllrottrans(t1, t2, t3):
        s = t1 * t1 + t2 * t2 + t3 * t3
        r = np.sqrt(1.0 + s)
        a11, a22, a33 = t1 * t1, t2 * t2, t3 * t3
        c12, c13, c23 = t1 * t2 * (r - 1), t1 * t3 * (r - 1), t2 * t3 * (r - 1)
        return np.array([[a11 * r + a22 + a33, t3 * s + c12, -t2 * s + c13],
                         [-t3 * s + c12, a11 + a22 * r + a33, t1 * s + c23],
                         [t2 * s + c13, -t1 * s + c23, a11 + a22 + a33 * r]]) / (s * r)
    for w in ([0.08, -0.03, 0.0], [0.0, 0.15, 0.0], [0.02, 0.05, -0.01]):
        np.testing.assert_allclose(small_rotation(np.array(w)).T, smllrottrans(*w), atol=1e-15)
    # a bending rotation (normal to the span) tilts the span axis to the normalised e + w x e
    e, w = np.array([0.0, 0.0, 1.0]), np.array([0.07, -0.02, 0.0])
    lin = e + np.cross(w, e)
    np.testing.assert_allclose(small_rotation(w) @ e, lin / np.linalg.norm(lin), atol=1e-15)


def test_exact_small_rotation_is_the_exponential_map():
    """``angle="exact"``: R = expm([w x]) (scipy.linalg.expm), batched, and the identity at w = 0."""
    rng = np.random.default_rng(3)
    w = rng.normal(size=(2, 5, 3)) * np.array([[[0.3]], [[1e-9]]])
    w[0, 0] = 0.0
    r = small_rotation(w, angle="exact")
    for idx in np.ndindex(w.shape[:2]):
        k = np.cross(w[idx], np.eye(3)).T       # [w x]: columns w x e_i
        np.testing.assert_allclose(r[idx], scipy.linalg.expm(k), atol=2e-16 * 8)
    np.testing.assert_array_equal(r[0, 0], np.eye(3))


@pytest.mark.parametrize("theta_deg", [0.0, 12.0, 25.0])
def test_blade_bent_into_a_cone_is_the_coned_blade(theta_deg):
    """A section of the -2.5 deg coned blade turned downwind by its out-of-plane slope delta is,
    for AeroDyn, the section of a blade coned at -2.5 deg + delta: same span and chord axes."""
    psi = np.radians([0.0, 100.0, 250.0])
    theta, delta = np.radians(theta_deg), np.radians(4.0)
    fr, section, nopitch = _frames(psi, PRECONE, theta)
    # rotation about e_s x e_x = -t turns the span axis towards the cone normal (downwind)
    bent = _turned(section, np.tan(delta) * -fr.tangential)
    span, chord = aerodyn_section_axes(bent, nopitch)
    coned, _, _ = _frames(psi, PRECONE + delta, theta)
    np.testing.assert_allclose(span, coned.span, atol=1e-14)
    np.testing.assert_allclose(chord, chord_axis(coned.tangential, coned.cone_normal, np.full(3, theta)),
                               atol=1e-14)
    t1, t2, t3 = euler_angles(bent @ np.swapaxes(nopitch, -1, -2))
    np.testing.assert_allclose(t1, 0.0, atol=1e-15)
    np.testing.assert_allclose(np.abs(t2), delta, atol=1e-14)       # AeroDyn's "curve"
    np.testing.assert_allclose(-t3, theta, atol=1e-14)             # twist + pitch unchanged
    # the exact section plane is the same here: the bent section is the coned one
    np.testing.assert_allclose(bent[:, 2], coned.span, atol=1e-14)
    np.testing.assert_allclose(bent[:, 1], chord, atol=1e-14)
    # the former linearised turn of each axis (e + w x e, chord re-orthogonalised to the span)
    # missed the coned chord by a b (1/cos(delta) - 1) (a, b: the chord's parts along and across
    # the rotation axis): 0.053 deg at 25 deg twist
    w = np.tan(delta) * -fr.tangential
    span_lin = section[:, 2] + np.cross(w, section[:, 2])
    span_lin /= np.linalg.norm(span_lin, axis=-1, keepdims=True)
    chord_lin = section[:, 1] + np.cross(w, section[:, 1])
    chord_lin -= np.sum(chord_lin * span_lin, axis=-1)[:, None] * span_lin
    chord_lin /= np.linalg.norm(chord_lin, axis=-1, keepdims=True)
    np.testing.assert_allclose(span_lin, coned.span, atol=1e-14)
    miss = np.degrees(np.arccos(np.clip(np.sum(chord_lin * chord, axis=-1), -1.0, 1.0)))
    a_b = np.cos(theta) * np.sin(theta)
    np.testing.assert_allclose(miss, np.degrees(a_b * (1 / np.cos(delta) - 1)), rtol=0.02, atol=2e-6)


def test_in_plane_sweep_is_dropped():
    """A section swept in the rotor plane (turned about the cone normal, the in-plane bending of
    the blade) keeps, for AeroDyn, the axes of the unswept section: AeroDyn removes the live sweep."""
    psi = np.radians([30.0, 150.0])
    theta = np.radians(10.0)
    fr, section, nopitch = _frames(psi, PRECONE, theta)
    swept = _turned(section, np.tan(np.radians(3.0)) * fr.cone_normal)
    span, chord = aerodyn_section_axes(swept, nopitch)
    np.testing.assert_allclose(span, fr.span, atol=1e-14)
    np.testing.assert_allclose(chord, section[:, 1], atol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(swept[:, 2] - fr.span, axis=-1),      # the section
                           2 * np.sin(np.radians(1.5)), rtol=1e-12)               # itself moved


def test_undeflected_section_keeps_its_axes():
    psi = np.radians([0.0, 77.0])
    fr, section, nopitch = _frames(psi, PRECONE, np.radians(17.0))
    span, chord = aerodyn_section_axes(section, nopitch)
    np.testing.assert_allclose(span, section[:, 2], atol=1e-15)
    np.testing.assert_allclose(chord, section[:, 1], atol=1e-15)


def test_curve_and_sweep_together_differ_from_the_exact_section_plane():
    """Both slopes: AeroDyn keeps the curve t2 and the Euler twist but drops the sweep t1, so its
    chord-normal axis differs from the exact one by about t1 t2 (second order)."""
    psi = np.array([0.4])
    fr, section, nopitch = _frames(psi, PRECONE, np.radians(8.0))
    g1, g2 = np.radians(1.5), np.radians(4.5)             # in-plane and out-of-plane slopes
    m = euler_matrix(g1, g2, -np.radians(8.0)) @ nopitch   # the section at those Euler angles
    span, chord = aerodyn_section_axes(m, nopitch)
    np.testing.assert_allclose(span, (euler_matrix(0.0, g2, 0.0) @ nopitch)[:, 2], atol=1e-15)
    normal = np.cross(chord, span)
    gap = np.arccos(np.clip(np.sum(normal * m[:, 0], axis=-1), -1, 1))
    # the frames differ by the sweep rotation: the span axes by about t1 (the x rotation comes
    # first, so exactly t1 only without curve), the chord normals by a part of it
    assert g1 * 0.1 < gap[0] < g1 * 1.01
    np.testing.assert_allclose(np.arccos(np.sum(span * m[:, 2], axis=-1)), g1, rtol=5e-3)
