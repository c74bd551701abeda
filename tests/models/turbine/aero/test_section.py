"""Section loads: consistency with the steady BEM, the Oye state, the quasi-steady local
aerodynamic damping formula (MODELS.md section 3) by numerical differentiation, and step-size
insensitivity of the numerical derivatives the linearisation uses."""

import numpy as np
import pytest

from engine.models.turbine.aero.bem import steady_bem
from engine.models.turbine.aero.geometry import chord_axis, rotor_frames
from engine.models.turbine.aero.rotor import load_aero_rotor
from engine.models.turbine.aero.section import rigid_section_inputs, section_loads
from engine.core.validation import InputError


@pytest.fixture(scope="module")
def rotor():
    return load_aero_rotor()


def test_rigid_rotor_reproduces_bem_in_shear_and_yaw(rotor):
    bem = steady_bem(rotor, 10.0, 11.4, 0.5, shear_exponent=0.2, yaw_error_deg=8.0)
    loads = rigid_section_inputs(rotor, bem).loads(rotor)
    fr = rotor_frames(bem.azimuth, rotor.shaft_tilt, rotor.precone)
    np.testing.assert_allclose(loads.angle_of_attack, bem.angle_of_attack, atol=1e-11)
    np.testing.assert_allclose(loads.relative_speed, bem.relative_speed, rtol=1e-12)
    fn = np.einsum("pnk,pk->pn", loads.force, fr.cone_normal)
    ft = np.einsum("pnk,pk->pn", loads.force, fr.tangential)
    np.testing.assert_allclose(fn, bem.normal_force, rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(ft, bem.tangential_force, rtol=1e-9, atol=1e-6)
    # lift is perpendicular to the relative velocity, drag along it
    w_hat = loads.relative_velocity / loads.relative_speed[..., None]
    np.testing.assert_allclose(np.einsum("...k,...k", loads.force, w_hat), loads.drag, rtol=1e-10,
                               atol=1e-8)


def test_separation_state_steady_and_rate(rotor):
    bem = steady_bem(rotor, 11.4, 12.1, 0.0)
    inp = rigid_section_inputs(rotor, bem)
    qs = inp.loads(rotor)
    dyn = inp.loads(rotor, separation=qs.f_static)
    np.testing.assert_allclose(dyn.force, qs.force, atol=1e-10)
    np.testing.assert_allclose(dyn.separation_rate, 0.0, atol=1e-14)
    f = qs.f_static - 0.1
    dyn = inp.loads(rotor, separation=f)
    expected = 2 * qs.relative_speed / (rotor.tau_f * rotor.chord) * 0.1
    np.testing.assert_allclose(dyn.separation_rate, expected, rtol=1e-12)
    lifting = rotor.has_dynamic_stall
    assert np.all(dyn.lift[..., lifting] < qs.lift[..., lifting])   # less attached flow, less lift


def _single_section(rotor, k, alpha_deg, inflow_speed=8.0):
    """A section of the rotor in a 2D setting: downwind x, blade moving along +y, span -z (the
    right-handed triple (n, t, -e_s) of a rotor turning about the downwind axis)."""
    e_x, t, e_s = np.array([1.0, 0, 0]), np.array([0, 1.0, 0]), np.array([0, 0, -1.0])
    speed_in_plane = 60.0
    phi = np.arctan2(inflow_speed, speed_in_plane)
    theta_tw = phi - np.deg2rad(alpha_deg)
    chord = chord_axis(t, e_x, theta_tw)
    return dict(e_x=e_x, t=t, e_s=e_s, phi=phi, chord=chord, wind=inflow_speed * e_x,
                velocity=speed_in_plane * t)


def _loads(rotor, k, s, extra_velocity=np.zeros(3), chord=None, span=None, f=None):
    return section_loads(rotor, s["wind"][None, None], np.zeros((1, 1, 3)),
                         (s["velocity"] + extra_velocity)[None, None],
                         (s["chord"] if chord is None else chord)[None, None],
                         (s["e_s"] if span is None else span)[None, None],
                         separation=None if f is None else np.array([[f]]), sections=[k])


@pytest.mark.parametrize("k, alpha_deg", [(12, 4.3), (12, 10.7), (7, 7.4), (9, 13.6)])
def test_quasi_steady_damping_formula(rotor, k, alpha_deg):
    """eta(theta) = -d(F . d)/du for motion u along d at angle theta to the rotor plane.

    Derivation (linearising f = q c (C_L e_L + C_D e_W) about W): with beta = theta - phi,
    eta = 1/2 rho c W (C_D (1 + cos^2 beta) + C_L' sin^2 beta + (C_L + C_D') sin beta cos beta)
        = 1/4 rho c W (C_D (3 + cos 2beta) + C_L' (1 - cos 2beta) + (C_L + C_D') sin 2beta),
    i.e. half the expression with prefactor 0.5 written in MODELS.md (that one gives
    2 rho c W C_D for motion along the flow, where the drag alone gives rho c W C_D).
    theta is measured from the in-plane direction opposite to the blade motion towards downwind.
    """
    s = _single_section(rotor, k, alpha_deg)
    base = _loads(rotor, k, s)
    W, phi = float(base.relative_speed[0, 0]), s["phi"]
    assert float(base.angle_of_attack[0, 0]) == pytest.approx(np.deg2rad(alpha_deg), abs=1e-12)
    polar = rotor.polars[rotor.airfoil_index[k]]
    a, h = np.deg2rad(alpha_deg), 1e-6
    cl, cd, _ = polar.static(a)
    dcl = (polar.static(a + h)[0] - polar.static(a - h)[0]) / (2 * h)
    dcd = (polar.static(a + h)[1] - polar.static(a - h)[1]) / (2 * h)
    rho, c = rotor.air_density, rotor.chord[k]
    for theta in np.linspace(0, np.pi, 13):
        d = np.sin(theta) * s["e_x"] - np.cos(theta) * s["t"]
        etas = []
        for du in (1e-3, 1e-4, 1e-5):
            fp = _loads(rotor, k, s, du * d).force[0, 0] @ d
            fm = _loads(rotor, k, s, -du * d).force[0, 0] @ d
            etas.append(-(fp - fm) / (2 * du))
        b2 = 2 * (theta - phi)
        spec = 0.5 * c * rho * W * (cd * (3 + np.cos(b2)) + dcl * (1 - np.cos(b2))
                                    + (cl + dcd) * np.sin(b2))
        scale = rho * c * W * (abs(cd) + abs(dcl) + abs(cl))
        assert etas[1] == pytest.approx(0.5 * spec, abs=1e-5 * scale)
        assert etas[0] == pytest.approx(etas[1], abs=1e-4 * scale)
        assert etas[2] == pytest.approx(etas[1], abs=1e-4 * scale)
    # limits: along the flow only drag acts; flapwise-like motion normal to the flow gives
    # the classic 1/2 rho c W (C_L' + C_D)
    along = np.sin(phi) * s["e_x"] - np.cos(phi) * s["t"]
    eta_along = -(_loads(rotor, k, s, 1e-4 * along).force[0, 0] @ along
                  - _loads(rotor, k, s, -1e-4 * along).force[0, 0] @ along) / 2e-4
    assert eta_along == pytest.approx(rho * c * W * cd, rel=1e-6)


def _rotate(v, axis, angle):
    axis = axis / np.linalg.norm(axis)
    return (v * np.cos(angle) + np.cross(axis, v) * np.sin(angle)
            + axis * (axis @ v) * (1 - np.cos(angle)))


@pytest.mark.parametrize("alpha_deg, tol", [(9.3, 1e-4), (9.0, 1e-3)])
def test_derivatives_insensitive_to_perturbation_size(rotor, alpha_deg, tol):
    """The perturbations of MODELS.md (1e-4 m/s, 1e-6 rad, 1e-4 for f) and 10x up/down agree.

    Between table angles the polar interpolant is cubic and central differences agree to ~1e-5
    (relative to the largest derivative; the truncation error of the 10x step); on a table
    angle (9 deg) the PCHIP interpolant's second derivative jumps and they agree to ~1e-4.
    """
    k = 12                  # the node at 44.55 m (rotor sections: all the AeroDyn nodes from the root)
    s = _single_section(rotor, k, alpha_deg)
    f0 = float(rotor.polars[rotor.airfoil_index[k]].separation(np.deg2rad(alpha_deg))[0])

    def force(dv=np.zeros(3), rot=0.0, df=0.0):
        axis = np.array([0.3, -0.2, 1.0])          # mostly pitch, some flap/edge rotation
        return _loads(rotor, k, s, dv, chord=_rotate(s["chord"], axis, rot),
                      span=_rotate(s["e_s"], axis, rot), f=f0 + df)

    def central(fun, h):
        p, m = fun(h), fun(-h)
        return np.concatenate([p.force[0, 0] - m.force[0, 0],
                               [p.separation_rate[0, 0] - m.separation_rate[0, 0]]]) / (2 * h)

    for fun, h0 in ((lambda h: force(dv=h * np.array([1.0, 0.5, 0.0])), 1e-4),
                    (lambda h: force(rot=h), 1e-6),
                    (lambda h: force(df=h), 1e-4)):
        ref = central(fun, h0)
        scale = np.max(np.abs(ref))
        assert scale > 0
        for h in (10 * h0, 0.1 * h0):
            np.testing.assert_allclose(central(fun, h), ref, atol=tol * scale)


def test_shape_errors(rotor):
    z = np.zeros((2, 3))
    with pytest.raises(InputError, match=r"sections must have one index per section \(n = 2\)"):
        section_loads(rotor, z, z, z + [0, 1, 0], z + [1, 0, 0], z + [0, 0, 1])
    with pytest.raises(InputError, match=r"relative velocity in the section plane must be non-zero"):
        section_loads(rotor, z, z, z, z + [1, 0, 0], z + [0, 0, 1], sections=[3, 4])


def test_integrated_section_loads_give_bem_thrust_and_torque(rotor):
    from engine.models.turbine.aero.section import integrate_rotor_loads
    bem = steady_bem(rotor, 11.4, 12.1, 0.0, shear_exponent=0.2, n_azimuths=12)
    inp = rigid_section_inputs(rotor, bem)
    loads = inp.loads(rotor)
    fr = rotor_frames(bem.azimuth, rotor.shaft_tilt, rotor.precone)
    apex = np.array([0.0, 0.0, rotor.hub_height])
    total = integrate_rotor_loads(rotor, loads.force, inp.position, apex, fr.shaft)
    # 12 azimuths = 4 rotor positions of 3 blades: the mean over positions is the BEM rotor load
    assert total.thrust / 4 == pytest.approx(bem.thrust, rel=1e-9)
    assert total.torque / 4 == pytest.approx(bem.torque, rel=1e-9)
    with pytest.raises(InputError, match=r"force and position must both have shape"):
        integrate_rotor_loads(rotor, loads.force[:, :3], inp.position, apex, fr.shaft)


def test_flapwise_damping_dominates_edgewise_at_rated(rotor):
    """Quasi-steady local damping -dF_d/du of the rigid rotor at 11.4 m/s: flapwise (along the
    cone normal) large and positive on lifting sections, edgewise (along the rotation) small."""
    bem = steady_bem(rotor, 11.4, 12.1, 0.0, n_azimuths=1)
    inp = rigid_section_inputs(rotor, bem)
    fr = rotor_frames(bem.azimuth, rotor.shaft_tilt, rotor.precone)
    eta = {}
    for name, d in (("flap", fr.cone_normal[0]), ("edge", fr.tangential[0])):
        h = 1e-4
        fp = section_loads(rotor, inp.wind, inp.induced, inp.velocity + h * d, inp.chord_axis,
                           inp.span_axis).force @ d
        fm = section_loads(rotor, inp.wind, inp.induced, inp.velocity - h * d, inp.chord_axis,
                           inp.span_axis).force @ d
        eta[name] = -(fp - fm)[0] / (2 * h)
    outer = rotor.radius > 20.0
    assert np.all(eta["flap"][outer] > 300.0)                       # N s/m^2
    assert np.all(np.abs(eta["edge"][outer]) < 0.1 * eta["flap"][outer])
    # blade-integrated: flap damping per blade about 50x the edgewise one
    flap = np.sum(eta["flap"] * rotor.width)
    edge = np.sum(eta["edge"] * rotor.width)
    assert flap > 20 * abs(edge)
