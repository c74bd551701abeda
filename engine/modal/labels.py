"""Mode labels: the component a mode is named for and its ordinal, in the model's vocabulary.

How a model names its modes is a :class:`Labelling` the model provides (``model.labelling()``) and
:func:`engine.methods.registry.analyze` applies (``labelling=``); the periodic system itself holds
no labelling configuration. Without one, modes are named ``1st BW flap``, ``2nd yaw``, ...

Components. A blade-local coordinate q (the same on every blade) contributes, when the rotor
turns, its symmetric, backward- and forward-whirling amplitudes ``q:S``, ``q:BW``, ``q:FW``
(:attr:`engine.modal.results.Mode.amplitudes`); an inertial coordinate (tower, nacelle,
drivetrain) its magnitude ``tilt``. At standstill whirl has no meaning (nothing turns): the two
cyclic modes of a blade coordinate are standing patterns fixed in space, named as the field does
from the multi-blade coordinates of the mode's mean shape (a_0 collective, a_1 cosine-cyclic, b_1
sine-cyclic; blade azimuth zero vertical in every model of the engine): ``q:collective``; for an
out-of-plane (flap) coordinate ``q:tilt`` (a_1: the blades up and down flap against each other,
a moment about the horizontal axis) and ``q:yaw`` (b_1: the horizontal blades, a moment about the
vertical axis); for an in-plane (edge) coordinate ``q:horizontal`` (a_1: the vertical blades move
sideways, the rotor centre horizontally) and ``q:vertical`` (b_1); otherwise ``q:cosine-cyclic``
and ``q:sine-cyclic``.

Which component names a mode. Every component's kinetic-energy share ``m |A|^2`` (``B m |A|^2``
for a blade component, ``m`` the generalised mass of the coordinate) normalised over the mode
(:attr:`Mode.label_shares`). Modes are matched one-to-one to components by the assignment that
maximises the product of the shares (scipy's ``linear_sum_assignment`` on ``-log share``), so
two modes dominated by the same coordinate (e.g. the drivetrain and a collective edge mode) are
named for the two coordinates they are most made of, instead of "drivetrain" twice. Where the
greedy choice (each mode its largest share) is already one-to-one the assignment is that choice.
A mode left without a component of at least :data:`MIN_SHARE` keeps its largest one and an
ordinal count (``2nd yaw``). A label still shared by several modes gets the next component the
modes are made of; a classifier's modes (the turbine's aerodynamic lag modes) are told apart by the
first-order states they move: ``aero lag with stall separation, section 12 BW``.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, replace
from typing import Callable, Optional

import numpy as np
from scipy.optimize import linear_sum_assignment

__all__ = ["Labelling", "label_modes", "default_label", "dominant_component", "ordinal", "MIN_SHARE",
           "standstill_words", "standstill_groups", "label_shares", "component_label", "coordinate_label",
           "state_label", "coordinate_words", "label_family",
           "track_labels", "TRACK_LABEL_SHARE"]

#: smallest fraction of a track's points carrying a label for the one-to-one track naming
TRACK_LABEL_SHARE = 0.25
#: smallest kinetic-energy share (of 1) of a component that names a mode in the one-to-one assignment
MIN_SHARE = 0.05

_OUT_OF_PLANE = ("flap", "out_of_plane", "oop")
_IN_PLANE = ("edge", "lag", "lead_lag", "in_plane", "ip")


def standstill_words(local: str) -> tuple:
    """Names of the cosine- and sine-cyclic patterns of blade coordinate ``local`` at standstill:
    ``("tilt", "yaw")`` for a flap coordinate, ``("horizontal", "vertical")`` for an edge
    coordinate, ``("cosine-cyclic", "sine-cyclic")`` otherwise (see the module docstring)."""
    stem = local.rstrip("0123456789").lower()
    if stem.startswith(_OUT_OF_PLANE):
        return "tilt", "yaw"
    if stem.startswith(_IN_PLANE):
        return "horizontal", "vertical"
    return "cosine-cyclic", "sine-cyclic"


@dataclass(frozen=True)
class Labelling:
    """How a model labels its modes.

    labeler : callable, optional
        ``(component, count) -> label`` in the model's own vocabulary, e.g. ``("flap1:BW", 1) ->
        "1st flap BW"``; default :func:`default_label`.
    weights : dict, optional
        Generalised mass per local coordinate name (kg, kg m^2, ...): the components' shares are
        kinetic-energy shares ``m |amplitude|^2`` (``B m`` for a blade component), independent of
        the coordinates' units. Default: the system's own
        (:meth:`engine.core.system.PeriodicSystem.kinetic_weights`, from M when it has one).
    classifier : callable, optional
        ``Mode -> label or None``: a fixed label for modes outside the usual vocabulary (e.g.
        ``"aero lag"`` for dynamic-stall state modes), left out of the others' assignment.
    standstill : bool, optional
        Name the cyclic blade modes as standing patterns (tilt/yaw, vertical/horizontal) instead
        of by whirl; default: when the system's rotor speed is 0.
    """

    labeler: Optional[Callable] = None
    weights: Optional[dict] = None
    classifier: Optional[Callable] = None
    standstill: Optional[bool] = None

    def label(self, modes, system) -> list:
        """``modes`` (sorted by frequency) labelled for ``system`` (a PeriodicSystem)."""
        weights = self.weights if self.weights is not None else system.kinetic_weights()
        still = (system.rotor_speed == 0) if self.standstill is None else self.standstill
        groups = standstill_groups(system) if still else None
        first = first_order_groups(system) if self.classifier is not None else None
        return label_modes(modes, self.labeler, weights, self.classifier, system.n_blades, groups, first)


def standstill_groups(system) -> Optional[dict]:
    """Blade-local position coordinate -> state indices of its multi-blade components (a_0, a_1,
    b_1, ...) in a mode's multi-blade spectrum; None for fewer than three blades (no cyclic pair)."""
    if system.n_blades < 3:
        return None
    from engine.core.coleman import ColemanTransform
    groups = {}
    for idx in ColemanTransform(system).blade_groups:
        s = system.states[int(idx[0])]
        if s.is_position:
            groups[s.coordinate.local] = np.asarray(idx)
    return groups


