"""Assumed-modes structural model of the NREL 5-MW turbine: derivation checks and invariants."""
import math

import numpy as np
import pytest
import scipy.linalg
import sympy as sp

from engine.methods.registry import analyze
from engine.core.coleman import isotropy_check
from engine.models.turbine.definition import load_turbine
from engine.models.turbine.structure import GRAVITY, StructuralParameters, TurbineStructure, structural_basis
from engine.core.validation import InputError

RATED = 12.1 * math.pi / 30


@pytest.fixture(scope="module")
def turbine():
    return load_turbine()


def _undamped(turbine, **kw):
    return TurbineStructure(turbine, StructuralParameters(structural_damping=False, **kw))


def _block_frequencies(m, k, idx):
    ii = np.ix_(idx, idx)
    return np.sqrt(np.abs(scipy.linalg.eigh(k[ii], m[ii], eigvals_only=True))) / (2 * np.pi)


def test_standstill_blocks_match_separate_beam_models(turbine):
    """With the other coordinates held (coupling removed), each blade reproduces its finite-element
    modes and the tower its FE modes with the rigid rotor-nacelle assembly on top."""
    s = _undamped(turbine, rotor_speed=0.0)
    b = structural_basis(turbine)
    m, c, k = (x[0] for x in s.mck([0.4]))
    for j in range(3):
        np.testing.assert_allclose(_block_frequencies(m, k, [3 * j, 3 * j + 1, 3 * j + 2]),
                                   b.blade_frequencies_hz, rtol=1e-7)
    np.testing.assert_allclose(_block_frequencies(m, k, s.i_fa), b.tower_modes["fa"].frequencies_hz, rtol=1e-7)
    np.testing.assert_allclose(_block_frequencies(m, k, s.i_ss), b.tower_modes["ss"].frequencies_hz, rtol=1e-7)
    # published (Jonkman et al. 2009, FAST): tower 1st FA 0.324, SS 0.312 Hz
    assert b.tower_modes["fa"].frequencies_hz[0] == pytest.approx(0.324, rel=0.03)
    assert b.tower_modes["ss"].frequencies_hz[0] == pytest.approx(0.312, rel=0.03)
    assert np.abs(c).max() == 0.0


def test_rotating_blade_block_equals_projected_rotating_beam(turbine):
    """The blade block of the Lagrange derivation (hub held) is the modal projection of the
    finite-element rotating beam (centrifugal stiffening, in-plane softening, Coriolis)."""
    pitch = math.radians(8)
    s = _undamped(turbine, rotor_speed=RATED, pitch=pitch)
    b = structural_basis(turbine)
    mb, gb, kb = b.blade_beam.rotating_matrices(RATED, pitch)
    phi = b.blade_shapes
    m, c, k = (x[0] for x in s.mck([1.3]))
    for j in range(3):
        sl = slice(3 * j, 3 * j + 3)
        np.testing.assert_allclose(m[sl, sl], phi.T @ mb @ phi, rtol=1e-12, atol=1e-9 * np.abs(m[sl, sl]).max())
        np.testing.assert_allclose(c[sl, sl], phi.T @ gb @ phi, atol=1e-9 * np.abs(c[sl, sl]).max())
        np.testing.assert_allclose(k[sl, sl], phi.T @ kb @ phi, rtol=1e-10, atol=1e-9 * np.abs(k[sl, sl]).max())
    # three assumed modes reproduce the full rotating beam (Rayleigh-Ritz: from above, close)
    full = b.blade_beam.modes(RATED, pitch, 3).frequencies_hz
    w, _ = np.linalg.eig(np.block([[np.zeros((3, 3)), np.eye(3)],
                                   [-np.linalg.solve(m[:3, :3], k[:3, :3]), -np.linalg.solve(m[:3, :3], c[:3, :3])]]))
    ritz = np.sort(w.imag[w.imag > 0]) / (2 * np.pi)
    assert np.all(ritz >= full * (1 - 1e-9))
    np.testing.assert_allclose(ritz, full, rtol=0.01)


