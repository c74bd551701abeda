"""System identification from time series (METHODS.md, "Partial Floquet analysis").

Simulation with excitation and free decay (:mod:`.simulate`), partial Floquet analysis (:mod:`.pfa`),
Coleman post-processing (:mod:`.cpp`), signal synthesis (:mod:`.synthesis`), one entry point
``identify(record, method=...)`` (:mod:`.identify`), moving windows (:mod:`.moving_window`),
stabilisation data (:mod:`.stabilisation`), a CSV reader for measured signals
(:mod:`.signals_csv`) and the whole chain for one simulated case (:mod:`.study`, for the dashboard).

Typical use::

    sim = simulate_edgewise()                       # MODELS.md excitation protocol, free decay
    res = identify(sim.free_decay(0.5), "pfa-cpp", rank=8)
    mw = moving_window_analysis(sim.free_decay(), window_revolutions=1.0)
"""
from engine.sysid.cpp import coleman_post_process
from engine.sysid.identify import IDENTIFICATION_METHODS, IdentificationResult, IdentifiedMode, identify
from engine.sysid.moving_window import ModeTrack, MovingWindowResult, WindowEstimate, moving_window_analysis
from engine.sysid.pfa import PFAResult, partial_floquet_analysis
from engine.sysid.signals import SignalRecord
from engine.sysid.signals_csv import ColumnMapping, read_signals_csv, write_signals_csv
from engine.sysid.simulate import (EDGEWISE_PROTOCOL, FLAPWISE_PROTOCOL, Excitation, SimulationResult,
                       simulate_edgewise, simulate_flapwise, simulate_model, simulate_system)
from engine.sysid.stabilisation import StabilisationPoint, StabilisationResult, stabilisation_diagram
from engine.sysid.study import IdentificationStudy, edgewise_study
from engine.sysid.synthesis import SynthesisResult, synthesize

__all__ = ["SignalRecord", "Excitation", "EDGEWISE_PROTOCOL", "FLAPWISE_PROTOCOL", "SimulationResult",
           "simulate_edgewise", "simulate_flapwise", "simulate_model", "simulate_system", "coleman_post_process",
           "PFAResult", "partial_floquet_analysis", "SynthesisResult", "synthesize",
           "IdentifiedMode", "IdentificationResult", "identify", "IDENTIFICATION_METHODS",
           "WindowEstimate", "ModeTrack", "MovingWindowResult", "moving_window_analysis",
           "StabilisationPoint", "StabilisationResult", "stabilisation_diagram",
           "ColumnMapping", "read_signals_csv", "write_signals_csv", "IdentificationStudy", "edgewise_study"]
