#!/usr/bin/env python3
"""External peer for the event benchmarks: scipy.integrate.solve_ivp (Radau, LSODA) with event
functions on data/paper2022_backlash.toml or data/paper2022_mesh_stiffness.toml.

Formulation (the one of benchmarks/backlash_problem.hpp, exported by
`backlash_precision [--problem P] [--t-end S] --export-peer DIR`): geardyn's scaled modal state
x = [q, q'] (not absolute angles: the rigid-body coordinate reaches ~1e4 rad while the mesh
deflection is ~1e-5 m, so a deflection computed from absolute angles would lose ~10 digits). A mode
is (contact, stiffness state, mesh cycle); in each the system is affine,

    q'' = B u(t) - Lambda q - Chat q' - b_force * excess_m(delta, delta'),   delta = G q,
    excess_drive = (k_s - k) delta - k_s b,   excess_back = (k_s - k) delta + k_s b,
    excess_apart = -k delta - c delta' (damper in contact only; -k delta if damping_in_clearance),

with k the nominal stiffness (in Lambda) and k_s the mode's stiffness level (k without a
variation), so each mode has its own constant Jacobian A_m (given to both methods). Events are
terminal and directional, the guards of geardyn's mesh law (mesh_law.cpp):

    drive: delta - b falling -> apart;   apart: delta - b rising -> drive, delta + b falling -> back;
    back:  delta + b rising -> apart;
    rectangular stiffness, angle phase phi = z Psi_pinion q + phi0 (linear in x as well): in cycle
    k, double pair on [2 pi k, 2 pi k + split) and single pair on to 2 pi (k + 1); the boundary
    ahead rising and the one behind falling switch the state.

After each event the integration is restarted at the event state in the new mode (a new solve_ivp
call). Restarts also at every load breakpoint. Outputs on geardyn's grid (t_eval). Tolerances:
rtol as given, atol = geardyn's default (1e-14 rad) times geardyn's per-state weights
(atol*omega_j on the rates), as geardyn's CVODE runs. scipy finds an event only where a guard
changes sign between two steps: a contact shorter than a step is missed (compare the event counts).

Event handling a user has to add (each counted in the CSV column rejected_events): a guard
that sits at zero where a segment starts (t = 0: the teeth touch at x = +b with zero force; the
phase starts on a boundary) is off until the next output time; a "crossing" whose guard rate points
the other way is round-off, not a switch; a switch whose new mode would be left again within 2e-8 s
(a graze) is not made. After each event the first step is 1e-8 s, so that a quick return across the
guard is seen.

Errors (as backlash_precision computes them): max|F - F_ref| / max|F_ref| over the run and over
the pre-separation window (each normalised by its own max), t_diverge = first output time with
|F - F_ref| > 1 % of max|F_ref|. Output: CSV rows like backlash_precision's, owner "scipy".
"""
import argparse
import csv
import json
import os
import sys
import time

import numpy as np
import scipy
from scipy.integrate import solve_ivp

DRIVE, APART, BACK = 1, 0, -1  # contact values, as geardyn's event log writes them
kFirstStep = 1e-8   # s, first step after an event: a guard excursion longer than this is seen
kGrazeTime = 2e-8   # s, a switch whose guard would be crossed back sooner is a graze (no switch)


class Budget(Exception):
    pass


def load(dirname):
    with open(os.path.join(dirname, "problem.json")) as f:
        p = json.load(f)
    ref = np.fromfile(os.path.join(dirname, "reference.bin"), dtype=np.float64).reshape(p["samples"], 2)
    return p, ref


class Guard:
    """g(x) = gx . x - level, crossed in `direction` (+1 rising, -1 falling) -> mode `nxt`; its rate
    gv . x (gv: gx's position part moved to the velocity part); |g| <= tol counts as on it."""

    def __init__(self, gx, level, direction, nxt, tol):
        n = gx.size // 2
        self.gx, self.level, self.direction, self.nxt, self.tol = gx, level, direction, nxt, tol
        self.gv = np.concatenate([np.zeros(n), gx[:n]])

    def __call__(self, t, x):
        return self.gx @ x - self.level

    def rate(self, x):
        return self.gv @ x


