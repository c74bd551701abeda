"""Aerodynamics of the aeroelastic turbine model (MODELS.md section 3).

Modules: ``fastfile`` (OpenFAST text format reader), ``inputs`` (AeroDyn, airfoil, InflowWind
loaders), ``polar`` (interpolated polars, Oye dynamic-stall decomposition), ``rotor`` (aerodynamic
sections and rotor geometry), ``geometry`` (rigid-rotor unit vectors), ``inflow`` (shear, yaw),
``bem`` (steady blade-element momentum), ``section`` (section loads for the linearisation).
"""
from .bem import BEMResult, steady_bem
from .geometry import RotorFrames, chord_axis, rotor_frames
from .inflow import free_wind
from .inputs import (AeroBladeFile, AeroDynSettings, AirfoilTable, InflowWindSettings,
                     UnsteadyAirfoilCoefficients, load_aero_blade, load_aerodyn, load_airfoil,
                     load_inflow_wind)
from .polar import DEFAULT_TAU_F, AirfoilPolar, PolarCoefficients
from .rotor import AeroRotor, load_aero_rotor
from .section import (SectionInputs, SectionLoads, frozen_induced_velocity, rigid_section_inputs,
                      section_loads)

__all__ = ["AeroBladeFile", "AeroDynSettings", "AirfoilTable", "InflowWindSettings",
           "UnsteadyAirfoilCoefficients", "load_aero_blade", "load_aerodyn", "load_airfoil",
           "load_inflow_wind", "AirfoilPolar", "PolarCoefficients", "DEFAULT_TAU_F", "AeroRotor",
           "load_aero_rotor", "RotorFrames", "rotor_frames", "chord_axis", "free_wind",
           "BEMResult", "steady_bem", "SectionLoads", "SectionInputs", "section_loads",
           "frozen_induced_velocity", "rigid_section_inputs"]
