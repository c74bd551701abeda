"""The README's examples work: the Python API block runs, and every command of the command-line
block exits 0 with a JSON document."""
import glob
import json
import re
import shlex
from pathlib import Path

import pytest

from engine.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def _blocks(language: str) -> list:
    return re.findall(rf"```{language}\n(.*?)```", README, flags=re.S)


def test_python_api_example_runs(capsys):
    (code,) = [b for b in _blocks("python")]
    namespace = {}
    exec(compile(code, "README.md", "exec"), namespace)
    out = capsys.readouterr().out
    result, sweep = namespace["result"], namespace["sweep"]
    assert result.isotropic is False and "False" in out.splitlines()[len(result.modes)]
    assert len(result.modes) == 5 and "1st BW flap" in out
    assert len(sweep.rotor_speeds) == 3 and len(sweep.labels) == 5


COMMANDS = [line.split("-m engine", 1)[1].split() for block in _blocks("bash") for line in block.splitlines()
            if "-m engine " in line]


def test_readme_lists_commands():
    assert {argv[0] for argv in COMMANDS} == {"modes", "campbell", "spectrum", "steady", "identify", "map", "response"}


@pytest.mark.parametrize("argv", COMMANDS, ids=[" ".join(a[:3]) + f" #{i}" for i, a in enumerate(COMMANDS)])
def test_readme_command_runs(argv, capsys, monkeypatch):
    monkeypatch.chdir(ROOT)
    expanded = [p for a in argv for p in (sorted(glob.glob(a)) if "*" in a else [a])]
    code = main(expanded)
    out, err = capsys.readouterr()
    assert code == 0, f"{shlex.join(expanded)}: {err}"
    doc = json.loads(out)
    assert {"modes", "thrust", "harmonics"} & set(doc)