class Model:
    """Modes are (contact, stiffness state, cycle); without a stiffness variation (stiffness null in
    problem.json) the state is always 'double' at the nominal k and the cycle 0."""

    def __init__(self, p):
        n = self.n = p["n"]
        Z, I = np.zeros((n, n)), np.eye(n)
        self.A = np.block([[Z, I], [-np.diag(p["Lambda"]), -np.array(p["Chat"])]])
        self.B = np.array(p["B"])
        me = p["mesh"]
        self.G = np.array(me["G"])
        self.bf = np.array(me["b_force"])
        self.k, self.c, self.b = me["k"], me["c"], me["half_backlash"]
        self.damp_apart = me["damping_in_clearance"]
        self.Gx = np.concatenate([self.G, np.zeros(n)])    # delta = Gx . x
        self.Gv = np.concatenate([np.zeros(n), self.G])    # delta' = Gv . x
        self.bfull = np.concatenate([np.zeros(n), self.bf])
        st = p.get("stiffness")
        self.rect = st is not None
        if self.rect:
            self.DOUBLE, self.SINGLE = st["double"], st["single"]
            self.levels = {self.DOUBLE: st["k_double"], self.SINGLE: st["k_single"]}
            self.split, self.phase0 = st["split"], st["phase_offset"]
            self.Phix = np.concatenate([st["teeth"] * np.array(st["phase_row"]), np.zeros(n)])  # phi - phi0 = Phix . x
            self.mode0 = (p["initial_contact"], st["initial_state"], st["initial_cycle"])
        else:
            self.DOUBLE = self.SINGLE = 0
            self.levels = {0: self.k}
            self.mode0 = (p["initial_contact"], 0, 0)
        self.cache = {}

    def affine(self, mode):
        """A_m, c_m of x' = A_m x + c_m + forcing in `mode`: the law's excess F - k delta - c delta'
        is (k_s - k) delta -+ k_s b in contact, -k delta - c delta' apart (damper in contact only)."""
        if mode not in self.cache:
            contact, st, _ = mode
            ks, bfull = self.levels[st], self.bfull
            if contact == APART:
                ca = 0.0 if self.damp_apart else self.c
                A, c = self.A + np.outer(bfull, self.k * self.Gx + ca * self.Gv), np.zeros(2 * self.n)
            else:
                A = self.A - np.outer(bfull, (ks - self.k) * self.Gx)
                c = bfull * (ks * self.b) * (1.0 if contact == DRIVE else -1.0)
            self.cache[mode] = (A, c)
        return self.cache[mode]

    def force(self, Y, contact, kl):
        """Mesh force of states Y (rows) with contact values and stiffness levels per row."""
        d = Y @ self.Gx
        v = Y @ self.Gv
        return np.where(contact == DRIVE, kl * (d - self.b) + self.c * v,
                        np.where(contact == BACK, kl * (d + self.b) + self.c * v,
                                 self.c * v if self.damp_apart else 0.0))

    def guards(self, mode):
        """The guards of a mode, as geardyn's mesh law (mesh_law.cpp): contact guards x -+ b, then
        the phase boundaries of the mode's cycle (double on [2 pi k, 2 pi k + split), single on to
        2 pi (k + 1))."""
        contact, st, cyc = mode
        Gx, b, tol = self.Gx, self.b, max(1e-6 * self.b, 1e-15)
        out = []
        if contact == DRIVE:
            out.append(Guard(Gx, b, -1, (APART, st, cyc), tol))
        elif contact == BACK:
            out.append(Guard(Gx, -b, +1, (APART, st, cyc), tol))
        else:
            out += [Guard(Gx, b, +1, (DRIVE, st, cyc), tol), Guard(Gx, -b, -1, (BACK, st, cyc), tol)]
        if self.rect:
            k0 = 2.0 * np.pi * cyc - self.phase0
            if st == self.DOUBLE:
                out += [Guard(self.Phix, k0 + self.split, +1, (contact, self.SINGLE, cyc), 1e-9),
                        Guard(self.Phix, k0, -1, (contact, self.SINGLE, cyc - 1), 1e-9)]
            else:
                out += [Guard(self.Phix, k0 + 2.0 * np.pi, +1, (contact, self.DOUBLE, cyc + 1), 1e-9),
                        Guard(self.Phix, k0 + self.split, -1, (contact, self.DOUBLE, cyc), 1e-9)]
        return out

    def return_time(self, mode, t, x, forcing):
        """After a switch into `mode` at x: the time until a guard it sits on (|g| <= tol) is crossed
        back, 2|rate|/|accel| when it moves away but accelerates back; None otherwise."""
        A, c = self.affine(mode)
        for g in self.guards(mode):
            if abs(g(t, x)) > g.tol:
                continue
            rate, acc = g.rate(x), g.gv @ (A @ x + c + forcing)
            if g.direction * rate <= 0.0 and g.direction * acc > 0.0:
                return 2.0 * abs(rate) / abs(acc)
        return None

    def settle(self, mode, x):
        """A guard of the new mode already past zero fires at once (as geardyn's settle()): past by
        more than its tolerance, or past and moving on. The event state lies on either side of the
        root by round-off, so a guard merely at zero and moving away does not fire."""
        for _ in range(4):
            fired = False
            for g in self.guards(mode):
                gv = g.direction * g(0.0, x)
                if gv > g.tol or (gv > 0.0 and g.direction * g.rate(x) > 0.0):
                    mode, fired = g.nxt, True
                    break
            if not fired:
                break
        return mode


