"""Hostile and careless input on the command line: every case is refused with exit code 2 and one
line on stderr naming what was wrong (or the limit that was hit), before memory is allocated or
long work started; no numpy warnings reach stderr; garbage files are not reported as success.

The inputs are small (a few kB of fixture files, short records), so each case finishes quickly.
"""
import json
import re
from pathlib import Path

import numpy as np
import pytest

from engine.cli.main import main
from engine.sysid import write_signals_csv
from sysid_cases import linear_edgewise

ROOT = Path(__file__).resolve().parents[2]
LIN_DIR = ROOT / "engine" / "data" / "openfast-lin"
STANDSTILL = LIN_DIR / "Standstill.1.lin"
ROTATING = LIN_DIR / "5MW_Land_Lin_Rotating" / "Main.1.lin"
CSV_COLUMNS = ["--blades", "theta_1", "theta_2", "theta_3", "--tower", "tower"]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """Hostile fixture files: .lin files with a huge state count, 1e308 in A, a negative rotor
    speed; CSV files in UTF-16, binary, and a good one."""
    d = tmp_path_factory.mktemp("hostile")
    text = STANDSTILL.read_text()
    (d / "huge.1.lin").write_text(re.sub(r"(Number of continuous states:\s+)28", r"\g<1>999999999999", text))
    lines = text.splitlines()
    i = next(k for k, line in enumerate(lines) if re.match(r"^\s*A:\s*28\s*x\s*28", line))
    row = lines[i + 16].split()  # a stiffness row: d(velocity)/d(position)
    row[0] = "1.0E+308"
    lines[i + 16] = "  ".join(row)
    (d / "big.1.lin").write_text("\n".join(lines) + "\n")
    rot = ROTATING.read_text()
    speed = re.search(r"Rotor Speed:\s*(\S+)", rot)
    (d / "neg.1.lin").write_text(rot.replace(speed.group(0), "Rotor Speed:  -" + speed.group(1)))
    write_signals_csv(d / "ok.csv", linear_edgewise().free_decay(0.5))
    (d / "utf16.csv").write_bytes((d / "ok.csv").read_text().encode("utf-16"))
    (d / "binary.csv").write_bytes(bytes(range(256)) * 20)
    return d


def run(capsys, argv):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


