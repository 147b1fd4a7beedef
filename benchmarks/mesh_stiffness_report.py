#!/usr/bin/env python3
"""The mesh-stiffness section of a benchmark report (markdown on stdout), from the CSVs of
`backlash_precision --problem mesh_stiffness` (the 0.5 s window and the full 8 s) and of
`peers/scipy_backlash.py` on the window. Run by benchmarks/run.sh; no third-party modules.

Cost per switch is wall time / events (every event a restart; before the first separation every
event is a stiffness switch). 'switches = boundaries' checks each run's switch count against the
phase boundaries its pinion angle crossed, counted from the output alone."""
import argparse
import csv
import math


def read(path):
    if not path:
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(r, k):
    try:
        v = float(r.get(k, "") or "nan")
    except ValueError:
        return math.nan
    return v


def ok(r):
    return r.get("status") == "ok" and math.isfinite(num(r, "median_s"))


def fmt_e(x):
    return "—" if not math.isfinite(x) else ("0" if x == 0 else f"{x:.1e}")


def fmt_rtol(r):
    return "—" if r["family"] == "exact" else f"{num(r, 'rtol'):.0e}"


def fmt_t(x):
    return "—" if not math.isfinite(x) else (f"{x:.3f}" if x < 10 else f"{x:.1f}")


def counts(r):
    s, b = r.get("stiffness_switches", ""), r.get("phase_boundaries", "")
    if not s or not b:
        return "—"
    return f"{s} = {b}" if s == b else f"{s} ≠ {b}"


