#!/usr/bin/env python3
"""geardyn benchmarks: the shooting cost table (bench_periodic's JSON, median of repetitions).

One row per case and method: median wall time of one Newton iteration (P and its monodromy over one
period), the monodromy error against the reference (shooting_problem.hpp), the solver's steps over
all solves of the iteration, and the time relative to the exact propagator (single, double) or to
CVODES at the same rtol (fourier: no exact propagator)."""
import argparse
import json
import sys


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("json", help="bench_periodic --benchmark_out (JSON)")
    a = ap.parse_args()
    with open(a.json) as f:
        doc = json.load(f)
    scale = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}
    rows = {}
    for b in doc["benchmarks"]:
        if b.get("aggregate_name", "median") != "median":
            continue
        rows[b["run_name"]] = b
    ctx = doc["context"]
    print("## Shooting: cost of one Newton iteration (`bench_periodic`)")
    print()
    print(f"Host: {ctx.get('num_cpus')} × {ctx.get('mhz_per_cpu')} MHz, load {ctx.get('load_avg')}; median of "
          f"{next(iter(rows.values())).get('repetitions', 1)} repetitions. Kahraman–Singh pair (shooting_problem.hpp).")
    print()
    print("| case | method | µs per iteration | monodromy error | steps | × reference method |")
    print("|---|---|---:|---:|---:|---:|")
    curves = {k: v for k, v in rows.items() if k.startswith("frc_continuation/")}
    rows = {k: v for k, v in rows.items() if k not in curves}
    for name, b in rows.items():
        case, method = name.split("/", 1)
        us = b["real_time"] * scale[b["time_unit"]]
        base = f"{case}/exact" if f"{case}/exact" in rows else name.replace("cvode_fd", "cvodes")
        ref = rows.get(base)
        ratio = us / (ref["real_time"] * scale[ref["time_unit"]]) if ref else float("nan")
        print(f"| {case} | {method} | {us:.0f} | {b['monodromy_error']:.1e} | {b['steps']:.0f} | {ratio:.1f} |")
    if curves:
        print()
        print("## Frequency-response curve by continuation (`frc_continuation`)")
        print()
        print("Ω/ω_n = 0.5 … 1.5 (1067.6 … 3203 Hz), N = 50, one thread; target ≤ 2 s with folds refined to 1e-8.")
        print()
        print("| torque amplitude | s (median) | points | branches | folds | largest fold refinement / f |")
        print("|---|---:|---:|---:|---:|---:|")
        for name, b in curves.items():
            s_ = b["real_time"] * scale[b["time_unit"]] * 1e-6
            print(f"| {name.split('=', 1)[1].replace('/real_time', '')} | {s_:.3f} | {b['points']:.0f} | {b['branches']:.0f} | {b['folds']:.0f} | "
                  f"{b['fold_refinement_rel']:.1e} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
