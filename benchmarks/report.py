#!/usr/bin/env python3
"""Turns the harness CSVs into benchmarks/results/<date>.md, the work-precision plot (SVG via
gnuplot) and the results block of BENCHMARKS.md. Standard library only.

Ratios: for a method with mesh-force error e and median time t, the ratio to a peer is
t_peer / t, where t_peer is the fastest run of that peer with mesh-force error <= e (equal or
better accuracy). "-" when the peer has no run that accurate. For scipy the peer is the best of
every method and formulation (solve_ivp BDF, Radau, LSODA; absolute angles or modal coordinates).
"""
import argparse
import csv
import math
import os
import re
import subprocess
import sys

DIRECT_GEARDYN = ("cvode_bdf", "cvode_adams", "arkode")  # geardyn's own direct integrators (library)
PEERS = [("rosenbrock4", lambda r: r["family"] == "rosenbrock4"),
         ("dopri5", lambda r: r["family"] == "dopri5"),
         ("scipy", lambda r: r["owner"] == "scipy")]


def read(path):
    if not path or not os.path.exists(path):
        return []
    with open(path) as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for k in ("rtol", "median_s", "err_mesh_force", "err_omega", "us_per_step"):
            try:
                r[k] = float(r[k])
            except (ValueError, TypeError, KeyError):
                r[k] = math.nan
        for k in ("steps", "rhs_evals"):
            try:
                r[k] = int(r[k])
            except (ValueError, TypeError, KeyError):
                r[k] = None
    return rows


def read_backlash(path):
    if not path or not os.path.exists(path):
        return []
    with open(path) as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for k in ("rtol", "median_s", "err_F_full", "err_F_pre", "t_diverge_s", "first_event_s"):
            try:
                r[k] = float(r[k])
            except (ValueError, TypeError, KeyError):
                r[k] = math.nan
        for k in ("steps", "events", "root_returns", "rhs_evals", "repeats", "events_pre", "rejected_events"):
            try:
                r[k] = int(r[k])
            except (ValueError, TypeError, KeyError):
                r[k] = None
    return rows


BL_GEARDYN = ("cvode_bdf", "arkode", "arkode_ark548", "arkode_esdirk436")  # geardyn's direct integrators in the backlash sweep


def front_time(points, e):
    """Time to reach error e on the work-precision front of `points` [(err, time)]: the lower
    envelope (Pareto front), log-log interpolated between its points; a point more accurate than e
    reaches e too (its time caps the answer). None when no point is as accurate as e."""
    pts = sorted(p for p in points if p[0] > 0 and p[1] > 0 and math.isfinite(p[0]))
    front = []
    for err, t in pts:  # ascending error: keep points faster than every more accurate one
        if not front or t < front[-1][1]:
            front.append((err, t))
    if not front or e < front[0][0]:
        return None
    for (e0, t0), (e1, t1) in zip(front, front[1:]):
        if e0 <= e <= e1:
            w = (math.log(e) - math.log(e0)) / (math.log(e1) - math.log(e0))
            return math.exp(math.log(t0) + w * (math.log(t1) - math.log(t0)))
    return front[-1][1]  # looser than the loosest front point: its time


