"""Command line of the engine (../shared/spec/CLI.md): ``python -m engine <command> ... --json``."""
from engine.cli.main import main

__all__ = ["main"]
