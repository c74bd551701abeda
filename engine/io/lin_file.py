"""Reader for OpenFAST linearisation files (``*.lin``).

OpenFAST writes one text file per linearisation time (azimuth). A file holds a header
(``Rotor Speed:`` in rad/s, ``Azimuth:`` in rad, ``Wind Speed:`` in m/s, the numbers of states,
inputs and outputs), one table per variable kind (``Order of continuous states:``, ``Order of
continuous state derivatives:``, ``Order of inputs:``, ``Order of outputs:``) and the matrices of

.. math:: \\dot x = A x + B u, \\qquad y = C x + D u,

each introduced by a line ``A: n x m``. Each table row is
``index  operating-point  rotating-frame-flag  [derivative-order]  description``; the
``Derivative Order`` column is absent in files from OpenFAST 2.3 and older, and an operating point
may be an orientation triple ``a, b, c`` (the first value is kept).

Fortran writes ``****`` when a number does not fit its field, and drops the ``E`` of exponents with
three digits (``1.234+100``). The second form is read as the number it is; ``****`` fields are an
error unless the caller gives ``overflow_value`` to substitute (as openfast_toolbox's ``starSub``).

Every problem raises :class:`engine.core.validation.InputError` naming the file and the line.
This module only reads; interpretation of the states (blade triplets, derivative order, multi-blade
transformation) is in :mod:`engine.models.openfast_lin.lin_set`.
"""
from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from engine.core.limits import MAX_TEXT_FILE_BYTES
from engine.core.validation import InputError
from engine.io.text_file import read_text

__all__ = ["VariableTable", "LinFile", "read_lin_file", "parse_lin_text", "MAX_LIN_FILE_BYTES"]

#: refuse files larger than this (a 1000-state file with inputs and outputs is ~30 MB)
MAX_LIN_FILE_BYTES = MAX_TEXT_FILE_BYTES

_HEADER_KEYS = {
    "Simulation time": "simulation_time",
    "Rotor Speed": "rotor_speed",
    "Azimuth": "azimuth",
    "Wind Speed": "wind_speed",
    "Number of continuous states": "n_states",
    "Number of discrete states": "n_discrete_states",
    "Number of constraint states": "n_constraint_states",
    "Number of inputs": "n_inputs",
    "Number of outputs": "n_outputs",
    "Jacobians included in this file?": "jacobians",
}
_TABLES = {
    "Order of continuous states:": ("states", "n_states"),
    "Order of continuous state derivatives:": ("state_derivatives", "n_states"),
    "Order of discrete states:": ("discrete_states", "n_discrete_states"),
    "Order of constraint states:": ("constraint_states", "n_constraint_states"),
    "Order of inputs:": ("inputs", "n_inputs"),
    "Order of outputs:": ("outputs", "n_outputs"),
}
_MATRIX_RE = re.compile(r"^\s*([A-Za-z][A-Za-z0-9_]*)\s*:\s*(\d+)\s*x\s*(\d+)\s*$")
# row of a variable table: index, operating point(s), T/F, [derivative order], description
_ROW_RE = re.compile(r"^\s*(\d+)\s+(\S+(?:\s*,\s*\S+)*)\s+([TF])\s+(.*)$")
# Fortran real without 'E' for three-digit exponents: 1.234+100, -5.6-123
_FORTRAN_EXP_RE = re.compile(r"^([+-]?(?:\d+\.?\d*|\.\d+))([+-]\d{3,})$")


@dataclass(frozen=True)
class VariableTable:
    """One ``Order of ...`` table of a .lin file.

    Attributes
    ----------
    operating_point : ndarray (n,)
        Operating-point value of each variable (first component of an orientation triple; NaN for
        an overflow field ``****``), in the unit of the description.
    rotating : tuple of bool
        The "Rotating Frame?" flag.
    derivative_order : tuple of int or None
        The "Derivative Order" column (2: second-order state, 1: first-order state, 0: algebraic
        input/output); ``None`` entries when the file has no such column (OpenFAST <= 2.3).
    descriptions : tuple of str
    """

    operating_point: np.ndarray
    rotating: tuple
    derivative_order: tuple
    descriptions: tuple

    def __len__(self) -> int:
        return len(self.descriptions)