def run(p, ref, method, rtol, budget_s):
    mdl = Model(p)
    n = p["n"]
    grid = ref[:, 0]
    bounds, segs = p["bounds"], p["segments"]
    atol_v = p["atol"] * np.array(p["atol_weights_modal"])
    Y = np.empty((len(grid), 2 * n))
    contact_out = np.empty(len(grid))
    k_out = np.empty(len(grid))
    y = np.array(p["x0_modal"])
    mode = mdl.mode0
    nfev = njev = nlu = events = spurious = grazes = 0
    start = time.perf_counter()
    row = 0

    def keep(r0, r1, mode):
        contact_out[r0:r1], k_out[r0:r1] = mode[0], mdl.levels[mode[1]]

    for s in range(len(bounds) - 1):
        ta, tb = bounds[s], bounds[s + 1]
        last = s + 2 == len(bounds)
        bu0 = np.concatenate([np.zeros(n), mdl.B @ np.array(segs[s]["u"])])
        bu1 = np.concatenate([np.zeros(n), mdl.B @ np.array(segs[s]["du"])])
        t0 = segs[s]["t0"]
        hi = np.searchsorted(grid, tb, side="right" if last else "left")
        if row < len(grid) and grid[row] <= ta:  # sample at the segment start: the state itself
            Y[row] = y
            keep(row, row + 1, mode)
            row += 1
        t = ta
        disarmed = None  # (guard index, until): a round-off crossing was just rejected
        first_step = None  # after an event: a small first step, so that a quick return is seen
        # A guard that sits at zero where a segment starts (t = 0: the teeth touch at x = +b with
        # zero force; the phase starts on a boundary) has only round-off for a sign: off until the
        # next output time (brentq cannot bracket such a root, and every sign flip would be an
        # "event").
        for j, g in enumerate(mdl.guards(mode)):
            if abs(g(t, y)) <= g.tol:
                nxt = np.searchsorted(grid, t, side="right")
                disarmed = (j, float(grid[nxt]) if nxt < len(grid) else tb)
        while True:
            A, cm = mdl.affine(mode)
            c0 = cm + bu0

            def f(tt, x, A=A, c0=c0):
                if time.perf_counter() - start > budget_s:
                    raise Budget()
                return A @ x + c0 + bu1 * (tt - t0)

            gl = mdl.guards(mode)
            t_stop = tb
            armed = list(range(len(gl)))
            if disarmed is not None:
                armed.remove(disarmed[0])
                t_stop = min(tb, disarmed[1])
            evs = []
            for j in armed:
                g = gl[j]
                g.terminal = True
                evs.append(g)
            hi_call = hi if t_stop >= tb else np.searchsorted(grid, t_stop, side="right")
            te = grid[row:hi_call]
            if te.size == 0 or te[-1] < t_stop:  # t_stop itself, for the state there
                te = np.concatenate([te, [t_stop]])
            jac = (lambda tt, x, A=A: A) if method == "LSODA" else A  # LSODA takes a callable only
            sol = solve_ivp(f, (t, t_stop), y, method=method, t_eval=te, rtol=rtol, atol=atol_v, jac=jac,
                            events=evs or None, first_step=min(first_step, t_stop - t) if first_step else None)
            first_step = None
            if sol.status < 0:
                raise RuntimeError(sol.message)
            k = min(len(sol.t), hi_call - row)  # grid rows among the returned times (sol.t is [] if none)
            if k:
                Y[row:row + k] = sol.y[:, :k].T
            keep(row, row + k, mode)
            row += k
            nfev += sol.nfev
            njev += sol.njev
            nlu += sol.nlu
            if sol.status == 1:  # an event
                i = next(j for j, tt in enumerate(sol.t_events) if tt.size)
                gi = armed[i]
                t = float(sol.t_events[i][0])
                y = sol.y_events[i][0].copy()
                if gl[gi].direction * gl[gi].rate(y) <= 0.0:
                    # The guard "crossed" while its rate points the other way: round-off on a guard
                    # that sits at zero (t = 0: the teeth touch at x = +b with zero force). Not a
                    # switch: go on in this mode with that guard off until the next output time.
                    spurious += 1
                    nxt = np.searchsorted(grid, t, side="right")
                    disarmed = (gi, float(grid[nxt]) if nxt < len(grid) else tb)
                    continue
                new = mdl.settle(gl[gi].nxt, y)
                tau = mdl.return_time(new, t, y, bu0 + bu1 * (t - t0))
                if tau is not None and tau < kGrazeTime:
                    # A graze: in the new mode the guard it sits on would be crossed back within
                    # tau; scipy sees a sign only at step ends, so that return would be missed and
                    # the run would stay in the wrong mode. No switch; this guard off for 10 tau.
                    grazes += 1
                    disarmed = (gi, t + 10.0 * tau + 1e-12)
                    continue
                mode = new
                disarmed = None
                first_step = kFirstStep
                events += 1
                if events > 400000:
                    raise RuntimeError("more than 4e5 events")
                continue
            if t_stop < tb:  # end of a disarmed stretch
                t, y, disarmed = t_stop, sol.y[:, -1].copy(), None
                continue
            y = sol.y[:, -1].copy()  # at tb
            break
    elapsed = time.perf_counter() - start
    F = mdl.force(Y, contact_out, k_out)
    return elapsed, errors(p, ref, F), events, spurious + grazes, nfev, njev, nlu


