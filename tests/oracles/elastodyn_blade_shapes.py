"""ElastoDyn's blade mode shapes (the assumed shapes of OpenFAST's linearisation of an ElastoDyn
blade), for like-for-like comparisons of the model's modes with OpenFAST's. Independent of the
engine (numpy and scipy only; the blade file is parsed here).

Source (OpenFAST repository, ``modules/elastodyn/src/ElastoDyn.f90``, ``Coeff``/``SetBladeParameters``):
ElastoDyn's blade DOFs are the amplitudes of the polynomial shapes of the blade file,
``phi(x) = sum_{i=2}^{6} c_i x^i`` (x = distance from the root / flexible blade length,
``BldFl1Sh``, ``BldFl2Sh``, ``BldEdgSh``; phi(1) = 1). Their curvature acts along the principal
axes of the section turned by the structural twist theta_s (``StrcTwst``, positive to feather), in
the blade's x (out of plane, downwind at zero pitch) and y (in plane, towards the trailing edge)
axes:

.. math::
    \\kappa_{flap} = \\phi''(r) (\\cos\\theta_s, -\\sin\\theta_s), \\qquad
    \\kappa_{edge} = \\phi''(r) (\\sin\\theta_s, \\cos\\theta_s)

(``TwistedSF(K, 1:2, L, J, 2)``), and the slopes and displacements are their integrals from the
clamped root (``TwistedSF(..., 1)``, ``TwistedSF(..., 0)``). The flap shapes thus have an in-plane
and the edge shape an out-of-plane part where the blade is twisted, fixed by the kinematics alone
(not by the stiffness coupling of a twisted beam's modes). Here the integrals are taken on a fine
grid (ElastoDyn integrates on its BldNodes elements).
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
from scipy.integrate import cumulative_trapezoid

__all__ = ["read_blade_shapes", "twisted_shapes", "hermite_dofs"]

#: ElastoDyn shape names of the model's blade coordinates flap1, edge1, flap2
SHAPE_NAMES = ("BldFl1Sh", "BldEdgSh", "BldFl2Sh")


def read_blade_shapes(path):
    """``(BlFract (n,), StrcTwst rad (n,), {name: coefficients of x^2..x^6})`` of an ElastoDyn blade file."""
    lines = Path(path).read_text().splitlines()
    head = next(i for i, ln in enumerate(lines) if ln.split()[:1] == ["BlFract"])
    rows = []
    for ln in lines[head + 2:]:
        parts = ln.split()
        try:
            rows.append([float(v) for v in parts[:3]])
        except ValueError:
            break
    table = np.array(rows)
    coef = {n: [0.0] * 5 for n in SHAPE_NAMES}
    for ln in lines:
        m = re.match(r"\s*(\S+)\s+(BldFl1Sh|BldFl2Sh|BldEdgSh)\((\d)\)", ln)
        if m:
            coef[m.group(2)][int(m.group(3)) - 2] = float(m.group(1))
    return table[:, 0], np.deg2rad(table[:, 2]), coef


def twisted_shapes(path, length: float, n_grid: int = 8001):
    """ElastoDyn's twisted shapes on a grid: ``(r (G,), {name: (displacement (G, 2), slope (G, 2))})``,
    r from the blade root (m), components (x, y) in the blade frame (module docstring)."""
    frac, twist, coef = read_blade_shapes(path)
    x = np.linspace(0.0, 1.0, n_grid)
    th = np.interp(x, frac, twist)
    r = x * length
    out = {}
    for name in SHAPE_NAMES:
        c = coef[name]
        curv = sum(c[i] * (i + 2) * (i + 1) * x ** i for i in range(5)) / length ** 2
        axis = (np.sin(th), np.cos(th)) if name == "BldEdgSh" else (np.cos(th), -np.sin(th))
        slope = np.stack([cumulative_trapezoid(curv * a, r, initial=0.0) for a in axis], axis=1)
        disp = np.stack([cumulative_trapezoid(slope[:, d], r, initial=0.0) for d in range(2)], axis=1)
        out[name] = (disp, slope)
    return r, out


def hermite_dofs(path, nodes):
    """The shapes as DOF vectors of a cubic Hermite mesh clamped at its first node: (n_free, 3),
    columns flap1, edge1, flap2, per free node ``(u_x, u_x', u_y, u_y')``, each scaled to unit tip
    displacement in its dominant direction (x for the flap shapes, y for the edge shape)."""
    nodes = np.asarray(nodes, dtype=float)
    r, shapes = twisted_shapes(path, float(nodes[-1] - nodes[0]))
    rn = nodes[1:] - nodes[0]
    cols = []
    for k, name in enumerate(SHAPE_NAMES):
        disp, slope = shapes[name]
        v = np.zeros(4 * rn.size)
        for d in range(2):
            v[2 * d::4] = np.interp(rn, r, disp[:, d])
            v[2 * d + 1::4] = np.interp(rn, r, slope[:, d])
        cols.append(v / v[-4 + (2 if name == "BldEdgSh" else 0)])
    return np.stack(cols, axis=1)
