#!/usr/bin/env python3
"""Damping study of the paper's wheelchair drivetrain, from Python.

The paper (Acta Technica Napocensis 65, 2022) gives damping ratios of 0.005...0.007 for the shafts
and 0.03...0.17 for the gear mesh without choosing. This sweeps both ranges on the bundled model
(geardyn sweep: the exact solution and classical modal superposition at each point) and draws

  left:  the peak mesh force over the run, N, against the mesh damping ratio, one curve per shaft
         damping ratio;
  right: the error of classical (proportional) modal damping in the mesh force against the exact
         solution, max|modal - exact| / max|exact|, in %.

Usage: python3 examples/python/damping_study.py [--out damping_study.png] [--shaft N] [--mesh N]
(In the build tree after `. build/env.sh`, which makes python3 the module's interpreter; installed,
`import geardyn` just works.)
"""
import argparse
import os
import tempfile

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt
import numpy as np

import geardyn


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="damping_study.png", help="figure file (PNG, PDF or SVG by its extension)")
    ap.add_argument("--shaft", type=int, default=5, help="shaft damping ratios in 0.005..0.007")
    ap.add_argument("--mesh", type=int, default=15, help="mesh damping ratios in 0.03..0.17")
    args = ap.parse_args()

    geardyn.tune_heap()  # the sweep's threads reuse their ~10 MB responses (see geardyn.tune_heap)
    model = geardyn.Model.bundled("paper2022")
    sweep = model.sweep(params={"shaft.*.damping_ratio": f"0.005:0.007:{args.shaft}",
                                "mesh.main.damping_ratio": f"0.03:0.17:{args.mesh}"})
    if sweep.report["points_failed"]:
        raise SystemExit(f"{sweep.report['points_failed']} points failed: {sweep.report['failures']}")
    a = sweep.array()
    shape = (args.shaft, args.mesh)  # the last --param varies fastest
    xi_shaft = a["shaft.*.damping_ratio"].reshape(shape)[:, 0]
    xi_mesh = a["mesh.main.damping_ratio"].reshape(shape)[0]
    peak = a["peak_mesh_force_main_N"].reshape(shape)
    error = 100.0 * a["modal_error_mesh_force"].reshape(shape)

    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 4.2), constrained_layout=True)
    for i, xs in enumerate(xi_shaft):
        left.plot(xi_mesh, peak[i], marker="o", ms=3, label=f"shaft ξ = {xs:.4g}")
        right.plot(xi_mesh, error[i], marker="o", ms=3, label=f"shaft ξ = {xs:.4g}")
    left.set(xlabel="mesh damping ratio ξ_mesh", ylabel="peak mesh force (N)", title="Peak mesh force")
    right.set(xlabel="mesh damping ratio ξ_mesh", ylabel="classical-damping error in the mesh force (%)",
              title="Modal superposition with classical damping vs exact")
    for ax in (left, right):
        ax.grid(True, alpha=0.3)
    # One key for both panels (the same curves), outside the plot areas, on the right.
    right.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    fig.suptitle(f"{model.name}: {len(a)} points, {sweep.report['wall_seconds']:.2f} s on "
                 f"{sweep.report['threads']} threads (geardyn {geardyn.__version__})")

    # Written atomically: a figure is either the whole new one or the previous one.
    out = os.path.abspath(args.out)
    fd, tmp = tempfile.mkstemp(dir=os.path.dirname(out), prefix=".damping_study.", suffix=os.path.splitext(out)[1])
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=120)
        os.replace(tmp, out)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)

    k = np.unravel_index(np.argmax(peak), peak.shape)
    print(f"peak mesh force {peak.min():.1f} .. {peak.max():.1f} N (largest at shaft ξ = {xi_shaft[k[0]]:.4g}, "
          f"mesh ξ = {xi_mesh[k[1]]:.4g})")
    print(f"classical-damping error in the mesh force {error.min():.3f} .. {error.max():.3f} %")
    print(f"figure written to {args.out}")


if __name__ == "__main__":
    main()
