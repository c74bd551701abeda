"""Writer of OpenFAST-format linearisation files (current format, state matrix only).

Used to test the reader and the periodic import on systems with a known answer: an engine
:class:`~engine.core.system.PeriodicSystem` is written at chosen azimuths as ElastoDyn-like files
("ED <local> of blade <b>", "ED First time derivative of ...", first-order states as "AD ...").
Numbers are written with 17 significant digits, so a round trip is exact to round-off.

Azimuths: OpenFAST's blade-1 azimuth is zero with blade 1 pointing up, the engine's with blade 1
pointing down, so the file at OpenFAST azimuth ``psi_OF`` holds ``A(psi_OF + pi)`` of the engine
system (see :mod:`engine.models.openfast_lin.periodic`).
"""
from __future__ import annotations

import os
from typing import Optional, Sequence

import numpy as np

from engine.core.system import PeriodicSystem
from engine.core.validation import require

__all__ = ["write_lin_file", "write_system_lin_files", "lin_descriptions"]

_FMT = "{: .16E}"


def _unit(order) -> str:
    return {0: "rad", 1: "rad/s"}.get(order, "-")


def lin_descriptions(system: PeriodicSystem):
    """OpenFAST-style descriptions, rotating flags and derivative orders of ``system``'s states."""
    desc, rot, order = [], [], []
    for s in system.states:
        c = s.coordinate
        what = f"{c.local} of blade {c.blade}" if c.is_blade else c.name
        if s.order is None:
            desc.append(f"AD {what}, -")
            order.append(1)
        else:
            prefix = "First time derivative of " if s.order == 1 else ""
            desc.append(f"ED {prefix}{what}, {_unit(s.order)}")
            order.append(2)
        rot.append(c.is_blade)
    return desc, rot, order


def _table(title, ops, rot, order, desc, label="Row/Column"):
    lines = [f"{title}",
             f"   {label} Operating Point          Rotating Frame? Derivative Order Description",
             "   ---------- ---------------          --------------- ---------------- -----------"]
    for i, (o, r, d, s) in enumerate(zip(ops, rot, order, desc), start=1):
        lines.append(f"   {i:8d}    {_FMT.format(o)}          {'T' if r else 'F'}               {d}         {s}")
    return lines


def write_lin_file(path, a: np.ndarray, descriptions: Sequence[str], rotating: Sequence[bool],
                   derivative_order: Sequence[int], rotor_speed: float, azimuth: float,
                   wind_speed: float = 0.0, x_op: Optional[np.ndarray] = None,
                   xdot_op: Optional[np.ndarray] = None, simulation_time: float = 0.0) -> str:
    """Write one ``.lin`` file with the state matrix ``a`` (N x N, 1/s); returns the path."""
    a = np.asarray(a, dtype=float)
    n = a.shape[0]
    require(a.shape == (n, n), f"a must be square, got shape {a.shape}")
    require(len(descriptions) == n and len(rotating) == n and len(derivative_order) == n,
            f"descriptions, rotating and derivative_order need {n} entries each")
    x_op = np.zeros(n) if x_op is None else np.asarray(x_op, dtype=float)
    xdot_op = np.zeros(n) if xdot_op is None else np.asarray(xdot_op, dtype=float)
    lines = [
        "",
        "Linearized model: written by engine.io.lin_writer (OpenFAST linearisation file format)",
        "",
        "Description from the FAST input file: synthetic periodic system",
        "",
        "Simulation information:",
        f"   Simulation time:                   {simulation_time:.4f} s",
        f"   Rotor Speed:                         {rotor_speed:.12f} rad/s",
        f"   Azimuth:                             {azimuth:.12f} rad",
        f"   Wind Speed:                          {wind_speed:.4f} m/s",
        f"   Number of continuous states:        {n}",
        "   Number of discrete states:           0",
        "   Number of constraint states:         0",
        "   Number of inputs:                    0",
        "   Number of outputs:                   0",
        "   Jacobians included in this file?    No",
        "",
    ]
    lines += _table("Order of continuous states:", x_op, rotating, derivative_order, descriptions)
    lines.append("")
    lines += _table("Order of continuous state derivatives:", xdot_op, rotating, derivative_order,
                    [f"First time derivative of {d}" for d in descriptions])
    lines += ["", "", "Linearized state matrices:", "", f"A: {n} x {n}"]
    lines += [" ".join(_FMT.format(v) for v in row) for row in a]
    lines.append("")
    name = os.fspath(path)
    with open(name, "w", encoding="utf-8") as f:
        f.write("\n".join(lines))
    return name


def write_system_lin_files(system: PeriodicSystem, directory, azimuths, basename: str = "synthetic",
                           wind_speed: float = 0.0) -> list:
    """Write ``system`` at the OpenFAST blade-1 azimuths ``azimuths`` (rad) as
    ``<basename>.<k>.lin`` (k = 1..P) in ``directory``; returns the paths."""
    desc, rot, order = lin_descriptions(system)
    psi_of = np.atleast_1d(np.asarray(azimuths, dtype=float))
    a = system.state_matrix(psi_of + np.pi)
    os.makedirs(directory, exist_ok=True)
    paths = []
    for k, (az, ak) in enumerate(zip(psi_of, a), start=1):
        paths.append(write_lin_file(os.path.join(os.fspath(directory), f"{basename}.{k}.lin"), ak, desc, rot,
                                    order, system.rotor_speed, az, wind_speed=wind_speed))
    return paths
