"""Aeroelastic coupling (structure + aerodynamics), owned by the aeroelastic engineer; the
structural engineer provides structure.py only.

This module couples ``engine.turbine.structure`` (structural kinematics and matrices) with
``engine.turbine.aero`` (section loads with frozen steady induction and Oye separation states).
"""
