#!/usr/bin/env bash
# Regenerates the figures of the README and the manual (docs/figures/*.png; SVG and CSV beside them, not committed)
# from the bundled paper model. Needs a built ./build/geardyn (bash scripts/setup.sh) and gnuplot.
# Usage: bash scripts/make-figures.sh
set -euo pipefail
cd "$(dirname "$0")/.."
GEARDYN=${GEARDYN:-./build/geardyn}
[ -x "$GEARDYN" ] || { echo "make-figures: $GEARDYN not found; run bash scripts/setup.sh first" >&2; exit 2; }
out=docs/figures
mkdir -p "$out"

"$GEARDYN" plot modes --out "$out/modes"
"$GEARDYN" simulate --solver exact --out "$out/response.csv" >/dev/null 2>&1 || true
if [ -s "$out/response.csv" ]; then
  "$GEARDYN" plot response --csv "$out/response.csv" --out "$out/response"
else
  "$GEARDYN" plot response --out "$out/response"   # runs the exact solver itself
fi
"$GEARDYN" plot compare --out "$out/compare"
"$GEARDYN" plot runup data/paper2022_mesh_stiffness.toml --out "$out/mesh_stiffness_runup"   # ARKODE, ~1 min
"$GEARDYN" simulate data/paper2022_mesh_stiffness.toml --solver arkode --t-end 0.5 --dt 2e-6 --set simulation.max_samples=20000000 \
  --out "$out/mesh_stiffness_short.csv" >/dev/null
"$GEARDYN" plot stiffness data/paper2022_mesh_stiffness.toml --csv "$out/mesh_stiffness_short.csv" --from 0.4 --to 0.4006 \
  --out "$out/mesh_stiffness_trace"
"$GEARDYN" plot contact data/paper2022_backlash.toml --set simulation.t_end=2.1 --from 1.99 --to 2.08 --out "$out/backlash_contact"
"$GEARDYN" sweep --param 'shaft.*.damping_ratio=0.005:0.007:5' --param 'mesh.main.damping_ratio=0.03:0.17:15' \
  --out "$out/sweep.csv"
"$GEARDYN" plot sweep "$out/sweep.csv" --metric modal_error_mesh_force --out "$out/sweep_modal_error"
"$GEARDYN" plot sweep "$out/sweep.csv" --metric peak_mesh_force_main_N --out "$out/sweep_peak_mesh_force"
"$GEARDYN" frc data/gear_pair_backlash.toml --set 'torque.0.amplitude=35 N*m' --param 'torque.0.frequency=1067.6 Hz:3203 Hz:100' \
  --method all --threads 2 --out "$out/frc_pair.csv" >/dev/null
"$GEARDYN" plot frc --csv "$out/frc_pair.csv" --out "$out/frc_pair"
for cr in 1.3 1.8; do
  tag=${cr/./}
  "$GEARDYN" frc data/gear_pair_parametric.toml --set "mesh.main.stiffness_variation.contact_ratio=$cr" \
    --param 'mesh.main.mesh_frequency=1000 Hz:5000 Hz:81' --param 'mesh.main.stiffness_variation.amplitude=0:0.6:31' \
    --threads 2 --out "$out/stability_cr$tag.csv" >/dev/null
  "$GEARDYN" plot stability --csv "$out/stability_cr$tag.csv" --out "$out/stability_cr$tag"
done
"$GEARDYN" damping --out "$out/damping_paper" >/dev/null
rm -f "$out/damping_paper_frf.csv" "$out/damping_paper_peaks.csv"
# The Python example of the manual (docs/guide/python.md), when the build has the module.
build=$(dirname "$GEARDYN")
if [ -d "$build/python/geardyn" ]; then
  python=$(sed -n 's/^Python3_EXECUTABLE:[A-Z]*=//p' "$build/CMakeCache.txt")  # the one it was built for
  PYTHONPATH="$build/python" "$python" examples/python/damping_study.py --out "$out/damping_study.png" >/dev/null
fi
echo "make-figures: wrote $out/*.png" >&2
