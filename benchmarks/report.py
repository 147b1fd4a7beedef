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
