"""``campbell --dask-scheduler ADDRESS``: the sweep on a Dask cluster equals the serial one, and the
user's cluster keeps running afterwards (the CLI disconnects, it does not shut it down)."""
import json

import pytest

from engine.cli.main import main

distributed = pytest.importorskip("distributed")

pytestmark = pytest.mark.cluster


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_campbell_on_a_dask_scheduler_equals_serial(capsys):
    argv = ["campbell", "--model", "flapwise", "--method", "floquet", "--rotor-speeds", "0.5:2:4",
            "--blade-stiffness-factors", "1.1", "0.95", "0.95", "--json"]
    _, serial, _ = run(capsys, *argv)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        code, parallel, err = run(capsys, *argv, "--dask-scheduler", cluster.scheduler_address)
        assert code == 0, err
        with distributed.Client(cluster.scheduler_address, timeout=10) as client:  # still up
            assert len(client.scheduler_info()["workers"]) == 1
    assert json.loads(parallel) == json.loads(serial)


def test_workers_and_scheduler_are_exclusive(capsys):
    code, out, err = run(capsys, "campbell", "--model", "flapwise", "--rotor-speeds", "0.5:2:4", "--workers", "2",
                         "--dask-scheduler", "tcp://127.0.0.1:1", "--json")
    assert code == 2 and out == "" and "give either --workers or --dask-scheduler" in err
