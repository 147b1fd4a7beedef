"""Model.simulate against `geardyn simulate` (CSV, --json, --events) and the model basics."""
import threading
import time

import numpy as np
import pytest

import geardyn
from conftest import cli_error, cli_json, model_path, read_csv, run_cli, stable

SOLVERS = ["cvode", "exact", "modal", "arkode"]


@pytest.mark.parametrize("solver", SOLVERS)
def test_columns_equal_the_cli_csv_for_every_solver(tmp_path, paper, solver):
    out = tmp_path / "cli.csv"
    run_cli("simulate", "--solver", solver, "--t-end", "0.3", "--out", str(out))
    r = paper.simulate(solver=solver, t_end=0.3)
    header, rows = read_csv(out)
    assert r.columns == header
    assert np.array_equal(r.table, np.array(rows))  # bit for bit: the CSV holds round-trip numbers
    assert np.array_equal(r["mesh_force_main_N"], np.array(rows)[:, header.index("mesh_force_main_N")])
    mine = tmp_path / "py.csv"
    r.to_csv(mine)
    assert mine.read_bytes() == out.read_bytes()


@pytest.mark.parametrize("solver", ["cvode", "exact"])
def test_report_equals_the_cli_json(paper, solver):
    j = cli_json("simulate", "--solver", solver, "--t-end", "0.3")
    r = paper.simulate(solver=solver, t_end=0.3)
    assert stable(r.report) == stable(j)
    assert r.summary == j["summary"] and r.statistics == j["statistics"]
    assert r.solve_seconds > 0 and r.solver == solver


def test_events_equal_the_cli_event_log(tmp_path):
    path = model_path("gear_pair_backlash")
    ev = tmp_path / "events.csv"
    out = tmp_path / "r.csv"
    run_cli("simulate", path, "--out", str(out), "--events", str(ev))
    r = geardyn.Model.from_file(path).simulate()
    lines = ev.read_text().splitlines()
    assert len(r.events) == len(lines) - 1 > 10
    header = lines[0].split(",")
    for e, line in zip(r.events, lines[1:]):
        assert list(e) == header
        assert [str(e[k]) if isinstance(e[k], str) else e[k] for k in header] == [
            float(x) if k in ("t_s", "x_m", "xdot_m_s") else (x if k == "element" else int(x))
            for k, x in zip(header, line.split(","))]
    mine = tmp_path / "py_events.csv"
    r.events_to_csv(mine)
    assert mine.read_bytes() == ev.read_bytes()
    assert r.statistics["events"] == len([e for e in r.events if not e["graze"]])


def test_set_equals_cli_set(tmp_path):
    out = tmp_path / "cli.csv"
    sets = [("mesh.main.damping_ratio", 0.1), ("shaft.*.damping_ratio", "0.02"), ("shaft.I.diameter", "15 mm")]
    args = []
    for k, v in sets:
        args += ["--set", f"{k}={v}"]
    run_cli("simulate", "--solver", "exact", "--t-end", "0.2", "--out", str(out), *args)
    m = geardyn.Model.bundled()
    for k, v in sets:
        assert m.set(k, v) is m
    _, rows = read_csv(out)
    assert np.array_equal(m.simulate(solver="exact", t_end=0.2).table, np.array(rows))
    assert m.overrides == [f"{k}={v}" for k, v in sets]


def test_copy_is_independent(paper):
    c = paper.copy().set("mesh.main.damping_ratio", 0.2)
    assert paper.overrides == [] and c.overrides == ["mesh.main.damping_ratio=0.2"]
    a = paper.simulate(solver="exact", t_end=0.1)
    b = c.simulate(solver="exact", t_end=0.1)
    assert not np.array_equal(a["mesh_force_main_N"], b["mesh_force_main_N"])


def test_from_string_equals_from_file():
    path = model_path("paper2022")
    with open(path) as f:
        text = f.read()
    a = geardyn.Model.from_string(text, path).simulate(solver="exact", t_end=0.1)
    b = geardyn.Model.from_file(path).simulate(solver="exact", t_end=0.1)
    assert np.array_equal(a.table, b.table) and a.report["model"] == b.report["model"]