def errors(p, ref, F):
    Fr = ref[:, 1]
    d = np.abs(F - Fr)
    pre = p["pre_rows"]
    full = float(np.max(d)) / p["max_ref_full"]
    prev = float(np.max(d[:pre])) / p["max_ref_pre"]
    over = np.nonzero(d > p["diverge_share"] * p["max_ref_full"])[0]
    tdiv = float(ref[over[0], 0]) if over.size else -1.0
    return full, prev, tdiv


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", required=True, help="directory from backlash_precision --export-peer")
    ap.add_argument("--name", default="", help="the problem column of the CSV (backlash, mesh_stiffness)")
    ap.add_argument("--out", required=True)
    ap.add_argument("--methods", default="Radau,LSODA")
    ap.add_argument("--tols", default="1e-5,1e-6,1e-7,1e-8,1e-9,1e-10")
    ap.add_argument("--budget", type=float, default=40.0, help="seconds per run; slower runs are abandoned")
    ap.add_argument("--total-budget", type=float, default=360.0, help="seconds for everything")
    ap.add_argument("--repeat-below", type=float, default=3.0,
                    help="runs faster than this (s) are repeated (median of 3); slower ones are timed once")
    args = ap.parse_args()
    p, ref = load(args.problem)
    tols = [float(t) for t in args.tols.split(",")]
    t_all = time.perf_counter()
    cols = ["method", "family", "owner", "rtol", "atol", "median_s", "min_s", "repeats", "err_F_full", "err_F_pre",
            "t_diverge_s", "events", "grazes", "root_returns", "root_evals", "steps", "rhs_evals", "jac_evals",
            "lin_setups", "err_test_fails", "first_event_s", "us_per_event", "us_per_step", "status",
            "events_pre", "rejected_events", "stiffness_switches", "phase_boundaries", "events_per_sim_s",
            "t_end_s", "problem"]
    with open(args.out, "w", newline="") as fh:
        wr = csv.DictWriter(fh, fieldnames=cols)
        wr.writeheader()
        skip = {}
        for tol in tols:  # loosest first, so that the total budget cuts only the tightest
            for meth in args.methods.split(","):
                family = f"scipy_{meth}_events"
                row = {c: "" for c in cols}
                row.update(method=f"{family}/rtol={tol:.0e}", family=family, owner="scipy", rtol=repr(tol),
                           atol=repr(p["atol"]), repeats=0, t_end_s=repr(p["t_end"]), problem=args.name)
                if family not in skip and time.perf_counter() - t_all > args.total_budget:
                    skip[family] = "skipped_total_budget"
                if family in skip:
                    row["status"] = skip[family]
                    wr.writerow(row)
                    print(f"{row['method']:36s} {skip[family]}", file=sys.stderr)
                    continue
                try:
                    el, (eF, eP, tdiv), ev, spur, nfev, njev, nlu = run(p, ref, meth, tol, args.budget)
                    times = [el]
                    while el < args.repeat_below and len(times) < 3:
                        times.append(run(p, ref, meth, tol, args.budget)[0])
                except Budget:
                    row["status"] = f"over_budget_{args.budget:g}s"
                    wr.writerow(row)
                    print(f"{row['method']:36s} over the {args.budget:g} s budget: tighter tolerances skipped",
                          file=sys.stderr)
                    skip[family] = "skipped_budget"
                    continue
                except Exception as e:  # a failed solve is a result, not a crash
                    row["status"] = "failed"
                    wr.writerow(row)
                    print(f"{row['method']:36s} failed: {e}", file=sys.stderr)
                    continue
                med = float(np.median(times))
                row.update(median_s=repr(med), min_s=repr(min(times)), repeats=len(times), err_F_full=repr(eF),
                           err_F_pre=repr(eP), t_diverge_s=repr(tdiv), events=ev, rhs_evals=nfev, jac_evals=njev,
                           lin_setups=nlu, rejected_events=spur, us_per_event=repr(med / ev * 1e6) if ev else "", status="ok",
                           events_per_sim_s=repr(ev / p["t_end"]))
                wr.writerow(row)
                fh.flush()
                print(f"{row['method']:36s} {med * 1e3:9.0f} ms  err F full {eF:.2e}  pre {eP:.2e}  diverge "
                      f"{tdiv:.4f} s  events {ev:5d} (+{spur} rejected)  nfev {nfev}  ({len(times)} runs)", file=sys.stderr)
    print(f"scipy {scipy.__version__}, numpy {np.__version__}: {time.perf_counter() - t_all:.0f} s", file=sys.stderr)


if __name__ == "__main__":
    main()