@pytest.mark.parametrize("gravity", [False])
def test_isotropic_coleman_system_time_invariant_and_undamped_imaginary(turbine, gravity):
    s = _undamped(turbine, rotor_speed=RATED, pitch=math.radians(5), gravity=gravity)
    check = isotropy_check(s.system())
    assert check.variation < 1e-12
    ev = np.linalg.eigvals(check.mean)
    assert np.abs(ev.real).max() < 1e-9 * np.abs(ev).max()
    # the same at a few azimuths directly
    from engine.core.coleman import coleman_state_matrix
    a = coleman_state_matrix(s.system(), np.array([0.1, 1.7, 2.9, 4.4]))
    assert np.abs(a - a[0]).max() < 1e-11 * np.abs(a[0]).max()


def test_gravity_icing_and_stiffness_factors_make_the_rotor_anisotropic(turbine):
    for kw in ({"gravity": True}, {"ice_mass": 400.0}, {"blade_stiffness_factors": (1.05, 1, 1)},
               {"pitch_offsets": (math.radians(1), 0, 0)}):
        s = _undamped(turbine, rotor_speed=RATED, **kw)
        assert isotropy_check(s.system()).variation > 1e-6, kw


def test_fourier_representation_is_exact(turbine):
    s = TurbineStructure(turbine, StructuralParameters(rotor_speed=RATED, gravity=True, ice_mass=300.0,
                                                       pitch_offsets=(0.01, -0.02, 0.0)))
    psi = np.array([0.123, 2.5, 5.9])
    direct = s.direct_matrices(psi)
    interp = s.mck(psi) + (s.steady_load(psi),)
    for d, i in zip(direct, interp):
        np.testing.assert_allclose(i, d, atol=1e-12 * np.abs(d).max())


def test_centrifugal_and_gravity_loads(turbine):
    """Precone -2.5 deg (upwind): the centrifugal load bends the blades downwind; gravity on blade 1
    pointing down (psi = 0) loads it neither in flap nor edge beyond the tilt/cone components."""
    s = _undamped(turbine, rotor_speed=RATED)
    f = s.steady_load([0.0])[0]
    assert f[0] > 0 and f[3] > 0 and f[6] > 0
    np.testing.assert_allclose(f[[0, 3, 6]], f[0], rtol=1e-12)
    sg = _undamped(turbine, rotor_speed=0.0, gravity=True)
    f90 = sg.steady_load([math.pi / 2])[0]            # blade 1 horizontal: gravity bends it edgewise
    assert abs(f90[1]) > 5 * abs(f90[0])


def test_methods_agree_on_structure_only_model(turbine):
    structure = TurbineStructure(turbine, StructuralParameters(rotor_speed=RATED, pitch=math.radians(3)))
    system, names = structure.system(), structure.labelling()
    ref = analyze(system, method="coleman", labelling=names)
    assert ref.isotropic
    fl = analyze(system, method="floquet", labelling=names)
    hill = analyze(system, method="hill", labelling=names)
    for other in (fl, hill):
        assert len(other.modes) == len(ref.modes)
        np.testing.assert_allclose(other.eigenvalues.imag, ref.eigenvalues.imag, rtol=1e-7)
        np.testing.assert_allclose(other.eigenvalues.real, ref.eigenvalues.real, atol=1e-7)
        assert [m.label for m in other.modes] == [m.label for m in ref.modes]
    imp = analyze(system, method="implicit-floquet", labelling=names)
    for mode in imp.modes:
        assert np.min(np.abs(ref.eigenvalues - mode.eigenvalue)) < 1e-6
    labels = [m.label for m in ref.modes]
    for expected in ("1st tower FA", "1st tower SS", "1st flap BW", "1st flap S", "1st flap FW",
                     "1st edge BW", "1st edge FW", "2nd flap S"):
        assert expected in labels
    # BW/FW whirl split of the 1st flap: omega_BW ~ omega_b - Omega, omega_FW ~ omega_b + Omega
    f = {m.label: m.frequency_hz for m in ref.modes}
    assert f["1st flap FW"] - f["1st flap BW"] == pytest.approx(2 * RATED / (2 * np.pi), rel=0.05)