def window_table(rows, ref):
    L = ["| method | rtol | median time (s) | runs | err F | events | switches = boundaries crossed | µs per event | steps |",
         "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if is_reference_rerun(r, ref):
            L.append(f"| {r['family']} | {num(r, 'rtol'):.0e} | {fmt_t(num(r, 'median_s'))} | {r['repeats']} | (the reference) | "
                     f"{r['events']} | {counts(r)} | {num(r, 'us_per_event'):.0f} | {r['steps']} |")
            continue
        if not ok(r):
            L.append(f"| {r['family']} | {num(r, 'rtol'):.0e} | {r['status']} | | | | | | |")
            continue
        L.append(f"| {r['family']} | {fmt_rtol(r)} | {fmt_t(num(r, 'median_s'))} | {r['repeats']} | "
                 f"{fmt_e(num(r, 'err_F_full'))} | {r['events']} | {counts(r)} | {num(r, 'us_per_event'):.0f} | "
                 f"{r['steps'] or r.get('rhs_evals', '')} |")
    return L


def is_reference_rerun(r, ref):
    """The CVODE run at the reference's own rtol: the reference itself (error 0 by construction)."""
    return ref is not None and r["family"] == "cvode_bdf" and num(r, "rtol") == num(ref, "rtol")


def resolution(rows, ref):
    """The reference's own uncertainty: ARKODE's error at the reference's rtol (NaN if not run)."""
    for r in rows:
        if ok(r) and r["family"] == "arkode" and ref is not None and num(r, "rtol") == num(ref, "rtol"):
            return num(r, "err_F_full")
    return math.nan


def equal_accuracy(geardyn, scipy, ref, floor):
    """For each scipy run: the fastest geardyn run at an error no larger; the time ratio. Errors
    below the reference's resolution are not compared."""
    L = []
    g = [r for r in geardyn if ok(r) and r["family"] != "cvode_bdf_reference" and not is_reference_rerun(r, ref)]
    for s in (r for r in scipy if ok(r)):
        e = num(s, "err_F_full")
        if math.isfinite(floor) and e < 1.5 * floor:
            L.append(f"- {s['method']} (err {fmt_e(e)}, {fmt_t(num(s, 'median_s'))} s): at the reference's resolution "
                     f"(≈ {fmt_e(floor)}), not compared")
            continue
        cand = [r for r in g if num(r, "err_F_full") <= e]
        if not cand:
            L.append(f"- {s['method']} (err {fmt_e(e)}, {fmt_t(num(s, 'median_s'))} s): no geardyn run as accurate")
            continue
        best = min(cand, key=lambda r: num(r, "median_s"))
        L.append(f"- {s['method']} (err {fmt_e(e)}, {fmt_t(num(s, 'median_s'))} s) vs {best['method']} (err "
                 f"{fmt_e(num(best, 'err_F_full'))}, {fmt_t(num(best, 'median_s'))} s): "
                 f"**{num(s, 'median_s') / num(best, 'median_s'):.1f}×**")
    return L


def full_table(rows):
    L = ["| method | rtol | wall (s) | err F over the run | err F before the first separation | t_diverge (s) | events | "
         "switches = boundaries crossed | events per simulated s | µs per event | steps |",
         "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if not ok(r):
            L.append(f"| {r['family']} | {num(r, 'rtol'):.0e} | {r['status']} | | | | | | | | |")
            continue
        td = num(r, "t_diverge_s")
        L.append(f"| {r['family']} | {fmt_rtol(r)} | {fmt_t(num(r, 'median_s'))} | {fmt_e(num(r, 'err_F_full'))} | "
                 f"{fmt_e(num(r, 'err_F_pre'))} | {'never' if td < 0 else f'{td:.4f}'} | {r['events']} | {counts(r)} | "
                 f"{num(r, 'events_per_sim_s'):.0f} | {num(r, 'us_per_event'):.0f} | {r['steps']} |")
    return L


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--window", required=True, help="backlash_precision CSV, --problem mesh_stiffness --t-end 0.5")
    ap.add_argument("--scipy", help="scipy_backlash.py CSV on the same window")
    ap.add_argument("--scipy-status", default="")
    ap.add_argument("--full", required=True, help="backlash_precision CSV, --problem mesh_stiffness (8 s)")
    a = ap.parse_args()
    win, sp, full = read(a.window), read(a.scipy), read(a.full)
    t_win = num(win[0], "t_end_s") if win else math.nan
    t_full = num(full[0], "t_end_s") if full else math.nan
    ref_w = next((r for r in win if r["family"] == "cvode_bdf_reference"), None)
    ref_f = next((r for r in full if r["family"] == "cvode_bdf_reference"), None)
    L = ["", "## Mesh stiffness: rectangular stiffness under angle phase, events at every switch", "",
         "Problem: `data/paper2022_mesh_stiffness.toml` (the backlash model with c_r = 1.6052 from the geometry, "
         "ε = 0.516, φ = 18 θ_pinion), geardyn's scaled modal coordinates for every method "
         "(`benchmarks/backlash_problem.hpp`). Error: max |F − F_ref| / max |F_ref| of the mesh force on the 0.1 ms "
         "output grid. 'switches = boundaries' compares each run's stiffness switches with the phase boundaries its "
         "pinion angle crossed (counted from the output, no solver state). Cost per switch = wall time / events.", ""]
    if ref_w:
        L += [f"### First {t_win:g} s: geardyn and scipy with events", "",
              f"Reference: geardyn CVODE at rtol {num(ref_w, 'rtol'):.0e} ({fmt_t(num(ref_w, 'median_s'))} s, "
              f"{ref_w['events']} events). No separation in this window: every event is a stiffness switch. "
              f"scipy: {a.scipy_status or 'not run'}.", ""]
        floor = resolution(win, ref_w)
        L += window_table([r for r in win if r["family"] != "cvode_bdf_reference"] + sp, ref_w)
        if math.isfinite(floor):
            L += ["", f"The reference's resolution: ARKODE at the reference's rtol differs from it by {fmt_e(floor)}; "
                  "errors near that level measure the reference as much as the run."]
        L += ["", "At equal or better mesh-force error (fastest geardyn run no less accurate than each scipy run):", ""]
        L += equal_accuracy(win, sp, ref_w, floor) or ["- no scipy runs"]
    if ref_f:
        L += ["", f"### The full {t_full:g} s run-up: CVODE and ARKODE", "",
              f"Reference: geardyn CVODE at rtol {num(ref_f, 'rtol'):.0e} ({fmt_t(num(ref_f, 'median_s'))} s, "
              f"{ref_f['events']} events, {ref_f['stiffness_switches']} switches = "
              f"{ref_f['phase_boundaries']} boundaries). Each run timed once (each takes seconds). After the first "
              "separation the teeth rattle and runs part from the reference (t_diverge: |ΔF| > 1 % of max |F_ref|); "
              "the error before it is the comparable one.", ""]
        L += full_table([r for r in full if r["family"] != "cvode_bdf_reference"])
    print("\n".join(L))


if __name__ == "__main__":
    main()
