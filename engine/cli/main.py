"""Command line of the engine (../shared/spec/CLI.md, docs/cli.md): ``python -m engine <command> ... --json``.

The CLI only parses arguments, calls the public API and writes JSON (:mod:`engine.cli.json_output`).
Bad input prints one line on standard error and exits with code 2 (never a traceback, never
partial JSON); an internal numerical failure prints one line and exits 1.

One module per command (:data:`COMMANDS`, imported only when the command runs, so a command
imports only what it needs); each has ``run(argv) -> document``.
"""
from __future__ import annotations

import importlib
import sys

from engine.core.validation import InputError

__all__ = ["main", "COMMANDS"]

#: command -> (module with ``run(argv)``, one-line description)
COMMANDS = {
    "modes": ("engine.cli.modes", "modes at one operating point"),
    "campbell": ("engine.cli.campbell", "Campbell diagram: tracked modes over a sweep"),
    "spectrum": ("engine.cli.spectrum", "harmonic spectrum of one periodic mode shape"),
    "steady": ("engine.cli.steady", "steady state of the aeroelastic turbine (thrust, torque, power, tip deflections)"),
    "identify": ("engine.cli.identify", "identify modes from a simulated or measured free decay"),
    "map": ("engine.cli.map", "stability map: tracked modes over a grid of two model parameters"),
    "response": ("engine.cli.response", "frequency response to a harmonic input, peaks attributed to modes"),
    "lessons": ("engine.cli.lessons", "teaching scenarios: settings, published values, computed comparison"),
}

_USAGE = ("usage: python -m engine {" + ",".join(COMMANDS) + "} ... --json\n\n"
          "Modal analysis of periodic rotor systems. Commands:\n"
          + "".join(f"  {name:<10} {desc}\n" for name, (_, desc) in COMMANDS.items())
          + "\n`python -m engine <command> --help` lists the options of a command "
            "(with --model NAME: that model's options).")


def _one_line(text: str) -> None:
    print(text.replace("\n", " "), file=sys.stderr)


def main(argv=None) -> int:
    """Entry point; returns the exit code (0 ok, 2 bad input, 1 internal failure)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    from engine.cli.options import NOTES
    NOTES.clear()
    try:
        if argv and argv[0] in ("-h", "--help"):
            print(_USAGE)
            return 0
        if not argv or argv[0].startswith("-"):
            raise InputError("give a command: " + ", ".join(COMMANDS))
        command = argv[0]
        if command not in COMMANDS:
            raise InputError(f"argument command: invalid choice: {command!r} (choose from {', '.join(COMMANDS)})")
        module = importlib.import_module(COMMANDS[command][0])
        doc = module.run(argv[1:])
        from engine.cli.json_output import dumps
        text = dumps(doc)
    except InputError as exc:
        _one_line(f"error: {exc}")
        return 2
    except SystemExit as exc:  # --help of a command
        return exc.code if isinstance(exc.code, int) else 0
    except Exception as exc:  # numerical failure: still one line, no traceback, no partial JSON
        _one_line(f"internal error: {type(exc).__name__}: {exc}")
        return 1
    for text_note in NOTES:   # what the model leaves out of its input (a turbine deck's modules)
        _one_line(f"note: {text_note}")
    try:
        print(text)
        sys.stdout.flush()
    except BrokenPipeError:  # the reader went away (``| head``): no traceback
        import os
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    return 0
