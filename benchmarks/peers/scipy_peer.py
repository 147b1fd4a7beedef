#!/usr/bin/env python3
"""External peer: scipy.integrate.solve_ivp (BDF, Radau, LSODA) on geardyn's default scenario.

Two formulations of the same linear drivetrain, M θ'' + C θ' + K θ = u(t):

  absolute  what a user writes first: state [θ, θ'] (absolute rotor angles, rad, and speeds),
            f = [θ', M⁻¹(u − C θ' − K θ)], scalar rtol/atol. The mesh force is computed from the
            absolute angles, F = k·(g·θ) + c·(g·θ'), where θ grows to ~1e4 rad while g·θ ~ 1e-5 m:
            the cancellation trap of geardyn's coordinates.hpp.
  modal     what an expert writes: geardyn's scaled modal coordinates x = [q, q'],
            f = [q', −Λ q − Ĉ q' + B u], per-state atol (geardyn's CVODE weights), mesh force from
            the elastic coordinates only, F = k·(G·q) + c·(G·q').

Both get the analytic constant Jacobian and are restarted at every load breakpoint (no jump inside a
step), with outputs on geardyn's grid (t_eval). Errors are relative, against geardyn's exact
solver: max|ΔF| / max|F_exact| and max|Δω| / max|ω_exact|, as geardyn's own benchmarks report.

Input: the directory written by `work_precision --export-peer DIR` (problem.json, reference.bin).
Output: CSV rows like work_precision's, owner "scipy".
"""
import argparse
import csv
import json
import os
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp
import scipy


class Budget(Exception):
    pass


def load(dirname):
    with open(os.path.join(dirname, "problem.json")) as f:
        p = json.load(f)
    n = p["n"]
    nm = len(p["meshes"])
    ref = np.fromfile(os.path.join(dirname, "reference.bin"), dtype=np.float64).reshape(p["samples"], 1 + nm + n)
    return p, ref


def build(p, formulation):
    n = p["n"]
    Z, I = np.zeros((n, n)), np.eye(n)
    if formulation == "absolute":
        M, C, K = (np.array(p[k]) for k in ("M", "C", "K"))
        Minv = np.linalg.inv(M)
        A = np.block([[Z, I], [-Minv @ K, -Minv @ C]])
        Bu = Minv
        Psi = np.array(p["Psi"])
        x0m = np.array(p["x0_modal"])
        y0 = np.concatenate([Psi @ x0m[:n], Psi @ x0m[n:]])
        rows = [np.concatenate([m["k"] * np.array(m["g"]), m["c"] * np.array(m["g"])]) for m in p["meshes"]]
        W = np.hstack([Z, I])  # ω = θ'
        weights = None
    else:
        Lam, Chat, B = np.array(p["Lambda"]), np.array(p["Chat"]), np.array(p["B"])
        A = np.block([[Z, I], [-np.diag(Lam), -Chat]])
        Bu = B
        y0 = np.array(p["x0_modal"])
        rows = [np.concatenate([m["k"] * np.array(m["G"]), m["c"] * np.array(m["G"])]) for m in p["meshes"]]
        Psi = np.array(p["Psi"])
        W = np.hstack([Z, Psi])  # ω = Ψ q'
        weights = np.array(p["atol_weights_modal"])
    return A, Bu, y0, np.array(rows), W, weights