#: (id, argv with {d} for the fixture directory, words the message must contain)
CASES = [
    # resource exhaustion: refused before allocating or computing
    ("n-steps-2^30", "modes --model flapwise --method floquet --rotor-speed 1.4 --n-steps 1073741824",
     ["n_steps", "<= 131072"]),
    ("lin-dev-zero", "modes --lin /dev/zero --method mbc-average", ["/dev/zero", "not a text file"]),
    ("csv-dev-zero", "identify --csv /dev/zero {csv} --rotor-speed 1", ["CSV file", "/dev/zero", "not a text file"]),
    ("lin-1e12-states", "modes --lin {d}/huge.1.lin --method mbc-average",
     ["huge.1.lin", "has only 28 rows", "999999999999"]),
    ("hill-100-harmonics-turbine", "modes --model turbine --operating-point 11.4 --method hill --harmonics 100",
     ["n_harmonics=100", "hypermatrix of size", "limit of 3000"]),
    ("campbell-10000-hill-points",
     "campbell --model flapwise --method hill --harmonics 20 --blade-stiffness-factors 1.1 0.95 0.95 "
     "--rotor-speeds 0.5:3:10000", ["sweep of 10000 points", "estimated", "limit of 30 min"]),
    ("decay-revs-1e5", "identify --model edgewise --decay-revs 100000", ["--decay-revs", "limit of 1000"]),
    ("samples-per-rev-1e5", "identify --model edgewise --samples-per-rev 100000",
     ["--samples-per-rev", "[4, 4096]"]),
    ("stabilisation-1e20", "identify --model edgewise --decay-revs 1 --stabilisation 100000000000000000000",
     ["--stabilisation MAXRANK", "[2, 400]"]),
    ("stabilisation-above-record", "identify --model edgewise --decay-revs 0.2 --record 0.1 --stabilisation 400",
     ["rank 400 too large for the record"]),
    ("excitation-frequency-1e308", "identify --model turbine --operating-point 11.4 --excitation-frequency 1e308",
     ["excitation frequency", "Nyquist"]),
    ("workers-1e5", "campbell --model flapwise --method coleman --rotor-speeds 0.5:3:3 --workers 100000",
     ["--workers", "4 per CPU"]),
    # wrong exit codes before: internal errors
    ("rotor-speed-1e300", "modes --model flapwise --method floquet --rotor-speed 1e300", ["rotor_speed", "[0, 50]"]),
    ("window-1e308", "identify --model edgewise --decay-revs 1 --window 1e308",
     ["window_revolutions", "longer than the record"]),
    ("step-1e-300", "identify --model edgewise --decay-revs 2 --samples-per-rev 4096 --window 0.5 --step 1e-300",
     ["step_revolutions", "windows", "limit of 5000"]),
    ("csv-utf16", "identify --csv {d}/utf16.csv {csv} --rotor-speed 1", ["utf16.csv", "not a text file", "UTF-16"]),
    ("csv-binary", "identify --csv {d}/binary.csv {csv} --rotor-speed 1", ["binary.csv", "not a text file"]),
    ("rotor-speed-column-azimuth", "identify --csv {d}/ok.csv {csv} --rotor-speed-column azimuth",
     ["samples per revolution", "rotor speed"]),
    ("max-harmonic-negative", "spectrum --model edgewise --method floquet --mode 1 --max-harmonic -1",
     ["--max-harmonic", ">= 0"]),
    ("nonlinear-damping-negative", "identify --model edgewise --decay-revs 1 --nonlinear-damping -1 -1",
     ["simulated response diverges", "unstable"]),
    # garbage reported as success before
    ("lin-1e308-in-A", "modes --lin {d}/big.1.lin --method mbc-average",
     ["big.1.lin", "matrix A, row 16, column 1", "beyond any physical rate"]),
    ("lin-negative-rotor-speed", "modes --lin {d}/neg.1.lin --method mbc-average",
     ["neg.1.lin", "-0.9425 rad/s", "negative"]),
]


@pytest.mark.parametrize("argv, words", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_refused_with_exit_2_and_one_line(capsys, files, argv, words):
    args = argv.format(d=files, csv=" ".join(CSV_COLUMNS)).split() + ["--json"]
    code, out, err = run(capsys, args)
    assert code == 2, err
    assert out == ""
    assert err.count("\n") == 1 and err.startswith("error: "), err
    for w in words:
        assert w in err, (w, err)


def test_no_numpy_warnings_at_zero_wind(capsys, recwarn):
    """A spinning rotor in still air: a physical result (the rotor is driven: negative torque and
    power, drag thrust) and nothing printed on stderr (no RuntimeWarning of a division by zero)."""
    code, out, err = run(capsys, "steady --model turbine --wind-speed 0 --rpm 9.13 --pitch 0 --json".split())
    assert code == 0 and err == ""
    assert not [w for w in recwarn if issubclass(w.category, RuntimeWarning)]
    doc = json.loads(out)
    assert doc["torque"] < 0 and doc["power"] < 0 and doc["thrust"] > 0
    assert np.isclose(doc["power"], doc["torque"] * 9.13 * 2 * np.pi / 60, rtol=1e-9)


def test_unbroken_pipe_gives_no_traceback(tmp_path):
    """``python -m engine ... | head -c 10``: the reader closing early is not an internal error."""
    import subprocess
    import sys
    cmd = (f"{sys.executable} -m engine modes --model flapwise --method coleman --rotor-speed 1.4 --json "
           "| head -c 10")
    proc = subprocess.run(["bash", "-c", cmd], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.stdout == '{"model": ' and "Traceback" not in proc.stderr
