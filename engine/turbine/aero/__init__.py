"""Aerodynamics of the aeroelastic turbine model: input files, airfoil polars with Oye dynamic
stall, steady blade-element momentum (BEM) and section loads for the linearisation.
"""
from .inputs import (AeroBladeFile, AeroDynSettings, AirfoilTable, InflowWindSettings,
                     UnsteadyAirfoilCoefficients, load_aero_blade, load_aerodyn, load_airfoil,
                     load_inflow_wind)

__all__ = ["AeroBladeFile", "AeroDynSettings", "AirfoilTable", "InflowWindSettings",
           "UnsteadyAirfoilCoefficients", "load_aero_blade", "load_aerodyn", "load_airfoil",
           "load_inflow_wind"]
