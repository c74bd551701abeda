"""Independent check of the Coleman transformation (METHODS.md, "Coleman transformation").

Checks the multi-blade matrix against its definition, its derivatives by finite differences
(B' = B R, B'' = B R R with a constant R), the state-level A_B against METHODS.md's second-order
expression [[-w, I], [-M_B^-1 K_B, -M_B^-1 C_B - w]], pure whirls giving constant multi-blade
coordinates, and time-invariance of A_B for isotropic rotors with 3, 4 and 5 blades.
"""
import numpy as np
import pytest

from engine.core.coleman import (ColemanTransform, coleman_state_matrix, isotropy_check,
                            multiblade_component_names, multiblade_matrix)
from engine.models import FlapwiseModel
from engine.core.system import Coordinate, second_order_system

PSI = np.array([0.0, 0.37, 1.1, 2.9, 4.4, 6.0])


def definition_matrix(psi, b):
    """u_j = a_0 + sum_n (a_n cos n psi_j + b_n sin n psi_j) [+ a_{B/2} (-1)^j], written out."""
    bt = (b - 1) // 2 if b % 2 else (b - 2) // 2
    rows = []
    for j in range(1, b + 1):
        psij = psi + 2 * np.pi * (j - 1) / b
        row = [1.0]
        for n in range(1, bt + 1):
            row += [np.cos(n * psij), np.sin(n * psij)]
        if b % 2 == 0:
            row.append((-1.0) ** j)
        rows.append(row)
    return np.array(rows)


def rotation_generator(b):
    """Constant R with B' = B R (d/dpsi): blocks [[0, n], [-n, 0]] for (a_n, b_n), 0 elsewhere."""
    names = multiblade_component_names(b)
    r = np.zeros((b, b))
    for i, name in enumerate(names):
        if name[0] == "a" and name != "a0" and i + 1 < b and names[i + 1] == "b" + name[1:]:
            n = int(name[1:])
            r[i, i + 1] = n      # d/dpsi sin(n psi) = n cos(n psi) -> column b_n gets n * column a_n
            r[i + 1, i] = -n     # d/dpsi cos(n psi) = -n sin(n psi)
    return r


@pytest.mark.parametrize("b", [3, 4, 5, 6])
def test_multiblade_matrix_is_the_definition_and_invertible(b):
    names = multiblade_component_names(b)
    assert len(names) == b
    for psi in PSI:
        bm = multiblade_matrix(psi, b)
        np.testing.assert_allclose(bm, definition_matrix(psi, b), atol=1e-15)
        np.testing.assert_allclose(np.linalg.inv(bm) @ bm, np.eye(b), atol=1e-13)
        np.testing.assert_allclose(bm @ np.linalg.inv(bm), np.eye(b), atol=1e-13)
    # vectorised over azimuths
    np.testing.assert_allclose(multiblade_matrix(PSI, b)[2], definition_matrix(PSI[2], b), atol=1e-15)


def test_three_blade_inverse_is_the_textbook_formula():
    """a_0 = (1/3) sum u_j, a_1 = (2/3) sum cos(psi_j) u_j, b_1 = (2/3) sum sin(psi_j) u_j."""
    for psi in PSI:
        psij = psi + 2 * np.pi * np.arange(3) / 3
        inv = np.vstack([np.full(3, 1 / 3), 2 / 3 * np.cos(psij), 2 / 3 * np.sin(psij)])
        np.testing.assert_allclose(np.linalg.inv(multiblade_matrix(psi, 3)), inv, atol=1e-15)