def backlash_section(bl, status):
    """Markdown lines of the backlash benchmark and its target row (name, met, measured)."""
    L = []
    ref = [r for r in bl if r["family"] == "cvode_bdf_reference"]
    runs = [r for r in bl if r["family"] != "cvode_bdf_reference"]
    okr = [r for r in runs if ok(r) and not math.isnan(r["err_F_full"])]
    sc = [r for r in okr if r["owner"] == "scipy"]
    L.append("## Backlash work–precision\n")
    L.append("Problem: `data/paper2022_backlash.toml` (paper2022 with 100 µm clearance, damper in contact only), 8 s, "
             "output every 0.1 ms; contact from 0 to 2.0017 s, rattle after the torque drop at 2 s. Every method "
             "integrates geardyn's scaled modal coordinates (`benchmarks/backlash_problem.hpp`). Tolerances: rtol as "
             "listed, atol = geardyn's default 1e-14 rad on every modal coordinate (atol·ω_j on its rate) for "
             "every method. Reference: geardyn `cvode` (BDF) at the tightest rtol below (row "
             "`cvode_bdf_reference`, timed once). Errors: max |F − F_ref| / max |F_ref| of the mesh force on the "
             "0.1 ms grid, over 0–8 s and over 0–2 s (before the first separation), each window normalised by "
             "its own max |F_ref|; *diverges at*: first output time with |ΔF| > 1 % of max |F_ref| (- : never). "
             "Time: median wall time (geardyn and odeint: ≥ 3 repeats; scipy runs slower than 3 s timed once). "
             "Events: contact-mode switches (in parentheses: those before 2 s, which are all spurious, see the "
             "notes); *roots*: integrator root returns. × best scipy: time of the fastest scipy run with "
             "equal or better error in that window, divided by this row's time.\n")
    L.append("| method | rtol | median ms | repeats | steps | RHS evals | events (before 2 s) | roots | µs/event "
             "| err F 0–8 s | err F 0–2 s | diverges at s | × best scipy (0–8 s) | × best scipy (0–2 s) |")
    L.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    order = {"geardyn": 0, "odeint": 1, "scipy": 2}
    first = {}
    for i, r in enumerate(bl):
        first.setdefault(r["family"], i)
    shown = sorted(bl, key=lambda r: (r["family"] != "cvode_bdf_reference", order.get(r["owner"], 3),
                                      first[r["family"]], -r["rtol"]))

    def ratio(r, key):
        if r["owner"] == "scipy" or r["family"] == "cvode_bdf_reference":
            return ""
        b = [x for x in sc if x[key] <= r[key]]
        if not b:
            return "-"
        return fmt_ratio(min(x["median_s"] for x in b) / r["median_s"])

    for r in shown:
        if not ok(r):
            L.append(f"| {r['family']} | {r['rtol']:.0e} | {r['status']} | | | | | | | | | | | |")
            continue
        isref = r["family"] == "cvode_bdf_reference"
        ev = "-" if r["events"] is None else str(r["events"])
        if r["events_pre"] is not None:
            ev += f" ({r['events_pre']})"
        if r.get("rejected_events") not in (None, ""):
            ev += f", {r['rejected_events']} rejected"
        upe = "-" if r["events"] in (None, 0) else f"{r['median_s'] / r['events'] * 1e6:.0f}"
        tdv = "-" if math.isnan(r["t_diverge_s"]) or r["t_diverge_s"] < 0 else f"{r['t_diverge_s']:.4f}"
        L.append(f"| {r['family']} | {r['rtol']:.0e} | {fmt_t(r['median_s'])} | {r['repeats']} | "
                 f"{r['steps'] if r['steps'] else '-'} | {r['rhs_evals'] if r['rhs_evals'] else '-'} | {ev} | "
                 f"{r['root_returns'] if r['root_returns'] else '-'} | {upe} | "
                 f"{'(ref)' if isref else fmt_e(r['err_F_full'])} | {'(ref)' if isref else fmt_e(r['err_F_pre'])} | "
                 f"{'-' if isref else tdv} | {ratio(r, 'err_F_full')} | {ratio(r, 'err_F_pre')} |")
    L.append("")
    if status:
        L.append(f"scipy: {status}\n")
    # The target: geardyn's fastest direct integrator vs the best scipy at equal accuracy.
    target = None
    g_pts = {k: [(r[k], r["median_s"]) for r in okr if r["owner"] == "geardyn" and r["family"] in BL_GEARDYN]
             for k in ("err_F_full", "err_F_pre")}
    s_pts = {k: [(r[k], r["median_s"]) for r in sc] for k in ("err_F_full", "err_F_pre")}
    o_pts = {k: [(r[k], r["median_s"]) for r in okr if r["owner"] == "odeint"] for k in ("err_F_full", "err_F_pre")}

    # The reference's own error, estimated by the cvode_bdf run one decade looser: levels below it
    # cannot be resolved and are left out.
    floor = {"err_F_full": 0.0, "err_F_pre": 0.0}
    if ref:
        near = [r for r in okr if r["family"] == "cvode_bdf" and abs(r["rtol"] / ref[0]["rtol"] - 10.0) < 1e-6]
        if near:
            floor = {k: near[0][k] for k in floor}
            L.append(f"Reference accuracy (the `cvode_bdf` run at rtol {near[0]['rtol']:.0e} against it): "
                     f"{fmt_e(floor['err_F_full'])} over 0–8 s, {fmt_e(floor['err_F_pre'])} over 0–2 s; errors "
                     "near these values measure the reference as much as the method, and error levels below them "
                     "are left out of the comparison.\n")
    L.append("Speed at equal accuracy (time to reach a mesh-force error level on each side's work–precision front: "
             "the lower envelope of its runs, log-log interpolated between them; geardyn = the faster of `cvode_bdf` "
             "and `arkode`, scipy = the faster of Radau and LSODA):\n")
    L.append("| window | error level | geardyn ms | best scipy ms | scipy / geardyn | rosenbrock4_deadzone ms |")
    L.append("|---|---|---|---|---|---|")
    worst = {}
    for key, win in (("err_F_full", "0–8 s"), ("err_F_pre", "0–2 s")):
        for ex in range(-2, -12, -1):
            E = 10.0 ** ex
            if E < floor[key]:
                continue
            tg, ts, to = front_time(g_pts[key], E), front_time(s_pts[key], E), front_time(o_pts[key], E)
            if tg is None or ts is None:
                continue
            q = ts / tg
            worst.setdefault(key, (q, E))
            if q < worst[key][0]:
                worst[key] = (q, E)
            L.append(f"| {win} | 1e{ex} | {fmt_t(tg)} | {fmt_t(ts)} | {q:.2f} | {fmt_t(to) if to else '-'} |")
    L.append("")
    if sc and worst:
        parts = []
        for key, win in (("err_F_full", "0–8 s"), ("err_F_pre", "0–2 s")):
            if key in worst:
                parts.append(f"{win}: smallest {worst[key][0]:.2f}× (at error 1e{round(math.log10(worst[key][1]))})")
        met = all(w[0] >= 20 for w in worst.values())
        target = ("backlash: geardyn's fastest direct integrator ≥ 20× faster than the best scipy at equal mesh-force "
                  "accuracy", met, "; ".join(parts) + " over the error levels both reach")
    elif not sc:
        target = ("backlash: geardyn's fastest direct integrator ≥ 20× faster than the best scipy at equal mesh-force "
                  "accuracy", False, "no scipy results")
    return L, target


