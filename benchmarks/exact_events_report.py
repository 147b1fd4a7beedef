#!/usr/bin/env python3
"""The exact event-driven solver's benchmark report (markdown on stdout) from the CSVs of
benchmarks/exact_events.sh: backlash_precision runs on paper2022_backlash.toml (8 s and its first
2 s) and paper2022_mesh_stiffness.toml (0.5 s and 8 s), the scipy peer on the same exported
problems, and a 100-point sweep on 1 and 2 threads. No third-party modules.

Every error is against the same reference, geardyn's exact event-driven solver in long double:
err_F_full = max |F - F_ref| / max |F_ref| over the run, err_F_pre the same before the first
separation. "At equal accuracy" takes, per method family, its fastest run whose error meets the
target, and divides by exact's time (exact in double, no tolerance).

Fixed cost and cost per event: exact on the linear counterpart (paper2022.toml, the same grid) is
the linear cost; exact on the backlash model's first 2 s (no event yet) gives the event path's cost
per sample; the cost per event is what the 8 s run takes beyond its samples at that rate."""
import argparse
import csv
import math
import os
import statistics


def read(path):
    if not path or not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(r, k):
    try:
        return float(r.get(k, "") or "nan")
    except ValueError:
        return math.nan


def ok(r):
    return r.get("status") == "ok" and math.isfinite(num(r, "median_s"))


def e(x):
    return "—" if not math.isfinite(x) else ("0" if x == 0 else f"{x:.1e}")


def ms(x):
    return "—" if not math.isfinite(x) else (f"{x * 1e3:.1f}" if x < 10 else f"{x * 1e3:.0f}")


def tol(r):
    return "—" if r["family"].startswith("exact") else f"{num(r, 'rtol'):.0e}"


def get(rows, family):
    return next((r for r in rows if r["family"] == family and ok(r)), None)