@pytest.mark.parametrize("b", [3, 4, 5])
def test_derivatives_by_finite_differences_and_constant_generator(b):
    """B' = B R and B'' = B R R with constant R (so w = Omega R in METHODS.md)."""
    h = 1e-5
    r = rotation_generator(b)
    for psi in PSI:
        bm = multiblade_matrix(psi, b)
        fd1 = (multiblade_matrix(psi + h, b) - multiblade_matrix(psi - h, b)) / (2 * h)
        fd2 = (multiblade_matrix(psi + h, b) - 2 * bm + multiblade_matrix(psi - h, b)) / h ** 2
        d1 = multiblade_matrix(psi, b, derivative=1)
        d2 = multiblade_matrix(psi, b, derivative=2)
        np.testing.assert_allclose(d1, fd1, atol=1e-9)
        np.testing.assert_allclose(d2, fd2, atol=2e-5)
        np.testing.assert_allclose(d1, bm @ r, atol=1e-14)
        np.testing.assert_allclose(d2, bm @ r @ r, atol=1e-13)
        np.testing.assert_allclose(np.linalg.solve(bm, d1), r, atol=1e-13)


def _b_blade_flapwise(b, om, factors=None):
    """The flapwise model of MODELS.md generalised to B blades (the constants 1.5 = B/2 and
    3 = B come from sum cos^2 psi_j = B/2, which holds for every B >= 3)."""
    p = FlapwiseModel()
    factors = np.ones(b) if factors is None else np.asarray(factors)
    J0 = b * p.m_b * p.L_s ** 2

    def mck(psi):
        psi = np.atleast_1d(psi)
        n = b + 2
        x, z = b, b + 1
        m = np.zeros((psi.size, n, n)); c = np.zeros_like(m); k = np.zeros_like(m)
        for j in range(b):
            cj = np.cos(psi + 2 * np.pi * j / b); sj = np.sin(psi + 2 * np.pi * j / b)
            m[:, j, j] = p.J_b
            m[:, j, x] = m[:, x, j] = p.J_b * cj
            m[:, j, z] = m[:, z, j] = -p.J_b * sj
            c[:, j, j] = p.c_b
            c[:, j, x] = -2 * om * p.J_b * sj
            c[:, j, z] = -2 * om * p.J_b * cj
            k[:, j, j] = factors[j] * p.G_b + om ** 2 * p.J_b
            k[:, x, j] = om ** 2 * p.J_b * cj
            k[:, z, j] = -om ** 2 * p.J_b * sj
        m[:, x, x] = p.J_x + 0.5 * b * p.J_b + J0
        m[:, z, z] = p.J_z + 0.5 * b * p.J_b + J0
        c[:, x, x], c[:, z, z] = p.c_x, p.c_z
        c[:, x, z], c[:, z, x] = -b * om * p.J_b, b * om * p.J_b
        k[:, x, x], k[:, z, z] = p.G_x, p.G_z
        return m, c, k

    coords = [Coordinate(f"theta_{j}", "flap", j) for j in range(1, b + 1)]
    coords += [Coordinate("tilt", "tilt"), Coordinate("yaw", "yaw")]
    return second_order_system(f"flapwise{b}", coords, om, b, mck), mck


def second_order_coleman(mck, psi, om, b):
    """METHODS.md: A_B = [[-w, I], [-M_B^-1 K_B, -M_B^-1 C_B - w]], M_B = B^-1 M B etc., with
    the position transformation blockdiag(B_u, I) and w = B^-1 B' (time derivative)."""
    m, c, k = (a[0] for a in mck(np.array([psi])))
    n = m.shape[0]
    bu = np.eye(n); bu[:b, :b] = multiblade_matrix(psi, b)
    dbu = np.zeros((n, n)); dbu[:b, :b] = om * multiblade_matrix(psi, b, derivative=1)
    binv = np.linalg.inv(bu)
    w = binv @ dbu
    mb, cb, kb = binv @ m @ bu, binv @ c @ bu, binv @ k @ bu
    return np.block([[-w, np.eye(n)], [-np.linalg.solve(mb, kb), -np.linalg.solve(mb, cb) - w]])


@pytest.mark.parametrize("b", [3, 4, 5])
@pytest.mark.parametrize("anisotropic", [False, True])
def test_state_level_coleman_equals_second_order_expression(b, anisotropic):
    om = 1.4
    factors = None if not anisotropic else 1 + 0.1 * np.cos(np.arange(b) + 0.3)
    sys, mck = _b_blade_flapwise(b, om, factors)
    a_b = coleman_state_matrix(sys, PSI)
    for i, psi in enumerate(PSI):
        ref = second_order_coleman(mck, psi, om, b)
        np.testing.assert_allclose(a_b[i], ref, rtol=1e-10, atol=1e-10 * np.abs(ref).max())


