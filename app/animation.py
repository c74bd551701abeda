"""Precomputed frames of an azimuth-animated mode shape (pure numpy, no plotting library).

The response of mode k in the physical coordinates, with the decay left out so the shape stays
visible, is (METHODS.md, identified periodic mode shape)

.. math:: x_i(t) = \\mathrm{Re} \\sum_j U_{j,i}\\, e^{i(\\omega_k + j\\Omega) t},

sampled at the frame times while the rotor turns (blade-1 azimuth psi = Omega t). The turbine is
drawn as lines in 3-D (x downwind, y lateral, z up; tower height 1) and projected to a front view
(y, z) and a side view (x, z). Every drawn point is ``rest + a * delta`` with the undeformed
position ``rest`` at the frame's azimuth and the deflection ``delta`` linear in the mode (small
angles), so the browser can rescale the amplitude ``a`` without asking the server.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["AnimationFrames", "AnimationLoop", "mode_frames", "coordinate_kind", "loop_revolutions", "loop_note"]

TOWER_POINTS = 8
BLADE_POINTS = 8
HUB_HEIGHT_OFFSET = 0.04  # shaft above the tower top
OVERHANG = 0.16  # hub upwind of the tower axis
VISUAL_PEAK = 0.22  # largest deflection at amplitude 1, in tower heights


def coordinate_kind(local: str, geometry: dict) -> str:
    """How the animation draws a coordinate: the model's ``geometry`` entry, else guessed from the
    name (``flap``/``edge``/``fa``/``ss``/``tilt``/``yaw``/``roll``/``drive``); '' = not drawn."""
    if local in geometry:
        return geometry[local]
    n = local.lower()
    for key, kind in (("flap", "flap"), ("edge", "edge"), ("tilt", "tilt"), ("yaw", "yaw"), ("roll", "roll"),
                      ("fore", "tower_fa"), ("_fa", "tower_fa"), ("fa_", "tower_fa"), ("side", "tower_ss"),
                      ("_ss", "tower_ss"), ("ss_", "tower_ss"), ("drive", "azimuth"), ("tors", "azimuth"),
                      ("azim", "azimuth"), ("gen", "azimuth"), ("tower", "tower_fa")):
        if key in n:
            return kind
    return ""


@dataclass(frozen=True)
class AnimationFrames:
    """Frames of one mode. Arrays of shape (F, P): undeformed and deflection coordinates of the P
    drawn points in the front (y, z) and side (x, z) views; ``segments`` are the point counts of
    the drawn lines (tower, nacelle, blade 1..B); ``psi_deg`` and ``time_s`` per frame; ``title``
    names the mode, ``note`` says in words how the loop is drawn (:func:`loop_note`)."""

    rest_front_x: np.ndarray
    rest_front_y: np.ndarray
    delta_front_x: np.ndarray
    delta_front_y: np.ndarray
    rest_side_x: np.ndarray
    rest_side_y: np.ndarray
    delta_side_x: np.ndarray
    delta_side_y: np.ndarray
    segments: tuple
    psi_deg: np.ndarray
    time_s: np.ndarray
    title: str = ""
    note: str = ""

    @property
    def n_frames(self) -> int:
        return self.psi_deg.size

    def points(self, frame: int, amplitude: float = 1.0, view: str = "front"):
        """Drawn (x, y) of one frame, shape (P,) each."""
        if view == "front":
            return (self.rest_front_x[frame] + amplitude * self.delta_front_x[frame],
                    self.rest_front_y[frame] + amplitude * self.delta_front_y[frame])
        return (self.rest_side_x[frame] + amplitude * self.delta_side_x[frame],
                self.rest_side_y[frame] + amplitude * self.delta_side_y[frame])


def _responses(result, mode, times, omega=None):
    """x_i(t) for every state i, shape (F, N) (decay left out; modal frequency ``omega`` rad/s,
    default the mode's): :meth:`engine.modal.results.Mode.time_response`."""
    return mode.time_response(times, result.rotor_speed, frequency=omega, decay=False)


@dataclass(frozen=True)
class AnimationLoop:
    """A seamless animation loop: ``revolutions`` k rotor turns during which the mode, drawn at
    ``frequency`` omega' (rad/s), completes a whole number of cycles."""

    revolutions: int
    frequency: float


def loop_revolutions(omega: float, rotor_speed: float, max_revolutions: int = 4) -> AnimationLoop:
    """Revolutions ``k`` and drawn modal frequency ``omega'`` (rad/s) of a seamless animation loop
    (:class:`AnimationLoop`), for the modal frequency ``omega`` and rotor speed Omega in rad/s.

    The response sum_j U_j e^{i(omega + j Omega) t} repeats after T = 2 pi k / Omega only if
    omega T / (2 pi) = omega k / Omega is an integer m. We take the k <= ``max_revolutions`` whose
    omega k / Omega is nearest to an integer m >= 1 and draw omega' = m Omega / k (relative change
    usually a few per cent; the rotor speed and the harmonic content are exact).
    """
    ratio = omega / rotor_speed
    best = min(range(1, max_revolutions + 1),
               key=lambda k: (abs(ratio * k - max(1, round(ratio * k))) / max(ratio * k, 1e-12), k))
    m = max(1, round(ratio * best))
    return AnimationLoop(best, m * rotor_speed / best)


def loop_note(mode_hz: float, drawn_hz: float, revolutions: int) -> str:
    """Plain words for a seamless loop (:func:`loop_revolutions`) drawn at ``drawn_hz`` instead of
    the mode's ``mode_hz``: the loop of ``revolutions`` rotor turns has to hold a whole number of
    mode cycles to repeat without a jump; "" when no change was needed."""
    change = drawn_hz / mode_hz - 1 if mode_hz > 0 else 0.0
    if abs(change) <= 1e-9:
        return ""
    turns = "1 rotor revolution" if revolutions == 1 else f"{revolutions} rotor revolutions"
    return (f"The animation runs the mode at {drawn_hz:.3f} Hz instead of {mode_hz:.3f} Hz "
            f"({abs(100 * change):.1f} % {'slower' if change < 0 else 'faster'}) so that {turns} hold a whole "
            "number of its cycles and the loop repeats without a jump; the rotor speed and the mode shape "
            "are exact.")


def mode_frames(result, index: int, system, geometry: dict | None = None, n_frames: int = 240,
                revolutions: float | None = None, rotor_radius: float = 0.6,
                proportions: dict | None = None) -> AnimationFrames:
    """Frames of mode ``index`` of ``result`` (a ModalResult of ``system``) over ``revolutions``
    rotor turns (default: a seamless loop, :func:`loop_revolutions`), or over 4 mode periods at
    standstill (seamless too).

    ``proportions``: the turbine's own drawing proportions in tower lengths (the engine model's
    ``drawing_proportions()``: ``rotor_radius``, ``shaft_height``, ``overhang``); default the
    generic picture (``rotor_radius``, shaft 0.04 above the tower top, hub 0.16 upwind)."""
    geometry = geometry or {}
    shaft_height, overhang = HUB_HEIGHT_OFFSET, OVERHANG
    if proportions:
        rotor_radius = float(proportions.get("rotor_radius", rotor_radius))
        shaft_height = float(proportions.get("shaft_height", shaft_height))
        overhang = float(proportions.get("overhang", overhang))
    mode = result.modes[index]
    om = result.rotor_speed
    omega = mode.eigenvalue.imag
    note = ""
    if om > 0:
        if revolutions is None:
            loop = loop_revolutions(max(mode.eigenvalue.imag, 1e-9), om)
            revolutions, omega = loop.revolutions, loop.frequency
            note = loop_note(mode.eigenvalue.imag / (2 * np.pi), omega / (2 * np.pi), revolutions)
        t_end = revolutions * 2 * np.pi / om
    else:
        t_end = 4 * 2 * np.pi / max(mode.eigenvalue.imag, 1e-6)
    times = np.linspace(0.0, t_end, n_frames, endpoint=False)
    x = _responses(result, mode, times, omega)  # (F, N)
    b = system.n_blades
    f = n_frames
    # generalised deflections per drawn kind
    blade = {k: np.zeros((f, b)) for k in ("flap", "edge", "azimuth")}
    support = {k: np.zeros(f) for k in ("tilt", "yaw", "roll", "tower_fa", "tower_ss", "azimuth")}
    for i, s in enumerate(system.states):
        if not s.is_position:
            continue
        kind = coordinate_kind(s.coordinate.local, geometry)
        if not kind:
            continue
        if s.coordinate.is_blade and kind in blade:
            blade[kind][:, s.coordinate.blade - 1] += x[:, i]
        elif not s.coordinate.is_blade and kind in support:
            support[kind] += x[:, i]
    psi = om * times
    psij = psi[:, None] + 2 * np.pi * np.arange(b)[None, :] / b  # (F, B)
    # --- rest geometry (F, P, 3) and deflection per unit amplitude (F, P, 3)
    s_t = np.linspace(0, 1, TOWER_POINTS)
    tower_rest = np.stack([np.zeros_like(s_t), np.zeros_like(s_t), s_t], axis=-1)
    top = np.array([0.0, 0.0, 1.0])
    hub = top + np.array([-overhang, 0.0, shaft_height])
    nacelle_rest = np.array([top + [0.10, 0, shaft_height], hub])
    r = np.linspace(0.03, 1.0, BLADE_POINTS) * rotor_radius
    e_r = np.stack([np.zeros_like(psij), np.sin(psij), -np.cos(psij)], axis=-1)  # (F, B, 3), psi=0 down
    e_t = np.stack([np.zeros_like(psij), np.cos(psij), np.sin(psij)], axis=-1)
    e_x = np.array([1.0, 0.0, 0.0])
    blade_rest = hub + r[None, None, :, None] * e_r[:, :, None, :]  # (F, B, R, 3)
    # blade deflections: flap out of plane (downwind), edge in plane, drivetrain twist in plane
    twist = blade["azimuth"] + support["azimuth"][:, None]
    blade_delta = r[None, None, :, None] * (blade["flap"][:, :, None, None] * e_x
                                          + (blade["edge"] + twist)[:, :, None, None] * e_t[:, :, None, :])
    # tower top translation (bending shape 0.5 s^2 (3 - s)) and rotations about the tower top
    shape = 0.5 * s_t ** 2 * (3 - s_t)
    trans = np.stack([support["tower_fa"], support["tower_ss"], np.zeros(f)], axis=-1)  # (F, 3)
    rot = np.stack([support["roll"], support["tilt"], support["yaw"]], axis=-1)  # small rotation vector
    tower_delta = shape[None, :, None] * trans[:, None, :]

    def rigid(points):  # (F, ..., 3) rest points above the tower top -> deflection from top motion
        arm = points - top
        shp = (f,) + (1,) * (points.ndim - 2) + (3,)
        return trans.reshape(shp) + np.cross(rot.reshape(shp), arm)

    nacelle_delta = rigid(np.broadcast_to(nacelle_rest, (f, 2, 3)))
    blade_delta = blade_delta + rigid(blade_rest)
    # flatten: tower, nacelle, blades
    rest = np.concatenate([np.broadcast_to(tower_rest, (f, TOWER_POINTS, 3)), np.broadcast_to(nacelle_rest, (f, 2, 3)),
                           blade_rest.reshape(f, b * BLADE_POINTS, 3)], axis=1)
    delta = np.concatenate([tower_delta, nacelle_delta, blade_delta.reshape(f, b * BLADE_POINTS, 3)], axis=1)
    peak = np.abs(delta).max()
    if peak > 0:
        delta = delta * (VISUAL_PEAK / peak)
    segments = (TOWER_POINTS, 2) + (BLADE_POINTS,) * b
    return AnimationFrames(
        rest_front_x=rest[..., 1], rest_front_y=rest[..., 2], delta_front_x=delta[..., 1], delta_front_y=delta[..., 2],
        rest_side_x=rest[..., 0], rest_side_y=rest[..., 2], delta_side_x=delta[..., 0], delta_side_y=delta[..., 2],
        segments=segments, psi_deg=np.degrees(psi) % 360.0, time_s=times,
        title=f"{mode.label}: {mode.frequency_hz:.3f} Hz", note=note)