def run(p, ref, formulation, method, rtol, atol, budget_s):
    n = p["n"]
    A, Bu, y0, Fmap, W, weights = build(p, formulation)
    grid = ref[:, 0]
    bounds = p["bounds"]
    segs = p["segments"]
    atol_v = atol if weights is None else atol * weights
    Y = np.empty((len(grid), 2 * n))
    y = y0.copy()
    nfev = njev = nsteps_proxy = 0
    start = time.perf_counter()
    row = 0
    for s in range(len(bounds) - 1):
        ta, tb = bounds[s], bounds[s + 1]
        last = s + 2 == len(bounds)
        u0 = np.array(segs[s]["u"])
        du = np.array(segs[s]["du"])
        b0 = np.concatenate([np.zeros(n), Bu @ u0])
        b1 = np.concatenate([np.zeros(n), Bu @ du])
        t0 = segs[s]["t0"]

        def f(t, x, A=A, b0=b0, b1=b1, t0=t0):
            if time.perf_counter() - start > budget_s:
                raise Budget()
            return A @ x + b0 + b1 * (t - t0)

        hi = np.searchsorted(grid, tb, side="right" if last else "left")
        lo = row
        if lo < len(grid) and grid[lo] <= ta:  # sample at the segment start: the state itself
            Y[lo] = y
            lo += 1
        te = np.concatenate([grid[lo:hi], [tb]]) if (hi == 0 or grid[hi - 1] < tb) else grid[lo:hi]
        jac = (lambda t, x, A=A: A) if method == "LSODA" else A  # LSODA takes a callable only
        sol = solve_ivp(f, (ta, tb), y, method=method, t_eval=te, rtol=rtol, atol=atol_v, jac=jac)
        if sol.status != 0:
            raise RuntimeError(sol.message)
        k = hi - lo
        Y[lo:hi] = sol.y[:, :k].T
        y = sol.y[:, -1].copy()
        row = hi
        nfev += sol.nfev
        njev += sol.njev
    elapsed = time.perf_counter() - start
    F = Y @ Fmap.T
    w = Y @ W.T
    Fref = ref[:, 1:1 + Fmap.shape[0]]
    wref = ref[:, 1 + Fmap.shape[0]:]
    errF = np.max(np.abs(F - Fref)) / np.max(np.abs(Fref))
    errw = np.max(np.abs(w - wref)) / np.max(np.abs(wref))
    return elapsed, errF, errw, nfev, njev


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", required=True, help="directory from work_precision --export-peer")
    ap.add_argument("--out", required=True)
    ap.add_argument("--methods", default="BDF,Radau,LSODA")
    ap.add_argument("--formulations", default="absolute,modal")
    ap.add_argument("--tols", default="1e-4,1e-6,1e-8,1e-10")
    ap.add_argument("--budget", type=float, default=30.0, help="seconds per run; slower runs are abandoned")
    ap.add_argument("--total-budget", type=float, default=300.0, help="seconds for everything")
    ap.add_argument("--min-time", type=float, default=1.0, help="repeat fast runs until this much time is spent")
    ap.add_argument("--repeat-below", type=float, default=1.0,
                    help="runs faster than this (s) are repeated (median of 3+); slower ones are timed once")
    args = ap.parse_args()
    p, ref = load(args.problem)
    tols = [float(t) for t in args.tols.split(",")]
    t_all = time.perf_counter()
    with open(args.out, "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(["method", "family", "owner", "rtol", "atol", "median_s", "min_s", "repeats", "err_mesh_force",
                     "err_omega", "steps", "rhs_evals", "jac_evals", "lin_setups", "us_per_step", "status"])
        # Loosest tolerances of every variant first, so that a total budget cuts only the tightest.
        skip = {}
        for tol in tols:
            for form in args.formulations.split(","):
                for meth in args.methods.split(","):
                    family = f"scipy_{meth}_{form}"
                    label = f"{family}/rtol={tol:.0e}"
                    atol = tol / 100.0
                    if family not in skip and time.perf_counter() - t_all > args.total_budget:
                        skip[family] = "skipped_total_budget"
                    if family in skip:
                        wr.writerow([label, family, "scipy", tol, atol, "", "", 0, "", "", "", "", "", "", "",
                                     skip[family]])
                        print(f"{label:40s} {skip[family]}", file=sys.stderr)
                        continue
                    times = []
                    try:
                        el, eF, ew, nfev, njev = run(p, ref, form, meth, tol, atol, args.budget)
                        times.append(el)
                        t0 = time.perf_counter()
                        while el < args.repeat_below and len(times) < 11 and \
                                (len(times) < 4 or time.perf_counter() - t0 < args.min_time):
                            times.append(run(p, ref, form, meth, tol, atol, args.budget)[0])
                    except Budget:
                        wr.writerow([label, family, "scipy", tol, atol, "", "", 0, "", "", "", "", "", "", "",
                                     f"over_budget_{args.budget:g}s"])
                        print(f"{label:40s} over the {args.budget:g} s budget: tighter tolerances skipped",
                              file=sys.stderr)
                        skip[family] = "skipped_budget"
                        continue
                    except Exception as e:  # a failed solve is a result, not a crash
                        wr.writerow([label, family, "scipy", tol, atol, "", "", 0, "", "", "", "", "", "", "",
                                     "failed"])
                        print(f"{label:40s} failed: {e}", file=sys.stderr)
                        continue
                    if len(times) > 1:
                        times = times[1:]  # the first run is the warm-up when there are repeats
                    med = float(np.median(times))
                    wr.writerow([label, family, "scipy", tol, atol, repr(med), repr(min(times)), len(times),
                                 repr(float(eF)), repr(float(ew)), "", nfev, njev, "", "", "ok"])
                    fh.flush()
                    print(f"{label:40s} {med * 1e3:10.1f} ms  err F {eF:.2e}  err w {ew:.2e}  nfev {nfev}",
                          file=sys.stderr)
    print(f"scipy {scipy.__version__}, numpy {np.__version__}: {time.perf_counter() - t_all:.0f} s", file=sys.stderr)


if __name__ == "__main__":
    main()