def test_flapwise_coleman_equals_second_order_expression():
    """Same check on the engine's own flapwise model, anisotropic (A_B time-varying)."""
    model = FlapwiseModel(blade_stiffness_factors=(1.1, 0.95, 0.95))
    om = 2.1
    sys = model.system(om)
    a_b = coleman_state_matrix(sys, PSI)
    for i, psi in enumerate(PSI):
        ref = second_order_coleman(lambda p: model.mck(p, om), psi, om, 3)
        np.testing.assert_allclose(a_b[i], ref, rtol=1e-10, atol=1e-10 * np.abs(ref).max())


@pytest.mark.parametrize("b", [3, 4, 5])
def test_isotropic_rotor_has_time_invariant_coleman_matrix_for_any_blade_count(b):
    sys, _ = _b_blade_flapwise(b, 1.4)
    iso = isotropy_check(sys)
    assert iso.isotropic
    assert iso.variation < 1e-13
    sys_an, _ = _b_blade_flapwise(b, 1.4, 1 + 0.05 * np.sin(np.arange(b) + 1.0))
    iso_an = isotropy_check(sys_an)
    assert not iso_an.isotropic
    assert iso_an.variation > 1e-3


def test_standstill_symmetric_cyclic_block_structure():
    """Isotropic A_B decouples: the flap a0 block (positions and velocities) couples to nothing."""
    sys = FlapwiseModel().system(1.4)
    a_b = isotropy_check(sys).mean
    names = ColemanTransform(sys).state_names
    sym = [names.index("flap:a0"), names.index("flap:a0_dot")]
    rest = [i for i in range(10) if i not in sym]
    assert np.abs(a_b[np.ix_(sym, rest)]).max() < 1e-12 * np.abs(a_b).max()
    assert np.abs(a_b[np.ix_(rest, sym)]).max() < 1e-12 * np.abs(a_b).max()


@pytest.mark.parametrize("b", [3, 4, 5])
def test_pure_rotor_whirl_gives_constant_multiblade_coordinates(b):
    """u_j(t) = A cos(psi_j - phi) (a tilted rotor disc fixed in space) and an even-B collective
    alternating pattern give constant multi-blade coordinates; a whirl at omega in the inertial
    frame, u_j = A cos(psi_j - omega t), gives a_1 + i b_1 rotating at omega."""
    sys, _ = _b_blade_flapwise(b, 1.0)
    tr = ColemanTransform(sys)
    names = tr.state_names
    psi = np.linspace(0, 2 * np.pi, 17)
    psij = psi[:, None] + 2 * np.pi * np.arange(b)[None, :] / b
    n = sys.n_states
    # positions only (velocities zero): blade states 0..b-1
    x = np.zeros((psi.size, n))
    x[:, :b] = 0.7 * np.cos(psij - 0.4) + 0.2  # disc tilt about a fixed axis plus collective
    x[:, b] = 0.3  # tilt (inertial) unchanged
    z = tr.to_multiblade(x, psi)
    np.testing.assert_allclose(z[:, names.index("flap:a0")], 0.2, atol=1e-14)
    np.testing.assert_allclose(z[:, names.index("flap:a1")], 0.7 * np.cos(0.4), atol=1e-14)
    np.testing.assert_allclose(z[:, names.index("flap:b1")], 0.7 * np.sin(0.4), atol=1e-14)
    np.testing.assert_allclose(z[:, names.index("tilt")], 0.3, atol=1e-15)
    if b >= 5:  # second cyclic harmonic
        x2 = np.zeros((psi.size, n)); x2[:, :b] = np.sin(2 * psij + 1.0)
        z2 = tr.to_multiblade(x2, psi)
        np.testing.assert_allclose(z2[:, names.index("flap:a2")], np.sin(1.0), atol=1e-14)
        np.testing.assert_allclose(z2[:, names.index("flap:b2")], np.cos(1.0), atol=1e-14)
    if b % 2 == 0:
        xr = np.zeros((psi.size, n)); xr[:, :b] = (-1.0) ** np.arange(1, b + 1)
        zr = tr.to_multiblade(xr, psi)
        np.testing.assert_allclose(zr[:, names.index(f"flap:a{b // 2}")], 1.0, atol=1e-14)
        np.testing.assert_allclose(zr[:, names.index("flap:a1")], 0.0, atol=1e-14)
    # inertial whirl at omega: a1 = A cos(omega t), b1 = A sin(omega t) with omega t = psi * ratio
    omega_ratio = 0.6
    xw = np.zeros((psi.size, n)); xw[:, :b] = np.cos(psij - omega_ratio * psi[:, None])
    zw = tr.to_multiblade(xw, psi)
    np.testing.assert_allclose(zw[:, names.index("flap:a1")] + 1j * zw[:, names.index("flap:b1")],
                               np.exp(1j * omega_ratio * psi), atol=1e-14)