@pytest.mark.parametrize("python_call, cli_args", [
    (lambda m: m.set("mesh.main.damping_ratio", -1), ["--set", "mesh.main.damping_ratio=-1"]),
    (lambda m: m.set("mesh.main.nonsense", 1), ["--set", "mesh.main.nonsense=1"]),
    (lambda m: m.set("shaft.I.diameter", "15 kg"), ["--set", "shaft.I.diameter=15 kg"]),
    (lambda m: m.set("mesh.main.damping_ratio", ""), ["--set", "mesh.main.damping_ratio="]),
    (lambda m: m.simulate(t_end=-1), ["--t-end", "-1"]),
    (lambda m: m.simulate(dt="0.1 kg"), ["--dt", "0.1 kg"]),
    (lambda m: m.simulate(rtol=1e-20), ["--rtol", "1e-20"]),
    (lambda m: m.simulate(solver="euler"), ["--solver", "euler"]),
    (lambda m: m.simulate(method="rk4"), ["--method", "rk4"]),
])
def test_bad_input_raises_the_cli_message(paper, python_call, cli_args):
    message = cli_error("simulate", *cli_args)
    with pytest.raises(geardyn.InputError) as e:
        python_call(paper)
    assert str(e.value) == message
    assert isinstance(e.value, ValueError)


def test_bad_files_raise_the_cli_message(tmp_path):
    missing = str(tmp_path / "missing.toml")
    with pytest.raises(ValueError) as e:
        geardyn.Model.from_file(missing)
    assert str(e.value) == cli_error("simulate", missing)
    bad = tmp_path / "bad.toml"
    bad.write_text(open(model_path("paper2022")).read().replace("damping_ratio", "damping_rate", 1))
    with pytest.raises(ValueError) as e:
        geardyn.Model.from_file(bad)
    assert str(e.value) == cli_error("simulate", str(bad))
    with pytest.raises(ValueError) as e:
        geardyn.Model.from_string("[model\nname = 1", "inline.toml")
    assert str(e.value).startswith("inline.toml")


def test_a_failed_model_change_leaves_the_model_unchanged(paper):
    with pytest.raises(ValueError):
        paper.set("mesh.main.damping_ratio", float("nan"))
    assert paper.overrides == []
    with pytest.raises(TypeError):
        paper.set("mesh.main.damping_ratio", [1, 2])


def test_solver_failure_raises_runtime_error(paper):
    # Two CVODE steps cannot reach t_end: the CLI reports it as a solver failure (exit status 1).
    p = run_cli("simulate", "--t-end", "0.5", "--set", "simulation.max_steps=2", check=False)
    assert p.returncode == 1, p.stderr
    with pytest.raises(geardyn.SolverError) as e:
        paper.copy().set("simulation.max_steps", 2).simulate(t_end=0.5)
    assert isinstance(e.value, RuntimeError)
    assert str(e.value) == p.stderr.strip().split(": solver failed: ", 1)[1]


def test_the_gil_is_released_during_a_solve(paper):
    # While another thread solves, this one keeps running Python code.
    done = threading.Event()
    t = threading.Thread(target=lambda: (paper.simulate(solver="cvode", t_end=2.0), done.set()))
    ticks = 0
    t.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    t.join()
    assert ticks > 50


def test_two_threads_give_the_serial_results(paper):
    # Correctness only: two solves started together on two threads each give the serial response
    # bit for bit. The speed-up is a benchmark's figure (benchmarks/python_overhead.py), never
    # asserted: it depends on what else the machine runs. That the solve releases the GIL is
    # test_the_gil_is_released_during_a_solve's (timestamps around the two calls cannot show it:
    # each thread stamps its start in the Python part of simulate(), before the solve).
    solve = lambda: paper.simulate(solver="cvode", t_end=3.0)
    serial = solve().table
    results = [None, None]
    barrier = threading.Barrier(2)

    def run(i):
        barrier.wait()
        results[i] = solve().table

    threads = [threading.Thread(target=run, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for r in results:
        assert np.array_equal(r, serial)