def ok(r):
    return r["status"] == "ok" and not math.isnan(r["median_s"])


def best_peer(rows, pick, err):
    cands = [r for r in rows if ok(r) and pick(r) and r["err_mesh_force"] <= err]
    return min(cands, key=lambda r: r["median_s"]) if cands else None


def fmt_t(s):
    ms = s * 1e3
    return f"{ms:.3g}" if ms < 100 else f"{ms:.0f}"


def fmt_e(e):
    if math.isnan(e):
        return "-"
    return "0" if e == 0 else f"{e:.1e}"


def fmt_ratio(x):
    if x is None:
        return "-"
    return f"{x:.3g}" if x < 1000 else f"{x:.3g}".replace("e+0", "e").replace("e+", "e")


def plot(rows, outdir, svg):
    fams = []
    for r in rows:
        if ok(r) and r["err_mesh_force"] > 0 and r["family"] not in fams:
            fams.append(r["family"])
    tmin = min([r["median_s"] * 1e3 for r in rows if ok(r)] or [1.0])
    script = [f"set terminal svg size 1150,700 dynamic noenhanced font 'sans,12'", f"set output '{svg}'",
              "set logscale xy", "set format y '1e%L'", "set grid", f"set xrange [{tmin / 2}:*]",
              "set xlabel 'median wall time per 8 s response [ms]'",
              "set ylabel 'mesh-force error, max|F - F_exact| / max|F_exact|'",
              "set title 'geardyn work-precision, paper2022 default scenario (8 s, 80 001 samples)'",
              "set key outside right"]
    plots = []
    for i, fam in enumerate(fams):
        dat = os.path.join(outdir, f"wp_{fam}.dat")
        with open(dat, "w") as f:
            for r in rows:
                if ok(r) and r["family"] == fam and r["err_mesh_force"] > 0:
                    f.write(f"{r['median_s'] * 1e3} {r['err_mesh_force']}\n")
        style = "dashtype 2" if r_owner(rows, fam) == "scipy" else "dashtype 1"
        plots.append(f"'{dat}' using 1:2 with linespoints lw 2 pt {1 + i % 13} ps 1.2 {style} title '{fam}'")
    errs = [r["err_mesh_force"] for r in rows if ok(r) and r["err_mesh_force"] > 0]
    ylo = 10 ** math.floor(math.log10(min(errs))) if errs else 1e-10
    yhi = 10 ** math.ceil(math.log10(max(errs))) if errs else 1.0
    script.append(f"set yrange [{ylo}:{yhi}]")
    for r in rows:  # the exact solver: a vertical line at its time (its error is the reference, 0)
        if ok(r) and r["family"] in ("exact", "exact_peaks"):
            dat = os.path.join(outdir, f"wp_{r['family']}.dat")
            with open(dat, "w") as f:
                f.write(f"{r['median_s'] * 1e3} {ylo}\n{r['median_s'] * 1e3} {yhi}\n")
            plots.append(f"'{dat}' using 1:2 with lines lw 2 dt 3 lc rgb 'black' title '{r['family']} (the reference)'")
    script.append("plot " + ", \\\n     ".join(plots))
    gp = os.path.join(outdir, "work_precision.gp")
    with open(gp, "w") as f:
        f.write("\n".join(script) + "\n")
    try:
        subprocess.run(["gnuplot", gp], check=True)
        return True
    except (OSError, subprocess.CalledProcessError) as e:
        print(f"report: gnuplot failed ({e}); no plot", file=sys.stderr)
        return False