@dataclass(frozen=True)
class LinFile:
    """Contents of one OpenFAST linearisation file.

    Attributes
    ----------
    path : str
        File name as given (used in messages).
    simulation_time : float
        Linearisation time, s (NaN if absent).
    rotor_speed : float
        Rotor speed from the header, rad/s (NaN if absent).
    azimuth : float
        Azimuth of blade 1 from the header, rad, reduced to [0, 2 pi) (NaN if absent). OpenFAST's
        azimuth is zero with blade 1 pointing up.
    wind_speed : float
        Hub-height wind speed from the header, m/s (NaN if absent, e.g. OpenFAST 2.3 files).
    has_derivative_order : bool
        Whether the tables have the "Derivative Order" column (OpenFAST >= 2.4 format).
    states, state_derivatives, inputs, outputs : VariableTable or None
    A, B, C, D : ndarray or None
        State-space matrices (``A`` n_x x n_x in 1/s for first-order states, ...).
    matrices : dict
        Every matrix found, by name (includes A..D and Jacobians such as ``dUdu`` if present).
    """

    path: str
    simulation_time: float
    rotor_speed: float
    azimuth: float
    wind_speed: float
    n_states: int
    n_inputs: int
    n_outputs: int
    has_derivative_order: bool
    states: Optional[VariableTable]
    state_derivatives: Optional[VariableTable]
    inputs: Optional[VariableTable]
    outputs: Optional[VariableTable]
    matrices: dict = field(default_factory=dict)

    @property
    def A(self) -> Optional[np.ndarray]:
        return self.matrices.get("A")

    @property
    def B(self) -> Optional[np.ndarray]:
        return self.matrices.get("B")

    @property
    def C(self) -> Optional[np.ndarray]:
        return self.matrices.get("C")

    @property
    def D(self) -> Optional[np.ndarray]:
        return self.matrices.get("D")


def read_lin_file(path, overflow_value: Optional[float] = None) -> LinFile:
    """Read one OpenFAST ``.lin`` file.

    Parameters
    ----------
    path : str or os.PathLike
    overflow_value : float, optional
        Value substituted for Fortran overflow fields ``****`` in the matrices. By default such a
        field is an error (its true value is unknown).
    """
    name = os.fspath(path)
    text = read_text(name, "linearisation file", MAX_LIN_FILE_BYTES)
    return parse_lin_text(text, name, overflow_value=overflow_value)


def _to_float(token: str, overflow_value):
    """One Fortran real: regular, exponent without 'E', or '****' overflow (None if not allowed)."""
    try:
        return float(token)
    except ValueError:
        pass
    m = _FORTRAN_EXP_RE.match(token)
    if m:
        return float(f"{m.group(1)}E{m.group(2)}")
    if token and set(token) == {"*"}:
        return overflow_value if overflow_value is not None else _OVERFLOW
    raise ValueError(token)


_OVERFLOW = object()


class _Reader:
    """Line cursor with error messages naming file and 1-based line number."""

    def __init__(self, text: str, name: str):
        self.lines = text.splitlines()
        self.name = name
        self.i = 0

    def error(self, message: str, line: Optional[int] = None) -> InputError:
        ln = (self.i if line is None else line) + 1
        return InputError(f"{self.name}, line {ln}: {message}")

    def eof(self) -> bool:
        return self.i >= len(self.lines)

    def next(self, what: str) -> str:
        if self.eof():
            raise InputError(f"{self.name}: file ends after line {len(self.lines)} while reading {what} "
                             "(truncated file?)")
        line = self.lines[self.i]
        self.i += 1
        return line


def _parse_header_value(reader: _Reader, key: str, raw: str, line_no: int):
    attr = _HEADER_KEYS[key]
    tok = raw.split()
    if attr == "jacobians":
        return attr, bool(tok) and tok[0].lower().startswith(("y", "t"))
    if not tok:
        raise reader.error(f"no value after {key!r}", line_no)
    if attr.startswith("n_"):
        try:
            v = int(tok[0])
        except ValueError:
            raise reader.error(f"{key!r} must be a whole number, got {tok[0]!r}", line_no) from None
        if v < 0:
            raise reader.error(f"{key!r} must be >= 0, got {v}", line_no)
        return attr, v
    try:
        v = _to_float(tok[0], None)
    except ValueError:
        raise reader.error(f"{key!r} must be a number, got {tok[0]!r}", line_no) from None
    if v is _OVERFLOW or not math.isfinite(v):
        raise reader.error(f"{key!r} must be a finite number, got {tok[0]!r}", line_no)
    return attr, v


