"""Command line of the engine (../shared/spec/CLI.md): ``python -m engine <command> ... --json``.

One module per command (``modes``, ``campbell``, ``spectrum``, ``steady``, ``identify``), dispatched
by :mod:`engine.cli.main`; model options generated from the model declarations
(:mod:`engine.cli.options`); one JSON serialiser (:mod:`engine.cli.json_output`).
"""
from engine.cli.main import main

__all__ = ["main"]
