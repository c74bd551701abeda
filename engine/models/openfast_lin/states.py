"""Interpretation of the continuous states of an OpenFAST linearisation.

OpenFAST lists, module by module, the second-order states of a module as its positions ``q`` then
their time derivatives ``q-dot`` ("Derivative Order" 2), and first-order states (e.g. AeroDyn's
dynamic-stall or inflow states) with order 1. As openfast_toolbox (``getStateOrderingIndx``) the
states are reordered to ``[q2 (all modules), q2-dot (all modules), q1]``, the order the MBC3
equations assume (Bir 2008, eq. 29).

Files from OpenFAST 2.3 and older have no "Derivative Order" column. openfast_toolbox then assumes
every state is second order; here the order is inferred from the descriptions instead: a state is
second order if some state is described as its "First time derivative of ..." (or it is one), which
gives the same result for ElastoDyn/BeamDyn-only files and keeps first-order states first order.

Blade coordinates: a state in the rotating frame whose description names a blade number
(``blade 2``, ``BD_2``, ``B2``, ... as openfast_toolbox's ``findBladeTriplets``) belongs to blade 2;
the same description with the number removed is the blade-local name shared by all blades. A
rotating state without a complete set of blades 1..B is treated as inertial, with a warning.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from engine.core.system import Coordinate, State
from engine.core.validation import InputError

__all__ = ["StateLayout", "state_layout", "strip_description"]

_DERIV_PREFIX = "First time derivative of "
# blade-number patterns in order of preference (openfast_toolbox findBladeTriplets)
_BLADE_PATTERNS = [r"[Bb]lade (\d)", r"[Bb]lade [Rr]oot (\d)", r"BD_(\d)", r"[Bb](\d)", r"[Bb]lade(\d)",
                   r"PitchBearing(\d)", r"(\d)"]
_INTERNAL_RE = re.compile(r"\s*\(internal DOF index = ([^)]*(?:\)[^)]*)?)\)")
# ElastoDyn internal DOF names -> short coordinate names
_ED_NAMES = {
    "DOF_TFA1": "tower_fa1", "DOF_TSS1": "tower_ss1", "DOF_TFA2": "tower_fa2", "DOF_TSS2": "tower_ss2",
    "DOF_Yaw": "yaw", "DOF_DrTr": "drivetrain", "DOF_GeAz": "gen_azimuth", "DOF_Teet": "teeter",
    "DOF_RFrl": "rotor_furl", "DOF_TFrl": "tail_furl", "DOF_Sg": "platform_surge",
    "DOF_Sw": "platform_sway", "DOF_Hv": "platform_heave", "DOF_R": "platform_roll",
    "DOF_P": "platform_pitch", "DOF_Y": "platform_yaw",
}
_ED_BLADE_RE = re.compile(r"DOF_(BF|BE)\(\s*\d+\s*,\s*(\d+)\s*\)")


def strip_description(desc: str) -> str:
    """Description without ElastoDyn's ``(internal DOF index = ...)`` and without the unit suffix."""
    d = _INTERNAL_RE.sub("", desc)
    if "," in d:
        d = d.rsplit(",", 1)[0]
    return d.strip()


def _module(desc: str) -> str:
    return desc.split(" ", 1)[0] if desc else ""


def _core(desc: str) -> str:
    """Description without module prefix and unit (for matching q with q-dot)."""
    d = desc.strip()
    mod = _module(d)
    if d.startswith(mod + " "):
        d = d[len(mod) + 1:]
    if "," in d:
        d = d.rsplit(",", 1)[0]
    return d.strip()


def _infer_orders(descriptions) -> list:
    """Derivative order 2 or 1 of each state from the descriptions (old formats)."""
    cores = [_core(d) for d in descriptions]
    deriv_of = {c[len(_DERIV_PREFIX):] for c in cores if c.startswith(_DERIV_PREFIX)}
    orders = []
    for c in cores:
        if c.startswith(_DERIV_PREFIX) or c in deriv_of:
            orders.append(2)
        else:
            orders.append(1)
    return orders


def _sanitize(text: str) -> str:
    s = re.sub(r"[^0-9A-Za-z]+", "_", text).strip("_").lower()
    return s or "state"