def _parse_table(reader: _Reader, title: str, n: int) -> tuple:
    columns = reader.next(f"the column header of {title!r}")
    has_order = "Derivative Order" in columns
    if "Description" not in columns:
        raise reader.error(f"expected the column header of {title!r} (with 'Description'), got "
                           f"{columns.strip()[:60]!r}", reader.i - 1)
    reader.next(f"the separator line of {title!r}")
    op = []  # grown row by row: the header's count is not trusted with an allocation
    rot, order, desc = [], [], []
    for k in range(n):
        line = reader.next(f"row {k + 1} of {n} of {title!r}")
        m = _ROW_RE.match(line)
        if not line.strip() or line.strip().startswith("Order of"):
            raise reader.error(f"{title!r} has only {k} rows, but the header says {n}", reader.i - 1)
        if not m:
            raise reader.error(f"row {k + 1} of {title!r} is not 'index operating-point T/F "
                               f"{'derivative-order ' if has_order else ''}description': {line.strip()[:80]!r}",
                               reader.i - 1)
        if int(m.group(1)) != k + 1:
            raise reader.error(f"row {k + 1} of {title!r} has index {m.group(1)} (expected {k + 1}); "
                               "the table is shorter than the header says?", reader.i - 1)
        first = m.group(2).split(",")[0].strip()
        try:
            v = _to_float(first, None)
        except ValueError:
            raise reader.error(f"operating point of row {k + 1} of {title!r} is not a number: {first!r}",
                               reader.i - 1) from None
        op.append(np.nan if v is _OVERFLOW else v)
        rot.append(m.group(3) == "T")
        rest = m.group(4)
        if has_order:
            parts = rest.split(None, 1)
            try:
                order.append(int(parts[0]))
            except (ValueError, IndexError):
                raise reader.error(f"derivative order of row {k + 1} of {title!r} must be a whole number, "
                                   f"got {parts[0] if parts else ''!r}", reader.i - 1) from None
            rest = parts[1] if len(parts) > 1 else ""
        else:
            order.append(None)
        desc.append(rest.strip())
    return VariableTable(np.array(op, dtype=float), tuple(rot), tuple(order), tuple(desc)), has_order


def _parse_matrix(reader: _Reader, name: str, rows: int, cols: int, overflow_value) -> np.ndarray:
    start = reader.i
    block = []
    for r in range(rows):
        block.append(reader.next(f"row {r + 1} of {rows} of matrix {name} ({rows} x {cols})"))
    tokens = " ".join(block).split()
    if len(tokens) == rows * cols:
        try:  # fast path: plain numbers
            values = np.array(tokens, dtype=float)
            if np.all(np.isfinite(values)):
                return values.reshape(rows, cols)
        except ValueError:
            pass
    # slow path: find the offending line (before allocating), handle Fortran forms
    for r, line in enumerate(block):
        k = len(line.split())
        if k != cols:
            raise reader.error(f"row {r + 1} of matrix {name} has {k} values, expected {cols} "
                               f"({name}: {rows} x {cols})", start + r)
    out = np.empty((rows, cols))
    for r, line in enumerate(block):
        toks = line.split()
        for c, t in enumerate(toks):
            try:
                v = _to_float(t, overflow_value)
            except ValueError:
                raise reader.error(f"matrix {name}, row {r + 1}, column {c + 1}: {t!r} is not a number",
                                   start + r) from None
            if v is _OVERFLOW:
                raise reader.error(f"matrix {name}, row {r + 1}, column {c + 1}: Fortran overflow field "
                                   f"{t!r} (value too large for OpenFAST's output format); pass "
                                   "overflow_value to substitute a value", start + r)
            if not math.isfinite(v):
                raise reader.error(f"matrix {name}, row {r + 1}, column {c + 1}: non-finite value {t!r}",
                                   start + r)
            out[r, c] = v
    return out


