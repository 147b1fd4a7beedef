"""Model.sweep against `geardyn sweep`: the CSV byte for byte, the typed rows, the --json object."""
import csv
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import geardyn
from conftest import cli_error, cli_json, model_path, run_cli, stable

PARAMS = ["shaft.*.damping_ratio=0.005:0.007:3", "mesh.main.damping_ratio=0.03:0.17:4"]


def cli_args(params):
    out = []
    for p in params:
        out += ["--param", p]
    return out


def test_a_sweep_equals_the_cli_sweep(tmp_path):
    out = tmp_path / "cli.csv"
    j = cli_json("sweep", *cli_args(PARAMS), "--set", "shaft.I.diameter=15 mm", "--out", str(out))
    s = geardyn.Model.bundled().set("shaft.I.diameter", "15 mm").sweep(PARAMS, threads=2)
    assert s.csv == out.read_text()
    assert stable(s.report) == stable({**j, "model": s.report["model"]})
    assert s.report["model"] == model_path("paper2022") and j["model"].endswith("paper2022.toml")
    with open(out, newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(s) == len(rows) == 12
    for mine, theirs in zip(s.rows, rows):
        assert list(mine) == list(theirs)
        for k, v in theirs.items():
            assert mine[k] == (int(v) if k == "point" else v if k in ("status", "message") else float(v) if v else mine[k])
    a = s.array()
    assert a.dtype.names == tuple(s.columns) and a["point"].tolist() == list(range(12))
    assert np.array_equal(s["peak_mesh_force_main_N"], [float(r["peak_mesh_force_main_N"]) for r in rows])
    mine = tmp_path / "py.csv"
    s.to_csv(mine)
    assert mine.read_bytes() == out.read_bytes()


def test_dict_params_damping_models_and_solvers_equal_the_cli():
    p = run_cli("sweep", "--param", "mesh.main.damping_ratio=0.05,0.1", "--damping-model", "elements,classical",
                "--solver", "exact,modal,cvode", "--set", "simulation.t_end=0.5")
    s = geardyn.Model.bundled().set("simulation.t_end", 0.5).sweep(
        {"mesh.main.damping_ratio": [0.05, 0.1]}, damping_models=["elements", "classical"], solvers="exact,modal,cvode")
    assert s.csv == p.stdout
    assert s.array()["damping.model"].tolist() == ["elements", "elements", "classical", "classical"]


def test_shards_and_journal_equal_the_cli(tmp_path):
    p = run_cli("sweep", *cli_args(PARAMS), "--shard", "1/3")
    journal = tmp_path / "j.journal"
    s = geardyn.Model.bundled().sweep(PARAMS, shard="1/3", journal=journal)
    assert s.csv == p.stdout and s.report["shard"] == "1/3" and len(s) == 4
    again = geardyn.Model.bundled().sweep(PARAMS, shard="1/3", journal=journal)
    assert again.report["points_resumed"] == 4 and again.csv == s.csv


@pytest.mark.parametrize("kwargs, cli", [
    (dict(params=["mesh.main.damping_ratio=0.1:0.2:0"]), ["--param", "mesh.main.damping_ratio=0.1:0.2:0"]),
    (dict(params=PARAMS, points="p.csv"), [*cli_args(PARAMS), "--points", "p.csv"]),
    (dict(params=PARAMS, damping_models=""), [*cli_args(PARAMS), "--damping-model", ""]),
    (dict(params=["mesh.main.nothing=1,2"]), ["--param", "mesh.main.nothing=1,2"]),
    (dict(params=PARAMS, shard="3/3"), [*cli_args(PARAMS), "--shard", "3/3"]),
    (dict(params=PARAMS, solvers="exact,euler"), [*cli_args(PARAMS), "--solver", "exact,euler"]),
    (dict(), []),
])
def test_bad_sweeps_raise_the_cli_message(kwargs, cli):
    with pytest.raises(geardyn.InputError) as e:
        geardyn.Model.bundled().sweep(**kwargs)
    assert str(e.value) == cli_error("sweep", *cli)


def test_merge_of_python_shards_equals_the_cli_merge_and_one_sweep(tmp_path):
    whole = geardyn.Model.bundled().sweep(PARAMS)
    paths = []
    for i in range(3):
        p = tmp_path / f"shard_{i}.csv"
        geardyn.Model.bundled().sweep(PARAMS, shard=f"{i}/3").to_csv(p)
        paths.append(str(p))
    merged = geardyn.merge(paths)
    out = tmp_path / "merged.csv"
    run_cli("merge", str(out), *paths)
    assert merged.csv == out.read_text() == whole.csv
    with pytest.raises(geardyn.InputError) as e:
        geardyn.merge(paths[:2])
    assert str(e.value) == cli_error("merge", str(out), *paths[:2])


def test_progress_is_reported_and_an_exception_from_it_stops_the_sweep(tmp_path):
    calls = []
    s = geardyn.Model.bundled().sweep(PARAMS, threads=1, progress=lambda done, total: calls.append((done, total)))
    assert calls and calls[-1] == (12, 12) and all(t == 12 for _, t in calls) and len(s) == 12

    class Stop(Exception):
        pass

    def stop(done, total):
        if done >= 1:
            raise Stop()

    journal = tmp_path / "j.journal"
    short = geardyn.Model.bundled().set("simulation.t_end", "0.3 s")  # CVODE points of ~30 ms
    with pytest.raises(Stop):
        short.sweep(PARAMS, threads=1, journal=journal, solvers="exact,modal,cvode", progress=stop)
    again = short.sweep(PARAMS, threads=1, journal=journal, solvers="exact,modal,cvode")
    assert 1 <= again.report["points_resumed"] < 12  # stopped early, the finished points kept
    assert again.csv == short.sweep(PARAMS, solvers="exact,modal,cvode").csv


def test_ctrl_c_stops_a_sweep_from_python():
    # A sweep of CVODE points (~1 s each) in a child interpreter, SIGINT after it started: it raises
    # KeyboardInterrupt once the points in progress are done, long before the 40 points would be.
    script = ("import geardyn, sys; print('started', flush=True); "
              "geardyn.Model.bundled().sweep(['mesh.main.damping_ratio=0.03:0.17:40'], solvers='cvode', threads=1)")
    child = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             env={**os.environ})
    assert child.stdout.readline().strip() == "started"
    time.sleep(0.5)
    t0 = time.perf_counter()
    child.send_signal(signal.SIGINT)
    _, err = child.communicate(timeout=60)
    assert "KeyboardInterrupt" in err and child.returncode != 0
    assert time.perf_counter() - t0 < 10