def _short_name(desc: str, blade_span) -> str:
    """Short blade-local or inertial name from a description (blade number at ``blade_span`` removed)."""
    m = _INTERNAL_RE.search(desc)
    if m:
        internal = m.group(1).strip()
        if internal in _ED_NAMES:
            return _ED_NAMES[internal]
        mb = _ED_BLADE_RE.fullmatch(internal)
        if mb:
            return ("flap" if mb.group(1) == "BF" else "edge") + mb.group(2)
    d = desc
    if blade_span is not None:
        a, b = blade_span
        d = d[:a] + d[b:]
        # "... of blade , m" -> "... , m"
        d = re.sub(r"\s*(?:\bof\s+)?(?:[Bb]lade|BD_|[Bb])\s*(?=,|\(|$)", "", d)
    d = strip_description(d)
    mod = _module(d)
    if d.startswith(mod + " ") and mod.isupper():
        d = d[len(mod) + 1:]  # module prefix ("ED", "BD", "AD") is not part of the name
    return _sanitize(d)


@dataclass(frozen=True)
class StateLayout:
    """Continuous states of a linearisation in MBC3 order ``[q2, q2-dot, q1]``.

    Attributes
    ----------
    order : ndarray of int (N,)
        ``order[k]`` is the index in the file of the k-th state of this layout.
    n_dof2, n_dof1 : int
        Number of second-order DOFs (positions; as many velocities follow) and first-order states.
    states : tuple of engine.core.system.State
        Tag of every state (blade number and shared local name, or inertial; order 0, 1 or None).
    descriptions : tuple of str
        OpenFAST descriptions in layout order.
    rotating : tuple of bool
        "Rotating Frame?" flags in layout order.
    triplets2 : ndarray of int (n2, B)
        Layout indices (0..n_dof2-1) of the blade 1..B positions of each blade-local second-order DOF.
    triplets1 : ndarray of int (n1, B)
        Layout indices of the blade 1..B members of each blade-local first-order state.
    n_blades : int
        B found in the descriptions (0 if no blade coordinates).
    warnings : tuple of str
    """

    order: np.ndarray
    n_dof2: int
    n_dof1: int
    states: tuple
    descriptions: tuple
    rotating: tuple
    triplets2: np.ndarray
    triplets1: np.ndarray
    n_blades: int
    warnings: tuple

    @property
    def n_states(self) -> int:
        return len(self.states)

    @property
    def state_names(self) -> list:
        return [s.name for s in self.states]


def _blade_number(desc: str):
    """(blade number, span of the number in desc) or (None, None)."""
    d = _INTERNAL_RE.sub(lambda m: " " * len(m.group(0)), desc)  # keep offsets, hide DOF_BF(1,1)
    for pat in _BLADE_PATTERNS:
        m = re.search(pat, d)
        if m:
            return int(m.group(1)), m.span(1)
    return None, None


def _blade_groups(indices, descriptions, rotating, warnings):
    """Group rotating states into blade sets. Returns (groups {key: {blade: idx}}, B)."""
    groups = {}
    for i in indices:
        if not rotating[i]:
            continue
        b, span = _blade_number(descriptions[i])
        if b is None:
            warnings.append(f"rotating state {descriptions[i]!r} names no blade number; treated as inertial")
            continue
        d = descriptions[i]
        key = strip_description(d[:span[0]] + "#" + d[span[1]:])
        g = groups.setdefault(key, {})
        if b in g:
            warnings.append(f"two rotating states of blade {b} with description {key!r}; treated as inertial")
            g["dup"] = True
        g[b] = i
    counts = {max(k for k in g if k != "dup") for g in groups.values() if g}
    n_blades = max(counts) if counts else 0
    complete = {}
    for key, g in groups.items():
        blades = sorted(k for k in g if k != "dup")
        if "dup" not in g and blades == list(range(1, n_blades + 1)):
            complete[key] = g
        else:
            warnings.append(f"rotating states {key!r} exist for blades {blades}, not for every blade "
                            f"1..{n_blades}; treated as inertial")
    return complete, n_blades