def test_free_generator_adds_rigid_rotation(turbine):
    s = _undamped(turbine, rotor_speed=RATED, generator="free")
    ev = np.linalg.eigvals(isotropy_check(s.system()).mean)
    assert np.sum(np.abs(ev) < 1e-6) == 2                 # double zero: generator azimuth
    assert [c.name for c in s.coordinates][-2:] == ["drivetrain", "generator"]


@pytest.mark.parametrize("kw, match", [
    ({"pitch": math.radians(95)}, r"pitch must be in \[-10, 90\] deg"),
    ({"rotor_speed": -1.0}, r"rotor_speed must be >= 0"),
    ({"ice_mass": -5.0}, r"ice_mass must be >= 0"),
    ({"blade_stiffness_factors": (1, 0, 1)}, r"blade_stiffness_factors\[2\] must be > 0"),
    ({"generator": "magic"}, r"unknown generator"),
])
def test_bad_parameters(kw, match):
    with pytest.raises(InputError, match=match):
        StructuralParameters(**kw)


# --------------------------------------------------------------------------------------------------
def _sympy_point_matrices(s, idx, psi, used):
    """Linearised Lagrange equations of one point mass, derived with sympy from T - V with the
    exact rotation chain (docs/turbine_derivation.md), for the coordinates ``used``."""
    om = s.params.rotor_speed
    g = GRAVITY if s.params.gravity else 0.0
    lmap = s.pt_l[idx][:, used]
    sb = s.pt_sb[idx][np.ix_(used, used)]
    st = s.s_top[np.ix_(used, used)]
    nq = len(used)
    q = sp.symbols(f"q0:{nq}")
    qd = sp.symbols(f"qd0:{nq}")
    t, eps = sp.symbols("t epsilon")
    qv = sp.Matrix(q) * eps
    w = sp.Matrix(lmap) * qv
    s_t = (qv.T * sp.Matrix(st) * qv)[0] / 2
    s_b = (qv.T * sp.Matrix(sb) * qv)[0] / 2
    x_th = sp.Matrix([[0, 0, w[3]], [0, 0, -w[2]], [-w[3], w[2], 0]])
    e_top = sp.eye(3) + x_th + x_th * x_th / 2

    def rx(a):
        return sp.Matrix([[1, 0, 0], [0, sp.cos(a), -sp.sin(a)], [0, sp.sin(a), sp.cos(a)]])

    def ry(a):
        return sp.Matrix([[sp.cos(a), 0, sp.sin(a)], [0, 1, 0], [-sp.sin(a), 0, sp.cos(a)]])

    v = sp.Matrix([w[6], w[7], s.pt_v0[idx][2] - s_b])
    rot = 1 if s.pt_rotating[idx] else 0
    inner = sp.Matrix(s.pt_a[idx]) + rot * ry(-s.turbine.shaft_tilt) * rx(om * t + s.pt_offset[idx] + w[5]) \
        * sp.Matrix(s.pt_rcp[idx]) * v
    p = sp.Matrix([w[0], w[1], 50 - s_t]) + e_top * inner
    pdot = p.diff(t) + p.jacobian(sp.Matrix(q)) * sp.Matrix(qd)
    lag = s.pt_mass[idx] * ((pdot.T * pdot)[0] / 2 - g * p[2])
    l1 = sp.diff(lag, eps).subs(eps, 0)
    l2 = sp.diff(lag, eps, 2).subs(eps, 0) / 2
    xs = list(q) + list(qd)
    h = sp.hessian(l2, xs)
    g0 = sp.Matrix([sp.diff(l1, v_) for v_ in xs])
    hq, hqd, b = h[:nq, :nq], h[nq:, nq:], h[nq:, :nq]
    a, bq = g0[nq:, :], g0[:nq, :]
    t0 = psi / om

    def ev(e):
        return np.array(e.subs(t, t0).evalf(), dtype=float)

    # L2 = 1/2 qd' M qd + qd' B q + 1/2 q' Kqq q + a' qd + b' q  ->  M q'' + (M' + B - B')q' + (B' - Kqq) q = b - a'
    return ev(hqd), ev(hqd.diff(t) + b - b.T), ev(b.diff(t) - hq), ev(bq - a.diff(t)).ravel()


