"""Aeroelastic model of a three-bladed turbine (MODELS.md section 3), NREL 5-MW by default.

Modules: ``definition`` (turbine data from OpenFAST files), ``schedule`` (operating points),
``beam`` (finite-element blade and tower modes), ``structure`` (assumed-modes equations of motion),
``aero`` (aerodynamics).
"""