def state_layout(descriptions, rotating, derivative_order, source: str = "<lin>") -> StateLayout:
    """Build the :class:`StateLayout` of a file's continuous states.

    Parameters
    ----------
    descriptions, rotating, derivative_order : sequences of the ``Order of continuous states`` table
        (``derivative_order`` entries ``None`` for old files without the column).
    source : str
        File name for messages.
    """
    desc = list(descriptions)
    n = len(desc)
    warnings = []
    if n and derivative_order[0] is None:
        orders = _infer_orders(desc)
    else:
        orders = [int(o) for o in derivative_order]
        for i, o in enumerate(orders):
            if o not in (1, 2):
                raise InputError(f"{source}: continuous state {i + 1} ({desc[i]!r}) has derivative order {o}; "
                                 "expected 1 (first-order state) or 2 (second-order state)")
    # runs of (module, order): second-order runs are q then q-dot
    pos, vel, first = [], [], []
    i = 0
    while i < n:
        j = i
        while j < n and orders[j] == orders[i] and _module(desc[j]) == _module(desc[i]):
            j += 1
        if orders[i] == 2:
            m = j - i
            if m % 2:
                raise InputError(f"{source}: the {m} second-order states {i + 1}..{j} of module "
                                 f"{_module(desc[i])!r} are not positions followed by as many velocities "
                                 "(odd count)")
            half = m // 2
            for k in range(half):
                p, v = i + k, i + half + k
                cp, cv = _core(desc[p]), _core(desc[v])
                if cv.startswith(_DERIV_PREFIX) and cv[len(_DERIV_PREFIX):] != cp:
                    warnings.append(f"state {v + 1} ({desc[v]!r}) is taken as the velocity of state {p + 1} "
                                    f"({desc[p]!r}) but describes another DOF")
            pos += list(range(i, i + half))
            vel += list(range(i + half, j))
        else:
            first += list(range(i, j))
        i = j
    order = np.array(pos + vel + first, dtype=int)
    n2, n1 = len(pos), len(first)
    rot = [bool(rotating[k]) for k in order]
    dsc = [desc[k] for k in order]
    g2, b2 = _blade_groups(range(n2), dsc, rot, warnings)
    g1, b1 = _blade_groups(range(2 * n2, 2 * n2 + n1), dsc, rot, warnings)
    if b2 and b1 and b2 != b1:
        raise InputError(f"{source}: second-order blade states have {b2} blades but first-order ones {b1}")
    n_blades = b2 or b1
    # coordinates
    coord = [None] * (n2 + n1)  # index: position k (0..n2-1) or n2 + first-order k
    used = set()

    def unique(name):
        base, k = name, 2
        while name in used:
            name = f"{base}_{k}"
            k += 1
        used.add(name)
        return name

    trip2, trip1 = [], []
    for groups, offset, trip in ((g2, 0, trip2), (g1, 2 * n2, trip1)):
        for key, g in groups.items():
            idx = [g[b] for b in range(1, n_blades + 1)]
            trip.append(idx)
            b0, span = _blade_number(dsc[idx[0]])
            local = _short_name(dsc[idx[0]], span)
            while any(f"{local}_b{b}" in used for b in range(1, n_blades + 1)) or local in used:
                local = local + "_"
            for b, k in enumerate(idx, start=1):
                name = f"{local}_b{b}"
                used.add(name)
                slot = k if offset == 0 else n2 + (k - offset)
                coord[slot] = Coordinate(name, local, b)
    for slot in range(n2 + n1):
        if coord[slot] is None:
            k = slot if slot < n2 else 2 * n2 + (slot - n2)
            name = unique(_short_name(dsc[k], None))
            coord[slot] = Coordinate(name, name, None)
    states = tuple(State(c, 0) for c in coord[:n2]) + tuple(State(c, 1) for c in coord[:n2]) + \
        tuple(State(c, None) for c in coord[n2:])
    return StateLayout(order=order, n_dof2=n2, n_dof1=n1, states=states, descriptions=tuple(dsc),
                       rotating=tuple(rot), triplets2=np.array(trip2, dtype=int).reshape(len(trip2), n_blades),
                       triplets1=np.array(trip1, dtype=int).reshape(len(trip1), n_blades),
                       n_blades=n_blades, warnings=tuple(warnings))