def r_owner(rows, fam):
    for r in rows:
        if r["family"] == fam:
            return r["owner"]
    return ""


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--wp", required=True)
    ap.add_argument("--cold")
    ap.add_argument("--sweep")
    ap.add_argument("--scipy")
    ap.add_argument("--scipy-status", default="")
    ap.add_argument("--backlash", help="backlash_precision CSV")
    ap.add_argument("--backlash-scipy", help="scipy_backlash.py CSV")
    ap.add_argument("--backlash-scipy-status", default="")
    ap.add_argument("--machine", required=True, help="file of 'key: value' lines")
    ap.add_argument("--out", required=True, help="results/<date>.md")
    ap.add_argument("--plot-dir", required=True)
    ap.add_argument("--benchmarks-md", help="BENCHMARKS.md to update between the results markers")
    a = ap.parse_args()

    rows = read(a.wp) + read(a.scipy)
    cold = read(a.cold)
    sweep = read(a.sweep)
    with open(a.machine) as f:
        machine = [l.rstrip("\n") for l in f if l.strip()]
    base = os.path.splitext(os.path.basename(a.out))[0]
    svg_name = f"{base}.svg"
    svg = os.path.join(os.path.dirname(a.out), svg_name)
    have_plot = plot(rows, a.plot_dir, svg)

    L = []
    L.append(f"# geardyn benchmark results, {base}\n")
    L.append("Produced by `benchmarks/run.sh` (method: BENCHMARKS.md). All numbers below were taken in this one run "
             "on this machine.\n")
    L.append("## Machine\n")
    L += [f"- {m}" for m in machine]
    L.append("")
    L.append("## Work–precision table\n")
    L.append("Problem: `data/paper2022.toml`, default scenario (8 s, output every 0.1 ms = 80 001 samples, two load "
             "breakpoints). Time: median wall time of one full response (warm heap). Errors: max |x − x_exact| / "
             "max |x_exact| over all samples, mesh force F and rotor speeds ω. Ratio columns: time of the fastest run "
             "of that peer with mesh-force error ≤ this row's, divided by this row's time (> 1: this row is faster; "
             "- : the peer never got that accurate).\n")
    L.append("| method | rtol | median ms | err F | err ω | steps | RHS evals | µs/step | × rosenbrock4 | × dopri5 "
             "| × best scipy | best scipy at that accuracy |")
    L.append("|---|---|---|---|---|---|---|---|---|---|---|---|")
    order = {"geardyn": 0, "odeint": 1, "scipy": 2}
    fam_first = {}
    for i, r in enumerate(rows):
        fam_first.setdefault(r["family"], i)
    shown = sorted(rows, key=lambda r: (order.get(r["owner"], 3), fam_first[r["family"]],
                                        -(0 if math.isnan(r["rtol"]) else r["rtol"])))
    for r in shown:
        if not ok(r):
            L.append(f"| {r['family']} | {r['rtol']:.0e} | {r['status']} | | | | | | | | | |")
            continue
        e = r["err_mesh_force"]
        cells = []
        best_sc = None
        for name, pick in PEERS:
            if pick(r):
                cells.append("")
                continue
            b = best_peer(rows, pick, e)
            if name == "scipy":
                best_sc = b
            cells.append(fmt_ratio(b["median_s"] / r["median_s"]) if b else "-")
        rt = "-" if r["rtol"] == 0 or math.isnan(r["rtol"]) else f"{r['rtol']:.0e}"
        ups = "-" if math.isnan(r["us_per_step"]) or r["owner"] == "scipy" or r["family"].startswith(
            ("exact", "modal")) else f"{r['us_per_step']:.2f}"
        steps = "-" if r["steps"] is None else str(r["steps"])
        rhs = "-" if r["rhs_evals"] is None or r["rhs_evals"] == 0 else str(r["rhs_evals"])
        L.append(f"| {r['family']} | {rt} | {fmt_t(r['median_s'])} | {fmt_e(e)} | {fmt_e(r['err_omega'])} | {steps} "
                 f"| {rhs} | {ups} | {cells[0]} | {cells[1]} | {cells[2]} | "
                 f"{best_sc['method'] if best_sc else '-'} |")
    L.append("")
    if a.scipy_status:
        L.append(f"scipy: {a.scipy_status}\n")
    if cold:
        L.append("Cold heap (`work_precision --cold-heap`: freed output memory is returned to the kernel, so every run "
                 "pays first-touch page faults on its ~8 MB of output arrays, as the first run in a fresh process "
                 "does):\n")
        L.append("| method | median ms (cold heap) |")
        L.append("|---|---|")
        for r in cold:
            if ok(r):
                L.append(f"| {r['family']} | {fmt_t(r['median_s'])} |")
        L.append("")
    sp = None
    sweep_proj = None
    if sweep:
        L.append("## Sweep\n")
        L.append("100-point damping grid (10 shaft × 10 mesh damping ratios, exact + modal + summary per point, as "
                 "`geardyn sweep` runs it), wall time; 1- and 2-thread runs alternate, so background load "
                 "hits both alike:\n")
        L.append("| threads | repeats | median wall s | min wall s | ms per point | median CPU s (all threads) | CPU / wall |")
        L.append("|---|---|---|---|---|---|---|")
        t, c = {}, {}
        for r in sweep:
            th = int(r["threads"])
            t[th] = float(r["median_s"])
            c[th] = float(r.get("median_cpu_s") or "nan")
            L.append(f"| {th} | {r.get('repeats', '?')} | {t[th]:.3f} | {float(r['min_s']):.3f} | "
                     f"{t[th] / int(r['points']) * 1e3:.2f} | {c[th]:.3f} | {c[th] / t[th]:.2f} |")
        if 1 in t and 2 in t:
            sp = t[1] / t[2]
            L.append(f"\nSpeed-up 1 → 2 threads (wall): **{sp:.2f}×**.")
            if not math.isnan(c[1]) and not math.isnan(c[2]):
                proj = 2.0 * c[1] / c[2]
                sweep_proj = proj
                L.append(f" CPU / wall with 2 threads is {c[2] / t[2]:.2f}: the process got that many cores. "
                         f"CPU time per point rises {c[2] / c[1]:.2f}× with 2 threads (shared caches, memory), so on "
                         f"two otherwise idle cores the speed-up would be 2 × {c[1]:.2f} / {c[2]:.2f} = "
                         f"**{proj:.2f}×** (projection).\n")
    bl_target = None
    bl = read_backlash(a.backlash) + read_backlash(a.backlash_scipy)
    if bl:
        bl_lines, bl_target = backlash_section(bl, a.backlash_scipy_status)
        L += bl_lines
    if have_plot:
        L.append("## Plot\n")
        L.append(f"![work-precision]({svg_name})\n")

    # Targets
    L.append("## Targets (reported, never asserted)\n")
    got = {r["method"]: r for r in rows if ok(r)}
    sc = [r for r in rows if ok(r) and r["owner"] == "scipy"]
    ex = got.get("exact")
    T = []
    if ex:
        fastest_sc = min(sc, key=lambda r: r["median_s"]) if sc else None
        ratio = fastest_sc["median_s"] / ex["median_s"] if fastest_sc else None
        T.append(("exact ≤ 2 ms for the default response", ex["median_s"] <= 2e-3, f"{ex['median_s'] * 1e3:.2f} ms"))
        T.append(("exact ≥ 1000× the best scipy method", ratio is not None and ratio >= 1000,
                  f"{ratio:.0f}× the fastest scipy run of all ({fastest_sc['method']}, err F "
                  f"{fmt_e(fastest_sc['err_mesh_force'])}), which exact beats in accuracy too" if ratio else
                  "no scipy results"))
    bdf = [r for r in rows if ok(r) and r["family"] == "cvode_bdf"]
    if bdf:
        worst = None
        detail = []
        for r in bdf:
            b = best_peer(rows, lambda x: x["owner"] == "scipy", r["err_mesh_force"])
            if b:
                q = b["median_s"] / r["median_s"]
                detail.append(f"{r['rtol']:.0e}: {q:.1f}×")
                worst = q if worst is None else min(worst, q)
        T.append(("CVODE BDF ≥ 10× faster than the best scipy at equal or better mesh-force accuracy",
                  worst is not None and worst >= 10,
                  ("smallest ratio %.1f× (%s)" % (worst, ", ".join(detail))) if worst else
                  "scipy never reached CVODE's accuracy (or no scipy results)"))
        # Per step = whole solve / steps, outputs included: runs with few steps carry the fixed cost of
        # the 80 001 outputs, so the target is judged on runs with at least 1e5 steps.
        many = [r for r in bdf if r["steps"] and r["steps"] >= 100000]
        few = [r for r in bdf if r not in many]
        ups = [r["us_per_step"] for r in many]
        rec = [r for r in rows if ok(r) and r["family"] == "cvode_bdf_record"]
        what = f"{min(ups):.2f}–{max(ups):.2f} µs/step over the runs with ≥ 1e5 steps" if ups else "-"
        if few:
            what += "; " + ", ".join(f"rtol {r['rtol']:.0e}: {r['us_per_step']:.2f} µs/step ({r['steps']} steps, "
                                     f"output cost dominates)" for r in few)
        if rec:
            what += f"; with step recording and extrema (`geardyn simulate` default): {rec[0]['us_per_step']:.2f}"
        T.append(("CVODE ≤ 1.5 µs per step", bool(ups) and max(ups) <= 1.5, what))
    direct = [r for r in rows if ok(r) and r["owner"] == "geardyn" and r["family"].startswith(DIRECT_GEARDYN)]
    ros = [r for r in rows if ok(r) and r["family"] == "rosenbrock4"]
    if direct and ros:
        fails = []
        for r in ros:
            b = best_peer(direct, lambda x: True, r["err_mesh_force"])
            if b is None or b["median_s"] > r["median_s"]:
                fails.append(f"err {fmt_e(r['err_mesh_force'])}: rosenbrock4 {fmt_t(r['median_s'])} ms vs "
                             + (f"{b['method']} {fmt_t(b['median_s'])} ms" if b else "none as accurate"))
        T.append(("geardyn's fastest direct integrator at least as fast as rosenbrock4 at every accuracy level",
                  not fails, "; ".join(fails) if fails else "met at every rosenbrock4 accuracy level"))
        b = best_peer(direct, lambda x: True, 1e-6)
        T.append(("… and mesh-force error ≤ 1e-6 in ≤ 120 ms", b is not None and b["median_s"] <= 0.12,
                  f"fastest: {b['method']} {fmt_t(b['median_s'])} ms (err {fmt_e(b['err_mesh_force'])})" if b else
                  "no direct integrator reached 1e-6"))
    if sp is not None:
        T.append(("sweep speed-up 1 → 2 threads ≥ 1.8×", sp >= 1.8,
                  f"{sp:.2f}× wall" + (f"; {sweep_proj:.2f}× projected for two idle cores from CPU time"
                                       if sweep_proj else "")))
    if bl_target:
        T.append(bl_target)
    L.append("| target | met | measured |")
    L.append("|---|---|---|")
    for name, met, what in T:
        L.append(f"| {name} | {'yes' if met else '**no**'} | {what} |")
    L.append("")
    text = "\n".join(L) + "\n"
    with open(a.out, "w") as f:
        f.write(text)
    print(f"report: wrote {a.out}" + (f" and {svg}" if have_plot else ""), file=sys.stderr)

    if a.benchmarks_md and os.path.exists(a.benchmarks_md):
        with open(a.benchmarks_md) as f:
            md = f.read()
        body = text.split("\n", 1)[1].replace(f"({svg_name})", f"(benchmarks/results/{svg_name})")
        block = (f"<!-- results:begin (written by benchmarks/report.py; do not edit) -->\n"
                 f"Latest: [benchmarks/results/{base}.md](benchmarks/results/{base}.md)\n{body}"
                 f"<!-- results:end -->")
        md2 = re.sub(r"<!-- results:begin.*?<!-- results:end -->", lambda m: block, md, flags=re.S)
        with open(a.benchmarks_md, "w") as f:
            f.write(md2)


if __name__ == "__main__":
    main()
