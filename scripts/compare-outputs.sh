#!/usr/bin/env bash
# Runs the same commands on the bundled models with two geardyn binaries and compares what they
# print and write, byte for byte, with timing figures masked (solve times, rates, us/step).
# For a change that must keep every other output as it was: build the old tree and the new one,
#   bash scripts/compare-outputs.sh OLD/build/geardyn NEW/build/geardyn [WORKDIR]
# Exit 0 when all agree; else the differing commands are listed with a diff. Run from the repo root.
set -uo pipefail
old=$(realpath "$1"); new=$(realpath "$2"); work=${3:-$(mktemp -d)}
repo=$(pwd)
d=data; t=tests/data
cmds=(
  "simulate --out r.csv"
  "simulate --solver exact --out r.csv --json"
  "simulate --solver modal --out r.csv"
  "simulate --solver arkode --t-end 0.5 --out r.csv"
  "simulate $d/paper2022_as_computed.toml --out r.csv"
  "simulate $d/paper2022_road_load.toml --solver exact --out r.csv"
  "simulate $d/paper2022_backlash.toml --out r.csv --json"
  "simulate $d/paper2022_mesh_stiffness.toml --t-end 0.2 --out r.csv"
  "simulate $d/gear_pair_backlash.toml --out r.csv"
  "simulate $d/gear_pair_parametric.toml --out r.csv"
  "simulate $t/branched_two_meshes.toml --t-end 0.5 --out r.csv"
  "simulate $t/five_rotor_chain.toml --t-end 0.5 --out r.csv"
  "simulate $t/ground_spring.toml --t-end 0.5 --out r.csv"
  "compare --json"
  "compare $d/paper2022_backlash.toml --t-end 0.5"
  "modes"
  "modes --json"
  "modes $d/paper2022_as_computed.toml"
  "modes $d/paper2022_backlash.toml --contact apart --json"
  "modes $d/gear_pair_parametric.toml"
  "modes $t/branched_two_meshes.toml"
  "modes $t/ground_spring.toml --json"
  "frf --out f.csv"
  "frf --json --points 50"
  "frf $d/paper2022_backlash.toml --points 50 --out f.csv"
  "sweep --param shaft.*.damping_ratio=0.005:0.007:3 --param mesh.main.damping_ratio=0.03:0.17:3 --out s.csv --json"
  "sweep --param mesh.main.damping_ratio=0.05:0.15:3 --solver exact,modal,cvode --out s.csv"
  "periodic $d/gear_pair_parametric.toml --out o.csv"
  "periodic $d/gear_pair_backlash.toml --json"
  "frc $d/gear_pair_backlash.toml --set torque.0.amplitude=35_N*m --param torque.0.frequency=1067.6_Hz:3203_Hz:12 --method all --threads 2 --out frc.csv"
  "damping --points 100"
  "damping --json --points 100 --no-time"
  "fit --measured m.csv --param mesh.main.damping_ratio=0.2 --out fit.csv"
)
# Timing figures replaced by T, the work folders by W. Both binaries read this tree's data folder
# (GEARDYN_DATA_DIR), so the bundled model's path is the same in both outputs.
export GEARDYN_DATA_DIR="$repo/data"
mask_py=$(cat <<'PY'
import re, sys
work, text = sys.argv[1], sys.stdin.read()
text = re.sub(re.escape(work) + r"/(old|new)", "W", text)
num = r"[0-9]+(?:\.[0-9]+)?(?:e[-+]?[0-9]+)?"
for pat in [r"solve (NUM) s \(excluding", r"\((NUM) us/step\)", r"(NUM) ms\b", r"; (NUM) s$", r", (NUM) s$",
            r"\"(?:solve_seconds|wall_seconds|points_per_second|seconds|us_per_step)\": (NUM)"]:
    text = re.sub(pat.replace("NUM", num), lambda m: m.group(0).replace(m.group(1), "T"), text, flags=re.M)
text = re.sub(r"(\"wall_time_s\": \{)([^}]*)(\})", lambda m: m.group(1) + re.sub(num, "T", m.group(2)) + m.group(3), text)
sys.stdout.write(text)
PY
)
mask() { python3 -c "$mask_py" "$work"; }
fail=0
for side in old new; do
  bin=${!side}; w=$work/$side; rm -rf "$w"; mkdir -p "$w"
  ln -s "$repo/data" "$w/data"; ln -s "$repo/tests" "$w/tests"
  (cd "$w" && "$bin" simulate --t-end 1 --out m.csv >/dev/null 2>&1)   # the fit's "measurement": the model's own response
  for i in "${!cmds[@]}"; do
    c=${cmds[$i]//_N\*m/ N*m}; c=${c//_Hz/ Hz}
    mkdir -p "$w/$i" && cp "$w/m.csv" "$w/$i/" && ln -s "$repo/data" "$w/$i/data" && ln -s "$repo/tests" "$w/$i/tests"
    (cd "$w/$i" && eval "\"$bin\" $(printf '%s' "$c" | sed -E "s/(torque\.0\.amplitude=[^ ]+ N\*m|torque\.0\.frequency=[^ ]+ Hz:[^ ]+ Hz:[0-9]+|shaft\.\*\.[^ ]+)/'\1'/g")" >stdout 2>stderr; echo "exit $?" >>stdout)
    for f in "$w/$i"/*; do [ -f "$f" ] && [ ! -L "$f" ] && mask <"$f" >"$f.masked"; done
  done
done
for i in "${!cmds[@]}"; do
  for f in "$work/old/$i"/*.masked; do
    g="$work/new/$i/$(basename "$f")"
    if ! cmp -s "$f" "$g"; then echo "DIFF: geardyn ${cmds[$i]} :: $(basename "$f" .masked)"; diff "$f" "$g" | head -8; fail=1; fi
  done
  for g in "$work/new/$i"/*.masked; do [ -e "$work/old/$i/$(basename "$g")" ] || { echo "NEW FILE: geardyn ${cmds[$i]} :: $(basename "$g" .masked)"; fail=1; }; done
done
echo "compare-outputs: ${#cmds[@]} commands, $([ $fail = 0 ] && echo 'all identical' || echo 'differences above') (work: $work)"
exit $fail