def first_order_groups(system) -> Optional[dict]:
    """The genuinely first-order states of ``system`` (e.g. dynamic-stall states; ``order`` None):
    ``{"blade": {local: multi-blade indices (a_0, a_1, b_1, ...)}, "inertial": {name: index}}``,
    None without any."""
    if not any(s.order is None for s in system.states):
        return None
    from engine.core.coleman import ColemanTransform
    blade = {}
    if system.n_blades >= 3:
        for idx in ColemanTransform(system).blade_groups:
            s = system.states[int(idx[0])]
            if s.order is None:
                blade[s.coordinate.local] = np.asarray(idx)
    inertial = {s.coordinate.name: i for i, s in enumerate(system.states)
                if s.order is None and not s.coordinate.is_blade}
    return {"blade": blade, "inertial": inertial}


def _first_order_shares(mode, groups: dict, n_blades: int) -> dict:
    """Shares (summing to 1) of the first-order states in the mode's mean multi-blade shape: the
    symmetric, backward and forward whirl of each blade group (B |A|^2) and each inertial state
    (|z|^2); for naming modes of those states (an aerodynamic lag mode and the blade section
    whose stall state it moves)."""
    from engine.modal.whirl import whirl_amplitudes
    z0 = mode.mean_shape(multiblade=True)
    energy = {}
    for q, idx in groups["blade"].items():
        w = whirl_amplitudes(z0[idx[0]], z0[idx[1]], z0[idx[2]])
        for key, a in ((":S", w.symmetric), (":BW", w.backward), (":FW", w.forward)):
            energy[q + key] = n_blades * a * a
    for name, i in groups["inertial"].items():
        energy[name] = float(abs(z0[i]) ** 2)
    total = sum(energy.values())
    return {k: float(e / total) for k, e in energy.items()} if total > 0 else {}


