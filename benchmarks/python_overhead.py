#!/usr/bin/env python3
"""What a Python call costs over the solve itself, and what two Python threads gain.

For each solver on the bundled paper model (8 s of motion, 80 001 samples): the wall time of
Model.simulate() around the call, the solver's own solve time (Response.solve_seconds, the figure
`geardyn simulate` prints as "solve ... s (excluding I/O)"), and the difference: model loading,
coordinates, the summary and the conversion to numpy. Then two solves one after the other against
two on Python threads at once, without and with geardyn.tune_heap() (each in a fresh process: the
tuning is process-wide). Medians of --repeats runs.

Usage (after `. build/env.sh`): python3 benchmarks/python_overhead.py [--repeats 5]
"""
import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import threading
import time

import geardyn


def cpu():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def overhead(solver, repeats):
    m = geardyn.Model.bundled()
    m.simulate(solver=solver)  # warm up
    wall, solve = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = m.simulate(solver=solver)
        wall.append(time.perf_counter() - t0)
        solve.append(r.solve_seconds)
    return statistics.median(wall), statistics.median(solve), len(r)


def threads(repeats, solver, t_end):
    """Run in a child process: median (serial, two threads) wall times."""
    m = geardyn.Model.bundled()
    solve = lambda: m.simulate(solver=solver, t_end=t_end)
    solve()
    serial, parallel = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        solve()
        solve()
        serial.append(time.perf_counter() - t0)
        ts = [threading.Thread(target=solve) for _ in range(2)]
        t0 = time.perf_counter()
        for t in ts:
            t.start()
        for t in ts:
            t.join()
        parallel.append(time.perf_counter() - t0)
    return statistics.median(serial), statistics.median(parallel)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--child", choices=["plain", "tuned"])
    args = ap.parse_args()
    if args.child:
        if args.child == "tuned":
            geardyn.tune_heap()
        print(json.dumps(threads(args.repeats, "cvode", 8.0)))
        return
    print(f"CPU: {cpu()}, {os.cpu_count()} cores; Python {platform.python_version()}; geardyn {geardyn.__version__} "
          f"({geardyn._core.__file__}); medians of {args.repeats}")
    print(f"{'solver':8} {'samples':>8} {'simulate() s':>13} {'solve s':>9} {'overhead s':>11} {'overhead %':>11}")
    for solver in ["cvode", "exact", "modal", "arkode"]:
        w, s, n = overhead(solver, args.repeats)
        print(f"{solver:8} {n:8d} {w:13.4f} {s:9.4f} {w - s:11.4f} {100 * (w - s) / s:10.1f}%")
    for mode in ["plain", "tuned"]:
        out = subprocess.run([sys.executable, __file__, "--child", mode, "--repeats", str(args.repeats)],
                             capture_output=True, text=True, check=True).stdout
        serial, parallel = json.loads(out)
        print(f"two cvode solves of 8 s, {'with' if mode == 'tuned' else 'without'} tune_heap(): one after the other "
              f"{serial:.3f} s, on two threads {parallel:.3f} s: speed-up {serial / parallel:.2f}x")


if __name__ == "__main__":
    main()
