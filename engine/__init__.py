"""Modal engine for the aeroelastic dynamics of rotating wind turbines.

Public API: :func:`engine.analyze` (Coleman, Floquet, implicit Floquet, Hill behind one entry),
:func:`engine.campbell_sweep`, the reference models in :mod:`engine.models` and the periodic
system representation in :mod:`engine.system`. The engine never imports GUI libraries.
"""
from .system import Coordinate, State, PeriodicSystem, second_order_system
from .validation import InputError

__all__ = ["Coordinate", "State", "PeriodicSystem", "second_order_system", "InputError"]
