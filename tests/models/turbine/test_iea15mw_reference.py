"""IEA Wind 15-MW against published values: rigid-rotor C_P and C_T of the same OpenFAST deck, the
size of its aerodynamic flap damping, and the published HAWCStab2 operating points.

References (values quoted below):
- ROSCO toolbox performance table of the deck, OpenFAST/IEA-15-240-RWT/Cp_Ct_Cq.IEA15MW.txt of the
  IEA-15-240-RWT repository (CCBlade on the AeroDyn blade and polars of the deck, rigid blades;
  C_P, C_T on pi R^2 with R = 120.97 m).
- HAWCStab2 onshore operating points, HAWC2/IEA-15-240-RWT-Onshore/data/IEA_15MW_RWT_Onshore.opt of
  the same repository (aerodynamic power and thrust; its blade twists elastically, ElastoDyn's and
  this model's blades do not).
"""
import numpy as np
import pytest
from scipy.optimize import brentq

from engine.core.units import rpm_to_rad_s
from engine.models.turbine.aero.bem import steady_bem
from engine.models.turbine.model import TurbineModel

#: (tip-speed ratio, pitch deg): (C_P, C_T) from the ROSCO table
ROSCO = {(7.102, 0.0): (0.445772, 0.623323), (8.939, 0.0): (0.475452, 0.780472),
         (5.265, 10.0): (0.207831, 0.244768), (3.837, 20.0): (0.072276, 0.083931)}
#: wind speed: (rotor speed rpm, pitch deg, aerodynamic power kW, thrust kN) from HAWCStab2
HAWCSTAB2 = {10.7: (7.559987, 0.000783, 15496.958017, 2113.988659),
             17.0: (7.559987, 11.824437, 15663.732588, 1119.978392)}

IEA_FLAP1 = (-0.01520658920198625, 2.420976935410554, -2.620664545616402, 1.870759058733083,
             -0.6558648593252485)   # ElastoDyn BldFl1Sh(2..6) of the IEA 15-MW blade file
NREL_FLAP1 = (0.0622, 1.7254, -3.2452, 4.7131, -2.2555)


@pytest.fixture(scope="module")
def iea():
    return TurbineModel(turbine="iea15mw", wind_speed=8.0)


@pytest.mark.parametrize("point", list(ROSCO))
def test_rigid_rotor_performance_matches_the_published_table(iea, point):
    """BEM of the rigid rotor (tilt 6 deg, precone 4 deg, uniform wind) within 2 % of CCBlade."""
    tsr, pitch = point
    rot = iea.aeroelastic.rotor
    wind = rpm_to_rad_s(7.56) * rot.tip_radius / tsr
    b = steady_bem(rot, wind, 7.56, pitch, shear_exponent=0.0)
    q = 0.5 * rot.air_density * np.pi * rot.tip_radius ** 2 * wind ** 2
    cp, ct = ROSCO[point]
    assert b.power / (q * wind) == pytest.approx(cp, rel=0.02)
    assert b.thrust / q == pytest.approx(ct, rel=0.02)


def _strip_flap_damping(model: TurbineModel, shape_coefficients) -> float:
    """Independent estimate of the aerodynamic damping ratio of the 1st flap mode: quasi-steady
    strip theory, c = int rho c C_L,alpha W cos^2(phi) phi_1^2 dr / 2 (the lift change of a
    flapwise velocity, normal to the rotor plane), over 2 omega_1 int m phi_1^2 dr, with ElastoDyn's
    mode-shape polynomial phi_1 and the rotating blade's 1st flap frequency omega_1."""
    rot = model.aeroelastic.rotor
    bem = steady_bem(rot, model.wind_speed, model.operating_rpm, model.operating_pitch, shear_exponent=0.0)
    length = rot.tip_radius - rot.hub_radius
    shape = lambda x: sum(c * x ** (i + 2) for i, c in enumerate(shape_coefficients))  # noqa: E731
    slope = np.array([rot.polars[k].lift_slope for k in rot.airfoil_index])
    phi = bem.inflow_angle[0]
    c_aero = np.sum(0.5 * rot.air_density * rot.chord * slope * bem.relative_speed[0] * np.cos(phi) ** 2
                    * shape((rot.radius - rot.hub_radius) / length) ** 2 * rot.width)
    blade = model.structure.turbine.blades[0]
    x = np.linspace(0.0, 1.0, 401)
    modal_mass = np.trapezoid(np.interp(x, blade.span_fraction, blade.mass_per_length) * shape(x) ** 2, x * length)
    beam = model.structure.basis.blade_beam.modes(rpm_to_rad_s(model.operating_rpm), 0.0, 2)
    return float(c_aero / (2 * modal_mass * 2 * np.pi * beam.frequency("flap1")))


def _flap_damping(model: TurbineModel) -> float:
    return next(m.damping_ratio for m in model.modes().modes if m.label == "1st flap S")


def test_large_flap_damping_of_the_iea_blade_is_physical(iea):
    """The IEA 15-MW's 1st flap modes are damped at 70-90 % of critical at 8 m/s: strip theory
    gives the same for its blade (0.85) and 0.49 for the NREL 5-MW's (OpenFAST 0.44-0.63), so this
    is the light, long blade (modal mass 2.1 t against 0.9 t, aerodynamic damping 3.3 times the
    5-MW's at a lower frequency), not a modelling error."""
    nrel = TurbineModel(wind_speed=8.0)
    est_iea, est_nrel = _strip_flap_damping(iea, IEA_FLAP1), _strip_flap_damping(nrel, NREL_FLAP1)
    assert 0.75 < est_iea < 0.95 and 0.42 < est_nrel < 0.56
    assert _flap_damping(iea) == pytest.approx(est_iea, rel=0.2)
    assert _flap_damping(nrel) == pytest.approx(est_nrel, rel=0.2)


def test_hawcstab2_operating_points_differ_by_a_pitch_offset():
    """At HAWCStab2's rotor speed a pitch 2-3.5 deg above its own reproduces its thrust and power
    together (its blades twist towards feather under load): at rated, the pitch matching its thrust
    gives its power within 2 %; above rated, the pitch matching its power gives its thrust within 4 %."""
    rpm, pitch, power, thrust = HAWCSTAB2[10.7]
    at = lambda ws, th: TurbineModel(turbine="iea15mw", wind_speed=ws, rpm=rpm, pitch=th).steady()  # noqa: E731
    th = brentq(lambda th: at(10.7, th).thrust / 1e3 - thrust, pitch, pitch + 8.0, xtol=1e-3)
    assert 2.0 < th - pitch < 3.5
    assert at(10.7, th).power / 1e3 == pytest.approx(power, rel=0.02)
    rpm, pitch, power, thrust = HAWCSTAB2[17.0]
    th = brentq(lambda th: at(17.0, th).power / 1e3 - power, pitch, pitch + 8.0, xtol=1e-3)
    assert 2.0 < th - pitch < 3.5
    assert at(17.0, th).thrust / 1e3 == pytest.approx(thrust, rel=0.04)