def runs_table(rows):
    L = ["| method | owner | rtol | median ms | err F full | err F pre | events | µs/event |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["family"].endswith("_reference"):
            continue
        if not ok(r):
            L.append(f"| {r['family']} | {r['owner']} | {tol(r)} | {r['status']} | | | | |")
            continue
        lin = r["family"].startswith("exact_linear")
        ev, t = num(r, "events"), num(r, "median_s")
        per_event = "" if lin or not ev or not math.isfinite(ev) else f"{t / ev * 1e6:.1f}"
        err_full = "(linear model)" if lin else e(num(r, "err_F_full"))
        err_pre = "" if lin else e(num(r, "err_F_pre"))
        events = int(ev) if math.isfinite(ev) else ""
        L.append(f"| {r['family']} | {r['owner']} | {tol(r)} | {ms(t)} | {err_full} | {err_pre} | {events} | {per_event} |")
    return L


def equal_accuracy(rows, targets):
    ex = get(rows, "exact")
    L = ["| family | owner | " + " | ".join(f"{w} ≤ {t:.0e}: fastest (rtol, ms) | × exact" for w, t in targets) + " |",
         "|---|---|" + "---|---|" * len(targets)]
    fams = []
    for r in rows:
        f = r["family"]
        if f.startswith("exact") or f.endswith("_reference") or f in fams:
            continue
        fams.append(f)
    for f in fams:
        cells = []
        owner = next(r["owner"] for r in rows if r["family"] == f)
        for w, t in targets:
            key = "err_F_full" if w == "full" else "err_F_pre"
            good = [r for r in rows if r["family"] == f and ok(r) and num(r, key) <= t]
            if not good:
                best = min((num(r, key) for r in rows if r["family"] == f and ok(r)), default=math.nan)
                cells += [f"none (best {e(best)})", "—"]
                continue
            r = min(good, key=lambda x: num(x, "median_s"))
            x = num(r, "median_s") / num(ex, "median_s") if ex else math.nan
            cells += [f"{tol(r)}, {ms(num(r, 'median_s'))}", f"{x:.0f}×" if math.isfinite(x) else "—"]
        L.append(f"| {f} | {owner} | " + " | ".join(cells) + " |")
    return L


def costs(b8, b2):
    L = []
    ex8, ex2 = get(b8, "exact"), get(b2, "exact")
    if not (ex8 and ex2):
        return L
    L += ["| run | 8 s (80 001 samples, events) | first 2 s (20 001 samples, no event) |", "|---|---|---|"]
    for fam, label in (("exact_linear", "exact, linear counterpart (paper2022.toml)"),
                       ("exact_linear_peaks", "the same, peaks located"),
                       ("exact", "exact, backlash"), ("exact_peaks", "exact, backlash, peaks located")):
        a, b = get(b8, fam), get(b2, fam)
        L.append(f"| {label} | {ms(num(a, 'median_s')) if a else '—'} ms | {ms(num(b, 'median_s')) if b else '—'} ms |")
    L.append("")
    for fam, label in (("exact", "without peaks"), ("exact_peaks", "with peaks")):
        a, b, lin = get(b8, fam), get(b2, fam), get(b8, "exact_linear" + fam[5:])
        if not (a and b):
            continue
        per_sample = num(b, "median_s") / 20001
        over = num(a, "median_s") - per_sample * 80001
        ev = num(a, "events")
        L.append(f"- {label}: the event path costs {per_sample * 1e6:.2f} µs per sample without events "
                 f"(the linear path {num(lin, 'median_s') / 80001 * 1e6:.2f} µs); the 8 s run's "
                 f"{int(ev)} events add {over * 1e3:.1f} ms, **{over / ev * 1e6:.1f} µs per event**; "
                 f"above the linear cost, {(num(a, 'median_s') - num(lin, 'median_s')) / ev * 1e6:.1f} µs per event.")
    return L


def sweep(rows):
    by = {}
    for r in rows:
        by.setdefault(r["threads"], []).append(float(r["wall_s"]))
    if "1" not in by or "2" not in by:
        return []
    t1, t2 = statistics.median(by["1"]), statistics.median(by["2"])
    return [f"100-point sweep of `paper2022_backlash.toml` over `mesh.main.backlash` = 50–150 µm with `exact` "
            f"(its default), whole CLI run: 1 thread {t1:.2f} s, 2 threads {t2:.2f} s (medians of {len(by['1'])}, "
            f"interleaved): **{t1 / t2:.2f}×**."]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--raw", required=True, help="the RAW_DIR of exact_events.sh")
    ap.add_argument("--machine", default="")
    a = ap.parse_args()
    R = lambda n: read(os.path.join(a.raw, n))
    b8, b2 = R("backlash.csv") + R("backlash_scipy.csv"), R("backlash_2s.csv")
    mw, mf = R("mesh_stiffness_window.csv") + R("mesh_stiffness_scipy.csv"), R("mesh_stiffness_full.csv")
    L = ["## Exact event-driven solver (issue 15)", ""]
    if a.machine and os.path.exists(a.machine):
        L += ["```text"] + open(a.machine).read().strip().splitlines() + ["```", ""]
    L += ["Every error against geardyn's exact event-driven solver in long double (80-bit). Times are medians of "
          "repeats (one run where a run is slow). Generated by `benchmarks/exact_events_report.py` from "
          "`benchmarks/exact_events.sh`.", ""]
    for title, rows, targets in (
            ("`paper2022_backlash.toml`, 8 s, 0.1 ms grid", b8, [("full", 1e-6), ("full", 1e-8), ("pre", 1e-8)]),
            ("`paper2022_mesh_stiffness.toml`, first 0.5 s", mw, [("full", 1e-6), ("full", 1e-8)]),
            ("`paper2022_mesh_stiffness.toml`, 8 s", mf, [("full", 1e-6), ("full", 1e-8)])):
        if not rows:
            continue
        ref = next((r for r in rows if r["family"].endswith("_reference")), None)
        L += [f"### {title}", ""]
        if ref:
            L += [f"Reference: {ref['family']}, {ms(num(ref, 'median_s'))} ms, {ref['events']} events.", ""]
        L += ["At equal mesh-force accuracy (the fastest run of each family that meets the target, over exact's time):", ""]
        L += equal_accuracy(rows, targets) + ["", "Every run:", ""] + runs_table(rows) + [""]
    c = costs(R("backlash.csv"), b2)
    if c:
        L += ["### Fixed cost and cost per event (backlash)", ""] + c + [""]
    s = sweep(R("sweep_threads.csv"))
    if s:
        p = os.path.join(a.raw, "sweep_threads_identical.txt")
        same = open(p).read().strip() == "identical" if os.path.exists(p) else False
        s[-1] += " The CSVs of both thread counts are " + ("byte-identical." if same else "**not** identical.")
        L += ["### Sweep on 2 threads", ""] + s + [""]
    print("\n".join(L))


if __name__ == "__main__":
    main()
