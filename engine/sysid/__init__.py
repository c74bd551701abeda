"""System identification from time series (METHODS.md, "Partial Floquet analysis").

Simulation with excitation and free decay (:mod:`.simulate`), partial Floquet analysis (:mod:`.pfa`),
Coleman post-processing (:mod:`.cpp`), signal synthesis (:mod:`.synthesis`), moving windows
(:mod:`.moving_window`), stabilisation data (:mod:`.stabilisation`) and a CSV reader for measured
signals (:mod:`.signals_csv`).
"""
from .signals import SignalRecord
from .simulate import (EDGEWISE_PROTOCOL, FLAPWISE_PROTOCOL, Excitation, SimulationResult,
                       simulate_edgewise, simulate_flapwise, simulate_model)

__all__ = ["SignalRecord", "Excitation", "EDGEWISE_PROTOCOL", "FLAPWISE_PROTOCOL", "SimulationResult",
           "simulate_edgewise", "simulate_flapwise", "simulate_model"]
