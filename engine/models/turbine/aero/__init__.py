"""Aerodynamics of the aeroelastic turbine model (MODELS.md section 3).

Modules: the OpenFAST text format reader is engine.io.openfast_deck, ``inputs`` (AeroDyn, airfoil, InflowWind
loaders), ``polar`` (interpolated polars, Oye dynamic-stall decomposition), ``rotor`` (aerodynamic
sections and rotor geometry), ``geometry`` (rigid-rotor unit vectors), ``inflow`` (shear, yaw),
``bem`` (steady blade-element momentum), ``section`` (section loads for the linearisation).

Use in the aeroelastic model::

    rotor = load_aero_rotor()                       # NREL 5-MW, geometry from ElastoDyn
    bem = steady_bem(rotor, wind_speed, rpm, pitch_deg, shear_exponent=a, yaw_error_deg=g,
                     azimuths=psi_grid)             # steady induction at the azimuths needed
    induced = frozen_induced_velocity(rotor, bem)   # (P, n, 3), frozen for the linearisation
    # for each blade section k at radius rotor.radius[k] (quadrature weight rotor.width[k]):
    #   wind = free_wind(z_section, wind_speed, a, rotor.reference_height, yaw)  (inertial)
    #   velocity = section inertial velocity (rotation + elastic motion)
    #   chord_axis, span_axis = deformed section orientation (twist + pitch + elastic rotation)
    loads = section_loads(rotor, wind, induced, velocity, chord_axis, span_axis,
                          separation=f)             # f: Oye states (None: quasi-steady)
    loads.force            # (..., n, 3) N/m, inertial; loads.moment: N m/m about span_axis
    loads.separation_rate  # (..., n) df/dt, 1/s

``rigid_section_inputs(rotor, bem)`` gives the undeformed inputs (reproducing the BEM exactly),
``bem.f_static`` the steady separation states, ``rotor.has_dynamic_stall`` the sections whose f
affects the loads (False on the cylinders), ``integrate_rotor_loads`` thrust and torque.
Conventions: inertial x downwind, z up; rotor angular velocity along the downwind shaft; chord axis
from leading to trailing edge; span axis root to tip; e_c x e_s points to the suction side.
"""
from engine.models.turbine.aero.bem import BEMResult, steady_bem
from engine.models.turbine.aero.geometry import RotorFrames, chord_axis, rotor_frames
from engine.models.turbine.aero.inflow import free_wind
from engine.models.turbine.aero.inputs import (AeroBladeFile, AeroDynSettings, AirfoilTable, InflowWindSettings,
                     UnsteadyAirfoilCoefficients, load_aero_blade, load_aerodyn, load_airfoil,
                     load_inflow_wind)
from engine.models.turbine.aero.polar import DEFAULT_TAU_F, AirfoilPolar, PolarCoefficients
from engine.models.turbine.aero.rotor import AeroRotor, load_aero_rotor
from engine.models.turbine.aero.section import (RotorLoads, SectionInputs, SectionLoads, frozen_induced_velocity,
                      integrate_rotor_loads, rigid_section_inputs, section_loads)

__all__ = ["AeroBladeFile", "AeroDynSettings", "AirfoilTable", "InflowWindSettings",
           "UnsteadyAirfoilCoefficients", "load_aero_blade", "load_aerodyn", "load_airfoil",
           "load_inflow_wind", "AirfoilPolar", "PolarCoefficients", "DEFAULT_TAU_F", "AeroRotor",
           "load_aero_rotor", "RotorFrames", "rotor_frames", "chord_axis", "free_wind",
           "BEMResult", "steady_bem", "SectionLoads", "SectionInputs", "section_loads",
           "frozen_induced_velocity", "rigid_section_inputs", "RotorLoads",
           "integrate_rotor_loads"]