def ordinal(n: int) -> str:
    """1st, 2nd, 3rd, 4th, ..., 11th, 12th, 13th, ..., 21st, 22nd."""
    suffix = "th" if 11 <= n % 100 <= 13 else {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")
    return f"{n}{suffix}"


def dominant_component(amplitudes: dict) -> str:
    """Key of the largest amplitude (``flap:BW``, ``tilt``...). Where backward and forward whirl
    are equal (a standing, non-whirling blade motion) it is ``flap:BW/FW``."""
    if not amplitudes:
        return ""
    key = max(amplitudes, key=amplitudes.get)
    if key.endswith((":BW", ":FW")):
        q = key.rsplit(":", 1)[0]
        bw, fw = amplitudes.get(q + ":BW", 0.0), amplitudes.get(q + ":FW", 0.0)
        if abs(bw - fw) <= 1e-6 * max(bw, fw):
            return q + ":BW/FW"
    return key


_WHIRL = ("S", "BW", "FW", "BW/FW", "alt")


def default_label(component: str, count: int) -> str:
    """``flap:BW`` -> ``1st BW flap``; ``tilt`` -> ``1st tilt``; at standstill ``flap:tilt`` ->
    ``1st flap tilt``, ``flap:collective`` -> ``1st flap collective``."""
    if ":" in component:
        q, word = component.split(":", 1)
        return f"{ordinal(count)} {word} {q}" if word in _WHIRL else f"{ordinal(count)} {q} {word}"
    return f"{ordinal(count)} {component}"


# coordinate names in words (OpenFAST's coordinate names, engine.models.openfast_lin.states)
_INERTIAL = {
    "drivetrain": "drivetrain", "gen_azimuth": "generator azimuth", "yaw": "nacelle yaw",
    "teeter": "teeter", "rotor_furl": "rotor furl", "tail_furl": "tail furl",
    "platform_surge": "platform surge", "platform_sway": "platform sway", "platform_heave": "platform heave",
    "platform_roll": "platform roll", "platform_pitch": "platform pitch", "platform_yaw": "platform yaw",
    # the turbine's unit point forces (engine.sysid.model_response)
    "tower_top_fa": "tower-top force FA", "tower_top_ss": "tower-top force SS",
}
#: names with a number that is not an ordinal: (pattern, words with {n})
_INDEXED = [(re.compile(r"^f_s(\d+)$"), "stall separation, section {n}"),          # Oye state of a blade section
            (re.compile(r"^tip_flap_(\d+)$"), "tip flap force, blade {n}"),
            (re.compile(r"^tip_edge_(\d+)$"), "tip edge force, blade {n}")]
_NUMBERED = [(re.compile(r"^flap(\d+)$"), "flap"), (re.compile(r"^edge(\d+)$"), "edge"),
             (re.compile(r"^tower_fa(\d+)$"), "tower FA"), (re.compile(r"^tower_ss(\d+)$"), "tower SS")]


def coordinate_label(name: str) -> str:
    """``flap1`` -> ``1st flap``, ``tower_ss2`` -> ``2nd tower SS``, ``drivetrain`` -> ``drivetrain``,
    ``f_s04`` -> ``stall separation, section 4``, ``tip_flap_2`` -> ``tip flap force, blade 2``;
    unknown names are returned with underscores as spaces."""
    for pat, word in _NUMBERED:
        m = pat.match(name)
        if m:
            return f"{ordinal(int(m.group(1)))} {word}"
    for pat, words in _INDEXED:
        m = pat.match(name)
        if m:
            return words.format(n=int(m.group(1)))
    return _INERTIAL.get(name, name.replace("_", " "))


def component_label(component: str) -> str:
    """A component in words for tables and hover: ``flap1:BW`` -> ``1st flap BW``, ``tower_fa1``
    -> ``1st tower FA``, ``flap:tilt`` -> ``flap tilt``, ``yaw`` -> ``nacelle yaw``."""
    if ":" in component:
        q, word = component.split(":", 1)
        return f"{coordinate_label(q)} {word}"
    return coordinate_label(component)


def state_label(name: str, local: str = "", blade: Optional[int] = None, n_blades: int = 3) -> str:
    """A position coordinate in words: a multi-blade state ``flap1:a0`` -> ``1st flap collective``,
    ``flap1:a1`` -> ``1st flap cosine-cyclic``, ``flap1:b1`` -> ``1st flap sine-cyclic`` (``a_B/2``
    of an even rotor: ``differential``); a blade state (``local``, ``blade``) -> ``1st flap, blade
    2``; an inertial one -> ``1st tower FA``, ``nacelle yaw``."""
    if blade is not None:
        return f"{coordinate_label(local or name)}, blade {blade}"
    if ":" in name:
        q, comp = name.split(":", 1)
        comp = comp.removesuffix("_dot")
        n = int(comp[1:]) if comp[1:].isdigit() else -1
        if comp == "a0":
            word = "collective"
        elif n_blades % 2 == 0 and comp == f"a{n_blades // 2}":
            word = "differential"
        elif n >= 1:
            word = ("cosine" if comp[0] == "a" else "sine") + "-cyclic" + (f" {n}" if n > 1 else "")
        else:
            word = comp
        return f"{coordinate_label(q)} {word}"
    return coordinate_label(local or name)


def coordinate_words(system) -> dict:
    """Every state of ``system`` (a PeriodicSystem) and, for three or more blades, every
    multi-blade state, name -> words (:func:`state_label`; a velocity state adds ``rate``):
    ``theta_1`` -> ``flap, blade 1``, ``flap:a1`` -> ``flap cosine-cyclic``, ``tilt_dot`` ->
    ``tilt rate``; a first-order state in its own words (``stall separation, section 4, blade 1``)."""
    b = system.n_blades
    names = system.state_names
    mb = None
    if b >= 3:
        from engine.core.coleman import ColemanTransform
        mb = ColemanTransform(system).state_names
    out = {}
    for i, s in enumerate(system.states):
        c = s.coordinate
        rate = " rate" if s.order == 1 else ""
        out[names[i]] = state_label(c.name, c.local, c.blade, b) + rate
        if mb is not None and c.is_blade:
            out[mb[i]] = state_label(mb[i], n_blades=b) + rate
    return out


def _standstill_amplitudes(mode, groups: dict, amplitudes: dict) -> dict:
    """Collective and cyclic amplitudes |a_0|, |a_1| / sqrt 2, |b_1| / sqrt 2 of every blade
    coordinate (the 1/sqrt 2 gives a cyclic pattern the kinetic energy of the whirl amplitudes it
    replaces: sum over three blades of (a_1 cos psi_j)^2 = 3/2 a_1^2), inertial ones unchanged."""
    z0 = mode.mean_shape(multiblade=True)
    out = {k: v for k, v in amplitudes.items() if ":" not in k}
    for q, idx in groups.items():
        cos_word, sin_word = standstill_words(q)
        out[f"{q}:collective"] = float(abs(z0[idx[0]]))
        out[f"{q}:{cos_word}"] = float(abs(z0[idx[1]]) / np.sqrt(2))
        out[f"{q}:{sin_word}"] = float(abs(z0[idx[2]]) / np.sqrt(2))
    return out


def label_shares(mode, weights: Optional[dict] = None, n_blades: int = 3, groups: Optional[dict] = None) -> dict:
    """Kinetic-energy share (summing to 1) of every component of ``mode`` (see the module
    docstring); the amplitudes' squares when no ``weights``; standstill components with ``groups``
    (:func:`standstill_groups`)."""
    amps = _standstill_amplitudes(mode, groups, mode.amplitudes) if groups else mode.amplitudes
    energy = {k: (weights.get(k.split(":", 1)[0], 1.0) if weights else 1.0) * (n_blades if ":" in k else 1.0) * v * v
              for k, v in amps.items()}
    total = sum(energy.values())
    return {k: (float(e / total) if total > 0 else 0.0) for k, e in energy.items()}


def label_family(label: str) -> str:
    """The label without the disambiguation :func:`label_modes` adds to a label several modes
    share: ``aero lag with 1st tower SS`` -> ``aero lag`` (to hide or select a class of modes)."""
    return label.split(" with ", 1)[0].split(", ", 1)[0]


def _assign(shares: list) -> list:
    """Component of every mode: the one-to-one assignment maximising the product of the shares;
    a mode without an assigned share of at least MIN_SHARE keeps its largest."""
    comps = sorted(set().union(*shares)) if shares else []
    out = [max(s, key=s.get) if s else "" for s in shares]
    if not comps:
        return out
    s = np.array([[sh.get(c, 0.0) for c in comps] for sh in shares])
    rows, cols = linear_sum_assignment(-np.log(np.maximum(s, 1e-300)))
    for r, c in zip(rows, cols):
        if s[r, c] >= MIN_SHARE:
            out[r] = comps[c]
    return out


def _make_unique(labels: list, shares: list, components: list) -> list:
    """Labels shared by several modes get `` with <next component>``: in order of frequency, each
    mode's largest share among its components other than the one it is named for and those the
    group's lower modes took already; ``, lower`` / ``, upper`` (or ``, 2nd of 3``) in order of
    frequency where nothing tells them apart."""
    out = list(labels)
    for label in sorted({x for x in labels if labels.count(x) > 1}):
        members = [i for i, x in enumerate(labels) if x == label]
        taken = set()
        for i in members:
            ranked = sorted((c for c in shares[i] if c != components[i] and c not in taken and shares[i][c] > 0),
                            key=lambda c: -shares[i][c])
            if ranked:
                taken.add(ranked[0])
                out[i] = f"{label} with {component_label(ranked[0])}"
    for label in sorted({x for x in out if out.count(x) > 1}):
        members = [i for i, x in enumerate(out) if x == label]
        for n, i in enumerate(members, start=1):
            where = ("lower", "upper")[n - 1] if len(members) == 2 else f"{ordinal(n)} of {len(members)}"
            out[i] = f"{label}, {where}"
    return out


def label_modes(modes, labeler=None, weights=None, classifier=None, n_blades: int = 3,
                standstill: Optional[dict] = None, first_order: Optional[dict] = None) -> list:
    """Label modes (sorted by frequency) by the component each is matched to (module docstring),
    counting a component named several times in order of frequency ("2nd yaw").

    ``labeler(component, count)`` may override the wording (a model's own vocabulary).
    ``weights`` (local name -> generalised mass) makes the shares kinetic-energy shares.
    ``classifier(mode)`` may return a fixed label for non-structural modes, which are then left
    out of the assignment. ``standstill`` (:func:`standstill_groups` of the system) names the
    cyclic blade modes as standing patterns. ``first_order`` (:func:`first_order_groups`): a
    classified mode's shares are those of the first-order states it moves (``aero lag with stall
    separation, section 12 BW``). The shares are kept in ``Mode.label_shares``. Never two modes
    one label.
    """
    labeler = labeler or default_label
    modes = list(modes)
    shares = [label_shares(m, weights, n_blades, standstill) for m in modes]
    fixed = [classifier(m) if classifier is not None else None for m in modes]
    if first_order:
        for i, f in enumerate(fixed):
            own = _first_order_shares(modes[i], first_order, n_blades) if f else {}
            if own:
                shares[i] = own
    free = [i for i, f in enumerate(fixed) if not f]
    components = [max(s, key=s.get) if s else "" for s in shares]
    for i, c in zip(free, _assign([shares[i] for i in free])):
        components[i] = c
    counts = {}
    labels = []
    for i in range(len(modes)):
        if fixed[i]:
            labels.append(fixed[i])
            continue
        counts[components[i]] = counts.get(components[i], 0) + 1
        labels.append(labeler(components[i], counts[components[i]]))
    named_for = [c if not fixed[i] else "" for i, c in enumerate(components)]
    labels = _make_unique(labels, shares, named_for)
    return [replace(m, label=lab, label_shares=sh) for m, lab, sh in zip(modes, labels, shares)]


def track_labels(names: list) -> list:
    """One label per tracked mode (Campbell track, stability-map track) from the labels its points
    carry (``names[t]``: list of str): the one-to-one assignment of tracks to labels maximising
    the number of points that agree (scipy's ``linear_sum_assignment``), where the label is on at
    least :data:`TRACK_LABEL_SHARE` of the track's points; else the track's most frequent label.
    Where every track has a different most frequent label that is the choice. A label still
    shared by several tracks gets ``, lower`` / ``, upper`` (``, 2nd of 3``) in track order."""
    from collections import Counter
    counts = [Counter(n for n in ns if n) for ns in names]
    out = [c.most_common(1)[0][0] if c else "" for c in counts]
    labs = sorted(set().union(*counts)) if counts else []
    if labs:
        c = np.array([[cnt.get(lab, 0) for lab in labs] for cnt in counts], dtype=float)
        rows, cols = linear_sum_assignment(-c)
        for r, k in zip(rows, cols):
            total = sum(counts[r].values())
            if total and c[r, k] >= TRACK_LABEL_SHARE * total:
                out[r] = labs[k]
    for label in sorted({x for x in out if x and out.count(x) > 1}):
        members = [i for i, x in enumerate(out) if x == label]
        for n, i in enumerate(members, start=1):
            where = ("lower", "upper")[n - 1] if len(members) == 2 else f"{ordinal(n)} of {len(members)}"
            out[i] = f"{label}, {where}"
    return out
