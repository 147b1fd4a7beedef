"""Shared helpers of the Python tests: the CLI they compare against (its path in $GEARDYN_CLI, set
by ctest) and the bundled models. The oracle of every test is the CLI's own output for the same
model and options: its CSV (parsed with float(), exact for the shortest round-trip numbers it
writes) and its --json object."""
import csv
import json
import os
import subprocess

import pytest

import geardyn

CLI = os.environ.get("GEARDYN_CLI", "geardyn")
DATA = geardyn.data_dir()

# Keys of the JSON that differ between any two runs (wall times) or name the CLI's output files.
VOLATILE = {"solve_seconds", "seconds", "us_per_step", "wall_time_s", "wall_seconds", "points_per_second", "output",
            "events_output", "schema_version"}


def model_path(name):
    return os.path.join(DATA, name + ".toml")


def run_cli(*args, check=True):
    p = subprocess.run([CLI, *args], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"geardyn {' '.join(args)} failed ({p.returncode}): {p.stderr}")
    return p


def cli_json(*args):
    return json.loads(run_cli(*args, "--json").stdout)


def read_csv(path):
    """(header, rows of floats) of a CSV the CLI wrote."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], [[float(x) for x in r] for r in rows[1:]]


def cli_error(*args):
    """The CLI's one-line error for bad input, without its 'geardyn COMMAND: error: ' prefix."""
    p = run_cli(*args, check=False)
    assert p.returncode == 2, p
    line = p.stderr.strip()
    assert "\n" not in line
    return line.split(": error: ", 1)[1]


def stable(j):
    """A JSON object without the keys that differ between runs (VOLATILE), recursively."""
    if isinstance(j, dict):
        return {k: stable(v) for k, v in j.items() if k not in VOLATILE}
    if isinstance(j, list):
        return [stable(v) for v in j]
    return j


@pytest.fixture
def paper():
    return geardyn.Model.bundled("paper2022")