def test_coleman_state_matrix_equals_the_dense_transformation():
    """The blade-block form of A_B (rows B^-1, columns B, drift on the diagonal blocks), for a
    blade-major layout and for any layout (states permuted), against T^-1 A T - Omega T^-1 T'."""
    import dataclasses
    base = FlapwiseModel(blade_stiffness_factors=(1.1, 0.9, 1.0)).system(1.3)
    perm = np.random.default_rng(3).permutation(base.n_states)
    shuffled = dataclasses.replace(
        base, states=tuple(base.states[i] for i in perm), mck_function=None,
        state_matrix_function=lambda psi: base.state_matrix(psi)[:, perm][:, :, perm])
    for system in (base, shuffled):
        tr = ColemanTransform(system)
        dense = (tr.inverse(PSI) @ system.state_matrix(PSI) @ tr.matrix(PSI)
                 - system.rotor_speed * tr.inverse(PSI) @ tr.matrix(PSI, derivative=1))
        np.testing.assert_allclose(coleman_state_matrix(system, PSI), dense, rtol=0, atol=1e-12 * np.abs(dense).max())
    assert ColemanTransform(base).blade_blocks is not None
    assert ColemanTransform(shuffled).blade_blocks is None


def test_blade_group_transforms_equal_the_dense_matrices():
    """``to_blades`` (x = T z) and ``to_multiblade`` (z = T^-1 x) of complex samples (K, P, N), for
    a blade-major layout and for a permuted one, equal the products with the dense T and T^-1."""
    import dataclasses
    from engine.models.turbine.model import TurbineModel
    base = TurbineModel(aero=False, gravity=False, tilt=False).system()   # tower, drivetrain, 3 blades
    perm = np.random.default_rng(5).permutation(base.n_states)
    shuffled = dataclasses.replace(base, states=tuple(base.states[i] for i in perm), mck_function=None,
                                   state_matrix_function=None)
    rng = np.random.default_rng(6)
    for system in (base, shuffled):
        tr = ColemanTransform(system)
        z = rng.normal(size=(4, PSI.size, system.n_states)) + 1j * rng.normal(size=(4, PSI.size, system.n_states))
        dense = np.einsum("pij,kpj->kpi", tr.matrix(PSI), z)
        np.testing.assert_allclose(tr.to_blades(z, PSI), dense, rtol=0, atol=1e-13)
        np.testing.assert_allclose(tr.to_multiblade(dense, PSI), z, rtol=0, atol=1e-13)
        np.testing.assert_allclose(tr.to_multiblade(z.real, PSI), np.einsum("pij,kpj->kpi", tr.inverse(PSI), z.real),
                                   rtol=0, atol=1e-13)
    assert ColemanTransform(base).blade_blocks is not None
    assert ColemanTransform(shuffled).blade_blocks is None
