"""The whole identification chain of one simulated case in one call (for the dashboard tab).

``edgewise_study(...)`` simulates the edgewise model with the MODELS.md excitation protocol
(optionally with cubic damping/stiffness and measurement noise), identifies the modes of the free
decay, computes stabilisation data and a moving-window analysis, and the linear modal reference
(Coleman analysis of the linearised model; exact for this isotropic model) to overlay. Every part is
a frozen result dataclass of its own module; the study only bundles them.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Optional, Sequence

from engine.methods.registry import analyze
from engine.modal.results import ModalResult
from engine.models import EdgewiseModel
from engine.core.validation import check_positive, require
from engine.sysid.identify import IdentificationResult, identify
from engine.sysid.moving_window import MovingWindowResult, moving_window_analysis
from engine.sysid.simulate import EDGEWISE_PROTOCOL, SimulationResult, simulate_edgewise
from engine.sysid.stabilisation import StabilisationResult, stabilisation_diagram
from engine.core.blas_threads import single_threaded_blas

__all__ = ["IdentificationStudy", "edgewise_study"]


@dataclass(frozen=True)
class IdentificationStudy:
    """Simulation, identification, stabilisation, moving window and linear reference of one case.

    Attributes
    ----------
    simulation : SimulationResult
        Excitation and free decay (``simulation.record``: all samples; ``decay_start``).
    identification : IdentificationResult
        Modes of the analysed part of the free decay; ``identification.reconstruction()`` gives the
        fitted blade and tower signals.
    stabilisation : StabilisationResult
    moving_window : MovingWindowResult or None
    reference : ModalResult
        Linear modal analysis of the model (``reference_method``) at the same rotor speed.
    settings : dict
        The arguments of the study.
    """

    simulation: SimulationResult
    identification: IdentificationResult
    stabilisation: StabilisationResult
    moving_window: Optional[MovingWindowResult]
    reference: ModalResult
    settings: dict


def _check_same_case(simulation: SimulationResult, model: EdgewiseModel, om: float, scale: float) -> None:
    p = simulation.parameters
    require(simulation.model == "edgewise", f"simulation is of model {simulation.model!r}, not edgewise")
    for name in ("g_t", "g_b", "d_t", "d_b"):
        require(p.get(name) == getattr(model, name),
                f"simulation was run with {name}={p.get(name)!r}, the study asks for {getattr(model, name)!r}")
    require(p.get("excitation_scale") == scale,
            f"simulation was run with excitation_scale={p.get('excitation_scale')!r}, the study asks for {scale!r}")
    require(abs(simulation.record.rotor_speed - om) <= 1e-12 * om,
            f"simulation was run at rotor_speed={simulation.record.rotor_speed!r} rad/s, the study asks for {om!r}")


@single_threaded_blas
def edgewise_study(*, g_t: float = 0.0, g_b: float = 0.0, d_t: float = 0.0, d_b: float = 0.0,
                   excitation_scale: float = 1.0, noise: float = 0.0, seed: int = 0,
                   rotor_speed: float = 1.0, method: str = "pfa-cpp", rank: int = 8,
                   record_revolutions: Optional[float] = None, decay_revolutions: float = 16.0,
                   window_revolutions: Optional[float] = 1.0, step_revolutions: Optional[float] = None,
                   stabilisation_ranks: Sequence[int] = tuple(range(2, 21, 2)),
                   reference_method: str = "coleman",
                   simulation: Optional[SimulationResult] = None) -> IdentificationStudy:
    """Run the identification chain on the edgewise model.

    Parameters
    ----------
    g_t, g_b, d_t, d_b : float
        Cubic damping and stiffness factors (MODELS.md section 2; 0 = linear).
    excitation_scale : float
        Factor on the protocol's f0 = [4, -1, 3, 100].
    noise, seed : float, int
        Measurement noise relative to each signal's free-decay RMS, and its seed.
    rotor_speed : float
        Omega in rad/s (default 1).
    method, rank :
        Identification method (``pfa-cpp``, ``pfa``, ``pfa-lti``) and rank.
    record_revolutions : float, optional
        Length of the free decay used for the identification and the stabilisation data (default
        all of it).
    decay_revolutions : float
        Free decay simulated (default 16).
    window_revolutions, step_revolutions : float, optional
        Moving window (None: no moving-window analysis).
    stabilisation_ranks : sequence of int
    reference_method : str
        Method of :func:`engine.analyze` for the linear reference.
    simulation : SimulationResult, optional
        Reuse a simulation of the same model and excitation (e.g. when only the noise, rank or
        window changed: the noise is re-applied with :meth:`SimulationResult.with_noise`).
    """
    model = EdgewiseModel(g_t=g_t, g_b=g_b, d_t=d_t, d_b=d_b)
    om = check_positive("rotor_speed", rotor_speed, "rad/s")
    if simulation is None:
        simulation = simulate_edgewise(model, rotor_speed=om,
                                       excitation=replace(EDGEWISE_PROTOCOL, scale=excitation_scale),
                                       decay_revolutions=decay_revolutions, noise=noise, seed=seed)
    else:
        _check_same_case(simulation, model, om, excitation_scale)
        if simulation.noise != noise or simulation.seed != seed:
            simulation = simulation.with_noise(noise, seed)
    record = simulation.free_decay(record_revolutions)
    ident = identify(record, method, rank)
    ranks = [r for r in stabilisation_ranks if r >= 1]
    stab = stabilisation_diagram(record, ranks, method=method)
    mw = None
    if window_revolutions is not None:
        mw = moving_window_analysis(simulation.free_decay(), window_revolutions, method=method, rank=rank,
                                    step_revolutions=step_revolutions)
    reference = analyze(EdgewiseModel().system(om), method=reference_method)
    settings = dict(g_t=g_t, g_b=g_b, d_t=d_t, d_b=d_b, excitation_scale=excitation_scale, noise=noise,
                    seed=seed, rotor_speed=om, method=method, rank=rank, record_revolutions=record_revolutions,
                    decay_revolutions=decay_revolutions, window_revolutions=window_revolutions,
                    step_revolutions=step_revolutions, stabilisation_ranks=list(ranks),
                    reference_method=reference_method)
    return IdentificationStudy(simulation, ident, stab, mw, reference, settings)