def _compare_with_sympy(s, idx, used, psi=0.9):
    ref = _sympy_point_matrices(s, idx, psi, used)
    got = s.point_matrices(psi, [idx])
    ii = np.ix_(used, used)
    for r, g_ in zip(ref, (got[0][ii], got[1][ii], got[2][ii], got[3][used])):
        np.testing.assert_allclose(g_, r, atol=1e-12 * max(np.abs(r).max(), 1e-30))


@pytest.fixture(scope="module")
def general_structure(turbine):
    return TurbineStructure(turbine, StructuralParameters(
        rotor_speed=1.1, pitch=math.radians(7), pitch_offsets=(0.01, 0, 0), gravity=True, generator="free"))


def test_hub_and_nacelle_points_match_sympy_lagrange(general_structure):
    s = general_structure
    used = [0, 9, 11, 13, 14]           # a blade coordinate, tower FA1, SS1, drivetrain, generator
    _compare_with_sympy(s, 3 * 160 + 2, used)        # a hub ring point (rotating)
    _compare_with_sympy(s, s.pt_mass.size - 1, used)  # the nacelle point


@pytest.mark.slow
def test_blade_point_matches_sympy_lagrange(general_structure):
    """A pitched, coned blade point with tower, drivetrain and blade coordinates (about 15 s)."""
    _compare_with_sympy(general_structure, 100, [0, 1, 11, 13])


def test_blade_shapes_of_the_wrong_shape_are_refused(turbine):
    from engine.models.turbine.structure import StructuralBasis
    with pytest.raises(InputError, match=r"blade_shapes must have shape \(160, 3\)"):
        StructuralBasis(turbine, blade_shapes=np.zeros((10, 3)))


def test_deflection_coriolis_is_the_coriolis_matrix_of_the_shortened_blade(turbine):
    """C(q0) - C(0) of the Coriolis damping ``2 Omega sum m J^T [e_x x] J`` with the Jacobian of the
    shortened blade ``J = P - e_s (S_p q0)^T`` (rotor frame of the beam, the convention of its
    linear Coriolis matrix) equals :meth:`TurbineStructure.deflection_coriolis`; skew, zero about
    the undeformed blade, and its flap-edge entry changes sign with the flap deflection."""
    from engine.models.turbine.beam import rot_y, rot_z
    om, pitch = 1.2, 0.1
    st = TurbineStructure(turbine, StructuralParameters(rotor_speed=om, pitch=pitch))
    b = st.basis
    q0 = np.zeros(st.n)
    q0[:3] = [3.0, 0.4, -0.2]                                   # blade 1: flap1, edge1, flap2
    got = st.deflection_coriolis(q0)[0]
    rcp = rot_y(turbine.precone) @ rot_z(-pitch)
    p = np.einsum("ij,pjk->pik", rcp, b.blade_phi)              # (ng, 3, K) rotor frame
    e_s = rcp @ np.array([0.0, 0.0, 1.0])
    bq = b.blade_slope_integrals @ q0[:3]                        # (ng, K)

    def coriolis(jac):
        ex_j = np.cross(np.array([1.0, 0.0, 0.0])[None, :, None], jac, axis=1)   # [e_x x] J
        return 2 * om * np.einsum("p,pik,pil->kl", b.blade_point_mass, jac, ex_j)

    want = coriolis(p - e_s[None, :, None] * bq[:, None, :]) - coriolis(p)
    np.testing.assert_allclose(got[:3, :3], want, rtol=1e-10, atol=1e-9 * np.abs(want).max())
    np.testing.assert_allclose(got, -got.T, atol=1e-12)
    assert np.all(got[3:, :] == 0) and np.all(got[:, 3:] == 0)
    assert np.all(st.deflection_coriolis(np.zeros(st.n)) == 0)
    assert abs(got[0, 1]) > 10 and np.sign(st.deflection_coriolis(-q0)[0][0, 1]) == -np.sign(got[0, 1])