def parse_lin_text(text: str, name: str = "<lin>", overflow_value: Optional[float] = None) -> LinFile:
    """Parse the text of a ``.lin`` file (see :func:`read_lin_file`); ``name`` is used in messages."""
    if overflow_value is not None:
        overflow_value = float(overflow_value)
    reader = _Reader(text, name)
    head = {"simulation_time": math.nan, "rotor_speed": math.nan, "azimuth": math.nan,
            "wind_speed": math.nan, "n_discrete_states": 0, "n_constraint_states": 0}
    tables, matrices = {}, {}
    has_order = None
    saw_header = False
    while not reader.eof():
        line = reader.next("the file")
        s = line.strip()
        if not s:
            continue
        m = _MATRIX_RE.match(line)
        if m:
            mname, r, c = m.group(1), int(m.group(2)), int(m.group(3))
            if mname in matrices:
                raise reader.error(f"matrix {mname} appears twice", reader.i - 1)
            matrices[mname] = _parse_matrix(reader, mname, r, c, overflow_value)
            continue
        if s in _TABLES:
            key, count_attr = _TABLES[s]
            if count_attr not in head:
                raise reader.error(f"table {s!r} before the header line 'Number of ...' that gives its size",
                                   reader.i - 1)
            if key in tables:
                raise reader.error(f"table {s!r} appears twice", reader.i - 1)
            tables[key], ho = _parse_table(reader, s, head[count_attr])
            if key in ("states", "state_derivatives"):
                has_order = ho if has_order is None else (has_order and ho)
            continue
        hit = False
        for key in _HEADER_KEYS:
            if s.startswith(key + ":") or (key.endswith("?") and s.startswith(key)):
                raw = s[len(key):].lstrip(":")
                attr, val = _parse_header_value(reader, key, raw, reader.i - 1)
                head[attr] = val
                saw_header = True
                hit = True
                break
        if not hit and matrices:
            raise reader.error(f"unexpected text after the matrices: {s[:60]!r} (expected 'NAME: rows x cols')",
                               reader.i - 1)
    if not saw_header or "n_states" not in head:
        raise InputError(f"{name}: not an OpenFAST linearisation file (no 'Number of continuous states:' "
                         "header line)")
    for attr in ("n_inputs", "n_outputs"):
        head.setdefault(attr, 0)
    nx, nu, ny = head["n_states"], head["n_inputs"], head["n_outputs"]
    expected = {"states": nx, "state_derivatives": nx, "inputs": nu, "outputs": ny}
    for key, n in expected.items():
        if n > 0 and key not in tables:
            raise InputError(f"{name}: header says {n} {key.replace('_', ' ')} but the file has no "
                             f"'Order of {'continuous ' if 'state' in key else ''}{key.replace('_', ' ')}:' table")
    shapes = {"A": (nx, nx), "B": (nx, nu), "C": (ny, nx), "D": (ny, nu)}
    if nx > 0 and "A" not in matrices:
        raise InputError(f"{name}: no state matrix 'A: {nx} x {nx}' found (truncated file?)")
    for mname, shape in shapes.items():
        if mname in matrices and matrices[mname].shape != shape:
            raise InputError(f"{name}: matrix {mname} is {matrices[mname].shape[0]} x "
                             f"{matrices[mname].shape[1]}, but the header (states {nx}, inputs {nu}, "
                             f"outputs {ny}) requires {shape[0]} x {shape[1]}")
    az = head["azimuth"]
    if math.isfinite(az):
        az = float(np.mod(az, 2 * np.pi))
    return LinFile(path=name, simulation_time=head["simulation_time"], rotor_speed=head["rotor_speed"],
                   azimuth=az, wind_speed=head["wind_speed"], n_states=nx, n_inputs=nu, n_outputs=ny,
                   has_derivative_order=bool(has_order), states=tables.get("states"),
                   state_derivatives=tables.get("state_derivatives"), inputs=tables.get("inputs"),
                   outputs=tables.get("outputs"), matrices=matrices)
